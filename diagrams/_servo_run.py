"""Stepping a servo diagram sample by sample and recording its trace.

Every closed loop in diagrams/ exports the same outputs (``camera_twist``,
``status``, ``error``, ``features``, ``X_CO``, ``image_points``, ``depths``,
``condition_number``), so one runner serves them all.
"""

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_vs.control.status import ServoStatus
from drake_vs.reporting.trace import Trace
from drake_vs.spatial import theta_u_from_rotation

RECORDED_PORTS = ("camera_twist", "status", "error", "features", "X_CO",
                  "image_points", "depths", "condition_number")


# Scalar outputs recorded when a diagram exports them (one column each).
OPTIONAL_RECORDED = ("active_law",)


def trace_columns(num_features, num_points, num_positions=0, optional=()):
    """The trace's columns: ViSP's row layout, then status, conditioning, the
    target points in pixels (u_i, v_i), their depths, the RMS pixel error, for
    an arm its joint positions q1 … qn, and the optional scalars present (the
    switching scheme's ``active_law``)."""
    return (
        ["k", "t", "vx", "vy", "vz", "wx", "wy", "wz", "e_norm",
         "X_CO_x", "X_CO_y", "X_CO_z", "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]
        + [f"s{i}" for i in range(num_features)]
        + ["status", "condition_number"]
        + [f"{c}{i}" for i in range(num_points) for c in ("u", "v")]
        + [f"Z{i}" for i in range(num_points)]
        + ["pixel_error_rms"]
        + [f"q{i + 1}" for i in range(num_positions)]
        + list(optional)
    )


def pixel_error_rms(pixels, desired_pixels):
    """√(mean_i ‖p_i − p*_i‖²) over the points (the last-but-one axis) [px]."""
    d = np.asarray(pixels, dtype=float) - np.asarray(desired_pixels, dtype=float)
    return np.sqrt(np.mean(np.sum(d * d, axis=-1), axis=-1))


def run_servo_loop(diagram, *, period, max_steps, camera, depth_limit, desired_pixels,
                   stop_when_lost=True, simulator_hook=None):
    """Advances ``diagram`` one control period at a time and records each sample.

    Row k holds the diagram at t_k = k · period: the pose after k periods and the
    features measured there (read before the events at t_k, which do not change
    them), and the twist, error and status the controller computed from them at t_k
    (read after), applied over the next period, as in the ViSP traces.

    Stops when the status is CONVERGED (``converged``) or FEATURES_LOST
    (``features_lost``), when the twist, pose, features or depths stop being finite
    or a depth exceeds ``depth_limit`` (``diverged``), or after ``max_steps``
    samples (``max_steps``). With ``stop_when_lost=False`` a run goes on after
    FEATURES_LOST (its outcome is then ``features_lost`` if the last sample had
    lost them), to show what the loop does without features.

    ``desired_pixels`` (n, 2) are the goal image of the target points, for the
    ``pixel_error_rms`` column. A diagram with a ``q`` output gets its entries
    as columns q1 … qn. ``simulator_hook(simulator)``, if given, is called once
    before the first sample (e.g. to start a Meshcat recording).

    Returns:
        (Trace, outcome string).
    """
    context = diagram.CreateDefaultContext()
    simulator = Simulator(diagram, context)
    port = {name: diagram.GetOutputPort(name) for name in RECORDED_PORTS}
    q_port = diagram.GetOutputPort("q") if diagram.HasOutputPort("q") else None
    optional = [name for name in OPTIONAL_RECORDED if diagram.HasOutputPort(name)]
    optional_ports = [diagram.GetOutputPort(name) for name in optional]
    k_s = port["features"].size()
    n = port["depths"].size()
    n_q = q_port.size() if q_port else 0
    # Raw samples, one row each: t, v (6), ‖e‖, X_CO as 3×4, s, status, cond, points,
    # Z, q.
    n_o = len(optional)
    raw = np.empty((max_steps, 1 + 6 + 1 + 12 + k_s + 2 + 2 * n + n + n_q + n_o))
    cols = np.cumsum([0, 1, 6, 1, 12, k_s, 1, 1, 2 * n, n, n_q, n_o])
    outcome = "max_steps"
    if simulator_hook is not None:
        simulator_hook(simulator)
    simulator.Initialize()
    for k in range(max_steps):
        if k > 0:
            simulator.AdvanceTo(k * period)
        row = raw[k]
        # The measurements first: the controller's update below then reuses these
        # cached values, where reading them after it would compute them again.
        row[0] = context.get_time()
        row[cols[3]:cols[4]] = port["X_CO"].Eval(context).GetAsMatrix34().ravel()
        row[cols[4]:cols[5]] = port["features"].Eval(context)
        row[cols[6]] = port["condition_number"].Eval(context)[0]
        row[cols[7]:cols[8]] = port["image_points"].Eval(context)
        row[cols[8]:cols[9]] = Z = port["depths"].Eval(context)
        if q_port:
            row[cols[9]:cols[10]] = q_port.Eval(context)
        simulator.AdvancePendingEvents()  # The controller samples at t_k.
        e = port["error"].Eval(context)
        code = port["status"].Eval(context)[0]
        row[cols[1]:cols[2]] = port["camera_twist"].Eval(context)
        for j, optional_port in enumerate(optional_ports):  # After the update.
            row[cols[10] + j] = optional_port.Eval(context)[0]
        row[cols[2]] = np.sqrt(e @ e)
        row[cols[5]] = code
        if code == ServoStatus.CONVERGED:
            outcome = "converged"
            break
        if code == ServoStatus.FEATURES_LOST:
            outcome = "features_lost"
            if stop_when_lost:
                break
            continue
        outcome = "max_steps"
        # cond(L̂) = inf only says that L̂ lost rank (a status): not checked here.
        if not np.all(np.isfinite(row[:cols[6]])) or Z.max() > depth_limit:
            outcome = "diverged"
            break
    raw = raw[:k + 1]

    X_CO = raw[:, cols[3]:cols[4]].reshape(-1, 3, 4)
    pixels = camera.normalized_to_pixel(raw[:, cols[7]:cols[8]].reshape(len(raw), n, 2))
    data = np.column_stack([
        np.arange(len(raw)), raw[:, :cols[3]], X_CO[:, :, 3],
        theta_u_from_rotation(X_CO[:, :, :3]), raw[:, cols[4]:cols[7]],
        pixels.reshape(len(raw), -1), raw[:, cols[8]:cols[9]],
        pixel_error_rms(pixels, desired_pixels), raw[:, cols[9]:],
    ])
    return Trace.FromArray(trace_columns(k_s, n, n_q, optional), data), outcome
