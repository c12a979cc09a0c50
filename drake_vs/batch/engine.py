"""N free-camera runs advanced together, one control period a step, as the Drake
loop advances one (diagrams/free_camera.py, stepped by ``run_servo_loop``).

Step k of a run, as the diagram computes it at t_k = k·T: the camera pose
X_WC(t_k) = X_WC(t_(k−1)) · exp((t_k − t_(k−1)) v̂) (the applied twist held over
the period, FreeFlyingCamera), the exact projection of the target (PointProjector),
the scheme's s, s*, L̂, L̂⁺ and cond(L̂), the law's step v = −λ L̂⁺ e (34.5) with
its statuses (servo_step), the twist applied (saturated, FreeFlyingCamera), then
the runner's stop rules. A run that stops leaves the active arrays.
"""

import math
import time

import numpy as np
from pydrake.math import RigidTransform

from drake_vs.control.diagnostics import condition_number
from drake_vs.control.law import adaptive_gain_value, pseudo_inverse, saturate_twist
from drake_vs.control.servo import servo_step
from drake_vs.control.status import ServoStatus
from drake_vs.features.points import project_points
from drake_vs.loops.stall import at_local_minimum
from drake_vs.loops.status import RunStatus
from drake_vs.spatial import inverse_pose, se3_exp

__all__ = ["InverseSample", "PHASES", "PhaseClock", "STATUSES", "StepSample", "exact_inverse",
           "gain_of_error", "run_batch"]

# RunStatus values by code, for the arrays of the engine.
STATUSES = (RunStatus.MAX_STEPS, RunStatus.CONVERGED, RunStatus.FEATURES_LOST,
            RunStatus.DIVERGED, RunStatus.LOCAL_MINIMUM)
_RUNNING, _CONVERGED, _LOST, _DIVERGED, _LOCAL_MINIMUM = range(len(STATUSES))


class InverseSample:
    """What an ``inverse`` gives for N samples of L̂: ``L_pinv`` (N, 6, k),
    ``cond`` (N,) for the law's SINGULAR test, and the values a summary keeps,
    ``cond_value`` = cond(L̂) and ``sv_min`` = σ_min(L̂) (N,), NaN where not
    computed."""

    __slots__ = ("L_pinv", "cond", "cond_value", "sv_min")


def exact_inverse(L, values=True):
    """The InverseSample of L̂ (N, k, 6) as the scheme systems compute it: the SVD
    pseudo-inverse and cond = σ_max/σ_min, inf below full rank."""
    L_pinv, rank, sv = pseudo_inverse(L)
    result = InverseSample()
    result.L_pinv = L_pinv
    result.cond = result.cond_value = condition_number(sv, rank)
    result.sv_min = sv[:, -1]
    return result


class StepSample:
    """Step k of the active runs (leading axis: the active runs, ``ids`` their
    indices in the batch): what a trace row or a summary needs of it."""

    __slots__ = ("k", "ids", "X_CO", "s_img", "Z", "scheme", "inverse", "v",
                 "e_norm", "code", "gain", "scale")


def _applied(v, max_linear_speed, max_angular_speed):
    """(the twist FreeFlyingCamera applies, its command_scale): 0 for a command
    that is not finite, else the command scaled to the speed limits."""
    with np.errstate(over="ignore", invalid="ignore"):
        ok = np.isfinite(np.sum(v * v, axis=-1))
    v = np.where(ok[:, None], v, 0.0)
    if math.isinf(max_linear_speed) and math.isinf(max_angular_speed):
        return v, ok.astype(float)
    v, scale = saturate_twist(v, max_linear_speed, max_angular_speed)
    return v, np.where(ok, scale, 0.0)


def gain_of_error(gain, e):
    """The controller's λ of the error e (N, k): λ(‖e‖∞) from (λ0, λ∞, λ'0)."""
    if np.array_equal(gain[:, 0], gain[:, 1]):  # Constant gains: λ0 = λ∞ exactly.
        return gain[:, 0]
    with np.errstate(invalid="ignore"):
        x = np.max(np.abs(e), axis=-1)
    return adaptive_gain_value(x, gain[:, 0], gain[:, 1], gain[:, 2])


def _batched_poses(X_WC, X_WO):
    """X_CO = X_WC⁻¹ X_WO, batched."""
    return inverse_pose(X_WC) @ X_WO


def _batched_motion(X_WC, v, dt):
    """X_WC · exp(dt v̂) (the applied twist held over the period), batched."""
    return X_WC @ se3_exp(v, np.full(len(v), dt))


def _drake_poses(X_WC, X_WO):
    """X_CO as the point sensor computes it (RigidTransform.InvertAndCompose),
    sample by sample: the Drake loop's rounding."""
    return np.array([RigidTransform.MakeUnchecked(a[:3]).InvertAndCompose(
        RigidTransform.MakeUnchecked(b[:3])).GetAsMatrix4() for a, b in zip(X_WC, X_WO)])


def _drake_motion(X_WC, v, dt):
    """FreeFlyingCamera's X_WC(t_k) · exp(dt v̂), sample by sample."""
    X = X_WC.copy()
    for i in range(len(X)):
        X[i, :3] = X_WC[i, :3] @ se3_exp(v[i], dt)
    return X


def run_batch(batch, features, *, inverse=exact_inverse, on_step=None,
              drake_rounding=False, values_every=1, phases=None):
    """Runs every scenario of ``batch`` (a BatchSetup) to its stop.

    Args:
        features: the scheme's batched feature function (``scheme_features``).
        inverse: (L̂, values) → InverseSample, ``exact_inverse`` or a faster one
            that gives the same statuses; ``values`` (every ``values_every``-th
            step) asks for the exact cond(L̂) and σ_min too.
        on_step: called with each step's StepSample (before the runs that stop
            there leave).
        drake_rounding: compute X_CO and the camera's motion sample by sample,
            with the Drake loop's operations (its bits, where the loop is
            sensitive to them), instead of batched.
        phases: a dict that, if given, accumulates the wall seconds of each
            phase of the steps (PHASES) for a benchmark.

    Returns:
        (status codes (N,) indexing STATUSES, steps (N,): the rows each run has).
    """
    setup = batch.setup
    camera, p_OP, n = setup.camera, setup.p_OP, len(setup.p_OP)
    period, lm = batch.period, batch.local_minimum
    window = lm.window_steps if lm.enabled else None
    N = batch.size
    status = np.full(N, _RUNNING)
    steps = np.zeros(N, dtype=int)
    history = np.full((window or 1, N), np.nan)  # ‖e‖ of the last W steps.
    ids = np.arange(N)
    # The active runs' arrays, compacted as runs stop.
    X_WC, X_WO, gain = batch.X_WC_initial.copy(), batch.X_WO, batch.gain
    limit = batch.depth_limit
    poses, motion = ((_drake_poses, _drake_motion) if drake_rounding
                     else (_batched_poses, _batched_motion))
    clock = PhaseClock(phases)
    for k in range(batch.max_steps):
        clock.start()
        X_CO = poses(X_WC, X_WO)
        s_img, Z = project_points(X_CO, p_OP)
        visible = (Z > 0.0) & camera.contains_normalized(s_img.reshape(-1, n, 2))
        clock.lap("projection")
        f = features(X_CO, s_img, Z)
        clock.lap("interaction_matrix")
        inverted = inverse(f.L, k % values_every == 0)
        clock.lap("inverse_and_condition")
        with np.errstate(invalid="ignore"):
            lam = gain_of_error(gain, f.s - f.s_star)
        command = servo_step(f.s, f.s_star, inverted.L_pinv, lam, visible=visible,
                             condition_number=inverted.cond,
                             convergence_threshold=batch.stop_error)
        code = command.status
        lost = code == ServoStatus.FEATURES_LOST
        if lost.any():  # λ of the error output, whose entries not finite are 0.
            lam = np.where(lost, gain_of_error(gain, command.error), lam)
        v, e = command.camera_twist, command.error
        clock.lap("law")
        s_finite = np.isfinite(f.s).all(axis=-1)
        e_norm = np.where(s_finite, np.sqrt(np.sum(e * e, axis=-1)), np.nan)
        applied, scale = _applied(v, batch.max_linear_speed, batch.max_angular_speed)
        steps[ids] = k + 1
        # The runner's stop rules, in its order.
        stop = np.full(len(ids), _RUNNING)
        with np.errstate(over="ignore", invalid="ignore"):
            squared = np.sum(v * v, axis=-1)
            recorded = (np.isfinite(v).all(axis=-1) & np.isfinite(e_norm) & s_finite
                        & np.isfinite(X_CO[:, :3, :]).all(axis=(-2, -1)))
            diverged = ~recorded | ~np.isfinite(squared) | (Z.max(axis=-1) > limit)
        if window is not None and k >= window:
            minimum = at_local_minimum(e_norm, history[k % window, ids], np.sqrt(squared),
                                       lam, batch.stop_error, lm)
            stop[minimum] = _LOCAL_MINIMUM
        stop[diverged] = _DIVERGED
        stop[lost] = _LOST
        stop[code == ServoStatus.CONVERGED] = _CONVERGED
        if window is not None:
            history[k % window, ids] = e_norm
        if on_step is not None:
            sample = StepSample()
            (sample.k, sample.ids, sample.X_CO, sample.s_img, sample.Z, sample.scheme,
             sample.inverse, sample.v, sample.e_norm, sample.code, sample.gain,
             sample.scale) = (k, ids, X_CO, s_img, Z, f, inverted, v, e_norm, code,
                              lam, scale)
            on_step(sample)
        done = stop != _RUNNING
        status[ids[done]] = stop[done]
        keep = ~done
        if not keep.any():
            break
        if not keep.all():
            ids, X_WC, X_WO = ids[keep], X_WC[keep], X_WO[keep]
            gain, limit = gain[keep], limit[keep]
            applied = applied[keep]
        # t_(k+1) − t_k as the simulator's clock gives it.
        dt = (k + 1) * period - k * period
        clock.lap("bookkeeping")
        X_WC = motion(X_WC, applied, dt)
        clock.lap("se3_step")
    return status, steps


# The phases of a step that ``run_batch`` can time.
PHASES = ("projection", "interaction_matrix", "inverse_and_condition", "law",
          "se3_step", "bookkeeping")


class PhaseClock:
    """Adds the time since the last lap to ``phases[name]`` (nothing if None)."""

    def __init__(self, phases):
        self._phases = phases
        if phases is not None:
            for name in PHASES:
                phases.setdefault(name, 0.0)

    def start(self):
        if self._phases is not None:
            self._last = time.perf_counter()

    def lap(self, name):
        if self._phases is not None:
            now = time.perf_counter()
            self._phases[name] += now - self._last
            self._last = now
