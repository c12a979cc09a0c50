"""Stepping a closed loop sample by sample and recording its trace.

Every loop built by ``drake_vs.loops`` exports the same outputs (``camera_twist``,
``status``, ``error``, ``features``, ``X_CO``, ``image_points``, ``depths``, and
``condition_number`` where its law has an L̂), so one runner serves them all.
"""

import dataclasses
import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_vs.control.status import ServoStatus
from drake_vs.loops.stall import at_local_minimum, error_stalled
from drake_vs.loops.status import RunStatus
from drake_vs.loops.trace_layout import (
    OPTIONAL_RECORDED,
    READ_WITH_MEASUREMENTS,
    RECORDED_PORTS,
    pixel_error_rms,
    trace_columns,
)
from drake_vs.reporting.trace import Trace
from drake_vs.spatial import theta_u_from_rotation

__all__ = [
    "OPTIONAL_RECORDED",
    "RECORDED_PORTS",
    "ServoRun",
    "pixel_error_rms",
    "run_built_loop",
    "run_servo_loop",
    "trace_columns",
]


@dataclasses.dataclass
class ServoRun:
    """What ``run_servo_loop`` returns: the trace of the samples recorded, the
    RunStatus it ended with, and for SIMULATION_FAILED or INTERRUPTED the reason."""

    trace: Trace
    status: RunStatus
    message: str | None = None


def run_servo_loop(diagram, *, period, max_steps, camera, depth_limit, desired_pixels,
                   stop_when_lost=True, simulator_hook=None, joint_limit=None,
                   max_wall_s=math.inf, tracking=False, max_lost_steps=0,
                   local_minimum=None, stop_error=0.0, ride_through_lost=False):
    """Advances ``diagram`` one control period at a time and records each sample.

    Row k holds the diagram at t_k = k · period: the pose after k periods and the
    features measured there (read before the events at t_k, which do not change
    them), and the twist, error and status the controller computed from them at t_k
    (read after), applied over the next period, as in the ViSP traces.

    Stops when the status is CONVERGED (``converged``) or FEATURES_LOST
    (``features_lost``, the message naming the points), when the twist, pose,
    features or depths stop being finite, the twist is too large to execute or a
    depth exceeds ``depth_limit`` (``diverged``, the message saying which), when
    a diagram with a ``limited_joint`` output reports a joint held at its limit
    while ‖e‖ stalls over ``joint_limit``'s window (a JointLimitStop:
    ``joint_limit``), when ‖e‖ ≥ ``stop_error`` stalls while ‖v‖/(λ‖e‖) is
    small (a LocalMinimumStop, for a diagram with a ``gain`` output:
    ``local_minimum``), after ``max_wall_s`` seconds of wall-clock time
    (``max_wall_time``) or after ``max_steps`` samples (``max_steps``). With
    ``stop_when_lost=False`` a run goes on after
    FEATURES_LOST (its outcome is then ``features_lost`` if the last sample had
    lost them), to show what the loop does without features. A ``tracking`` run
    (a moving target followed for max_steps samples) goes on through lost
    features for up to ``max_lost_steps`` samples in a row (``features_lost``
    beyond, or if the last sample lost them) and ends ``tracking`` when it has
    run all its samples; ``ride_through_lost`` gives a run that is not a tracking
    run the same tolerance of lost samples (a detector that misses a disk now
    and then), and such a run whose samples run out on a missed frame ends
    ``max_steps``. Whatever stops it
    — the simulator raising (``simulation_failed``, with its message) or a
    KeyboardInterrupt (``interrupted``) included — it returns the samples
    recorded until then; a sample cut short is dropped.

    ``camera`` (a PinholeCamera) and ``desired_pixels`` (n, 2), the goal image of
    the target points, give the pixel columns and ``pixel_error_rms``. A diagram
    with a ``q`` output gets its entries as columns q1 … qn.
    ``simulator_hook(simulator)``, if given, is called once before the first
    sample (e.g. to start a Meshcat recording).

    Returns:
        ServoRun.
    """
    context = diagram.CreateDefaultContext()
    simulator = Simulator(diagram, context)
    port = {name: diagram.GetOutputPort(name) for name in RECORDED_PORTS}
    cond_port = (diagram.GetOutputPort("condition_number")
                 if diagram.HasOutputPort("condition_number") else None)
    q_port = diagram.GetOutputPort("q") if diagram.HasOutputPort("q") else None
    visibility = (diagram.GetOutputPort("visibility")
                  if diagram.HasOutputPort("visibility") else None)
    optional_ports = [diagram.GetOutputPort(name) for name in OPTIONAL_RECORDED
                      if diagram.HasOutputPort(name)]
    for optional_port in optional_ports:
        if optional_port.size() != len(OPTIONAL_RECORDED[optional_port.get_name()]):
            raise ValueError(f"output {optional_port.get_name()}: expected size "
                             f"{len(OPTIONAL_RECORDED[optional_port.get_name()])}, "
                             f"got {optional_port.size()}")
    optional = [column for p in optional_ports for column in OPTIONAL_RECORDED[p.get_name()]]
    limited = optional.index("limited_joint") if "limited_joint" in optional else None
    gain_column = optional.index("gain") if "gain" in optional else None
    if tracking or local_minimum is None or not local_minimum.enabled:
        gain_column = None
    offsets = np.cumsum([0] + [p.size() for p in optional_ports])
    # (port, its first column among the optional ones, its size), by when read.
    measured_ports, commanded_ports = [], []
    for optional_port, offset in zip(optional_ports, offsets):
        (measured_ports if optional_port.get_name() in READ_WITH_MEASUREMENTS
         else commanded_ports).append((optional_port, offset, optional_port.size()))
    true_port = (diagram.GetOutputPort("true_image_points")
                 if diagram.HasOutputPort("true_image_points") else None)
    k_s = port["features"].size()
    n = port["depths"].size()
    n_q = q_port.size() if q_port else 0
    n_o = len(optional)
    # Raw samples, one row each: t, v (6), ‖e‖, X_CO as 3×4, s, status, cond,
    # points, Z, q, optional. Grown by doubling: never sized by max_steps.
    cols = np.cumsum([0, 1, 6, 1, 12, k_s, 1, 1, 2 * n, n, n_q, n_o, 2 * n if true_port else 0])
    raw = np.empty((min(max_steps, 256), cols[-1]))
    status, message, recorded, lost_in_a_row = RunStatus.MAX_STEPS, None, 0, 0
    stop_when_lost = stop_when_lost and not tracking and not ride_through_lost
    deadline = time.monotonic() + max_wall_s
    try:
        if simulator_hook is not None:
            simulator_hook(simulator)
        simulator.Initialize()
        for k in range(max_steps):
            if k > 0:
                simulator.AdvanceTo(k * period)
            if k == len(raw):
                raw = np.concatenate([raw, np.empty_like(raw)])
            row = raw[k]
            # The measurements first: the controller's update below then reuses
            # these cached values, where reading them after it would compute them
            # again.
            row[0] = context.get_time()
            row[cols[3]:cols[4]] = port["X_CO"].Eval(context).GetAsMatrix34().ravel()
            row[cols[4]:cols[5]] = s = port["features"].Eval(context)
            row[cols[6]] = cond_port.Eval(context)[0] if cond_port else np.nan
            row[cols[7]:cols[8]] = port["image_points"].Eval(context)
            row[cols[8]:cols[9]] = Z = port["depths"].Eval(context)
            if q_port:
                row[cols[9]:cols[10]] = q_port.Eval(context)
            if true_port:
                row[cols[11]:cols[12]] = true_port.Eval(context)
            for optional_port, offset, size in measured_ports:
                row[cols[10] + offset:cols[10] + offset + size] = optional_port.Eval(context)
            simulator.AdvancePendingEvents()  # The controller samples at t_k.
            e = port["error"].Eval(context)
            code = port["status"].Eval(context)[0]
            row[cols[1]:cols[2]] = v = port["camera_twist"].Eval(context)
            for optional_port, offset, size in commanded_ports:  # After the update.
                row[cols[10] + offset:cols[10] + offset + size] = optional_port.Eval(context)
            # ‖e‖ is unknown, not 0, where a feature was not measured (the law
            # zeroes those entries of its error).
            row[cols[2]] = np.sqrt(e @ e) if np.all(np.isfinite(s)) else np.nan
            row[cols[5]] = code
            recorded = k + 1
            if code == ServoStatus.CONVERGED:
                status, message = RunStatus.CONVERGED, None
                break
            if code == ServoStatus.FEATURES_LOST:
                status = RunStatus.FEATURES_LOST
                message = _lost_message(row[0], s, visibility.Eval(context)
                                        if visibility else None)
                lost_in_a_row += 1
                if stop_when_lost or ((tracking or ride_through_lost)
                                      and lost_in_a_row > max_lost_steps):
                    break
                continue
            status, message, lost_in_a_row = RunStatus.MAX_STEPS, None, 0
            message = _divergence(row[:cols[6]], v, Z, depth_limit)
            if message is not None:
                status = RunStatus.DIVERGED
                break
            if limited is not None and joint_limit is not None:
                joint = int(row[cols[10] + limited])
                if joint and error_stalled(raw[:recorded, cols[2]],
                                           joint_limit.window_steps,
                                           joint_limit.min_decrease):
                    status = RunStatus.JOINT_LIMIT
                    message = (f"q{joint} held at its limit from t = {row[0]:.3f} s: "
                               f"‖e‖ fell by less than {joint_limit.min_decrease:.0%} "
                               f"over {joint_limit.window_steps} steps")
                    break
            if gain_column is not None and k >= local_minimum.window_steps and (
                    at_local_minimum(row[cols[2]], raw[k - local_minimum.window_steps,
                                                       cols[2]],
                                     math.sqrt(v @ v), row[cols[10] + gain_column],
                                     stop_error, local_minimum)):
                status = RunStatus.LOCAL_MINIMUM
                message = (f"‖e‖ = {row[cols[2]]:.3g} stalled from t = {row[0]:.3f} s "
                           f"with ‖v‖/(λ‖e‖) below {local_minimum.max_descent_ratio:g}")
                break
            if time.monotonic() > deadline:
                status = RunStatus.MAX_WALL_TIME
                message = f"the wall-clock limit max_wall_s = {max_wall_s:g} s"
                break
        if tracking and status == RunStatus.MAX_STEPS:  # All its samples run.
            status = RunStatus.TRACKING
        elif (ride_through_lost and status == RunStatus.FEATURES_LOST
              and lost_in_a_row <= max_lost_steps):
            # Its samples ran out on a missed frame, not on features that stayed lost.
            status, message = RunStatus.MAX_STEPS, None
    except KeyboardInterrupt:
        status, message = RunStatus.INTERRUPTED, "interrupted (Ctrl-C or SIGTERM)"
    except Exception as e:  # The simulator's (or a system's) failure ends the run.
        status, message = RunStatus.SIMULATION_FAILED, f"{type(e).__name__}: {e}"
    raw = raw[:recorded]
    columns = trace_columns(k_s, n, n_q, optional, true_pixels=true_port is not None)
    if recorded == 0:  # Failed before its first sample: an empty trace.
        return ServoRun(Trace(columns), status, message)
    X_CO = raw[:, cols[3]:cols[4]].reshape(-1, 3, 4)
    pixels = camera.normalized_to_pixel(raw[:, cols[7]:cols[8]].reshape(len(raw), n, 2))
    data = np.column_stack([
        np.arange(len(raw)), raw[:, :cols[3]], X_CO[:, :, 3],
        theta_u_from_rotation(X_CO[:, :, :3]), raw[:, cols[4]:cols[7]],
        pixels.reshape(len(raw), -1), raw[:, cols[8]:cols[9]],
        pixel_error_rms(pixels, desired_pixels), raw[:, cols[9]:cols[11]],
    ] + ([pixel_error_rms(camera.normalized_to_pixel(
        raw[:, cols[11]:cols[12]].reshape(len(raw), n, 2)), desired_pixels)]
         if true_port else []))
    return ServoRun(Trace.FromArray(columns, data), status, message)


def _lost_message(t, s, visible):
    """Which points a FEATURES_LOST sample lost."""
    lost = [] if visible is None else np.flatnonzero(~(visible >= 0.5)).tolist()
    not_finite = np.flatnonzero(~np.isfinite(s)).tolist()
    parts = ([f"target points {lost} not visible"] if lost else []) + (
        [f"features {not_finite} not finite"] if not_finite else [])
    return f"features lost at t = {t:.3f} s: {'; '.join(parts) or 'lost'}"


def _divergence(recorded, v, Z, depth_limit):
    """Why a sample counts as ``diverged`` (None if it does not): a recorded value
    not finite, a twist whose norm overflows (the robot cannot execute it), a
    depth beyond ``depth_limit``."""
    # cond(L̂) = inf only says that L̂ lost rank (a status): not in ``recorded``.
    if not np.all(np.isfinite(recorded)):
        return "a recorded value (twist, pose, feature) is not finite"
    with np.errstate(over="ignore"):
        squared_norm = float(v @ v)
    if not math.isfinite(squared_norm):
        return f"the law's twist is too large to execute (‖v‖ = {math.hypot(*v):.3g})"
    if Z.max() > depth_limit:
        return (f"a depth {Z.max():.3g} m exceeds divergence_depth_ratio × the "
                f"largest initial or desired depth ({depth_limit:.3g} m)")
    return None


def run_built_loop(built, settings, *, simulator_hook=None, stop_when_lost=True,
                   ride_through_lost=False):
    """``run_servo_loop`` of a BuiltLoop with its scenario's ``settings``
    (ServoSettings: period, max_steps or a tracking run's duration, max_lost_s,
    max_wall_s): the goal's s* gives the pixel error, the BuiltLoop's
    ``joint_limit`` the joint-limit stop."""
    goal_pixels = built.camera.normalized_to_pixel(built.goal.s_star.reshape(-1, 2))
    return run_servo_loop(
        built.diagram, period=settings.period, max_steps=settings.run_steps,
        camera=built.camera, depth_limit=built.depth_limit, desired_pixels=goal_pixels,
        stop_when_lost=stop_when_lost, ride_through_lost=ride_through_lost,
        simulator_hook=simulator_hook,
        joint_limit=built.joint_limit, max_wall_s=settings.max_wall_s,
        tracking=settings.is_tracking_run,
        max_lost_steps=int(round(settings.max_lost_s / settings.period)),
        local_minimum=settings.local_minimum, stop_error=settings.convergence_threshold)
