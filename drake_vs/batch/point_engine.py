"""Summary mode's fast path for IbvsPoints (interaction current, measured
depths): ``run_batch``'s steps, stop rules and summary reductions on the
struct-of-arrays columns of point_math.py. A sample whose L̂⁺ the normal
equations do not provably give (fast_inverse.py's bound, τ ≥ FAST_CONDITION²,
rank lost, L̂ not formed) takes the scheme's generic features and the SVD
(``exact_inverse``), as ``fast_inverse`` sends it there.
"""

import math

import numpy as np

from drake_vs.batch.engine import STATUSES, PhaseClock, exact_inverse, gain_of_error
from drake_vs.batch.fast_inverse import FAST_CONDITION
from drake_vs.batch.point_math import (normal_equations, pose_columns, pose_matrices,
                                       project_columns, solve_normal_equations,
                                       step_pose_columns)
from drake_vs.batch.schemes import scheme_features
from drake_vs.control.law import saturate_twist, servo_velocity
from drake_vs.loops import scheme_configs as configs
from drake_vs.loops.stall import at_local_minimum
from drake_vs.loops.status import RunStatus
from drake_vs.spatial import inverse_pose

__all__ = ["has_point_path", "run_point_summaries"]

_RUNNING, _CONVERGED, _LOST, _DIVERGED, _LOCAL_MINIMUM = (STATUSES.index(s) for s in (
    RunStatus.MAX_STEPS, RunStatus.CONVERGED, RunStatus.FEATURES_LOST, RunStatus.DIVERGED,
    RunStatus.LOCAL_MINIMUM))
# The per-run reductions a summary keeps (rows of the ``kept`` array).
_E_FINAL, _E_MAX, _DEPTH_RATIO, _SV_MIN, _COND_MAX = range(5)


def has_point_path(scheme):
    """Whether ``run_point_summaries`` runs the scheme: IbvsPoints whose L̂ is the
    current L_x at the measured depths."""
    return (type(scheme) is configs.IbvsPoints and scheme.interaction == "current"
            and scheme.depth == "measured")


def _interleaved(x, y):
    """(x, y) (n, N) → s (N, 2n) = (x_1, y_1, …), the layer-2 layout."""
    return np.stack([x, y], axis=-1).transpose(1, 0, 2).reshape(x.shape[1], -1)


def run_point_summaries(batch, recorder, values_every, phases=None):
    """Runs every scenario of ``batch`` to its stop, filling ``recorder`` (a
    SummaryRecorder) as ``run_batch`` with it as ``on_step`` would; the exact
    cond(L̂), σ_min of the fast samples every ``values_every``-th step.
    ``phases``: as ``run_batch``'s, the wall seconds of each of PHASES.

    Returns:
        (status codes (N,) indexing STATUSES, steps (N,)).
    """
    setup, goal = batch.setup, batch.goal
    camera, p_OP = setup.camera, np.asarray(setup.p_OP, dtype=float)
    n = len(p_OP)
    features = scheme_features(batch.scheme, goal)
    x_star, y_star = (c[:, None] for c in goal.s_star.reshape(n, 2).T)
    lm = batch.local_minimum
    window = lm.window_steps if lm.enabled else None
    saturated = not (math.isinf(batch.max_linear_speed)
                     and math.isinf(batch.max_angular_speed))
    N = batch.size
    status = np.full(N, _RUNNING)
    steps = np.zeros(N, dtype=int)
    ids = np.arange(N)
    X = pose_columns(inverse_pose(batch.X_WC_initial) @ batch.X_WO)
    gain, limit = batch.gain, batch.depth_limit
    reference = recorder._reference_depth
    kept = np.empty((5, N))
    kept[_E_FINAL], kept[_SV_MIN] = np.nan, np.inf
    kept[_E_MAX] = kept[_DEPTH_RATIO] = kept[_COND_MAX] = -np.inf
    history = np.full((window or 1, N), np.nan)
    constant_gain = np.array_equal(gain[:, 0], gain[:, 1])  # λ0 = λ∞: λ = λ0 (_gain).
    clock = PhaseClock(phases)
    X_recorded = X
    for k in range(batch.max_steps):
        clock.start()
        m = len(ids)
        x, y, Z = project_columns(X, p_OP)
        ex, ey = x - x_star, y - y_star
        e_squared = np.sum(ex * ex, axis=0) + np.sum(ey * ey, axis=0)
        visible = (Z > 0.0) & camera.contains_normalized(np.stack([x, y], axis=-1))
        lost = ~np.isfinite(e_squared) | ~visible.all(axis=0)
        odd = lost.any()  # Only then can an entry of e be not finite.
        if odd:
            ex, ey = (np.where(np.isfinite(c), c, 0.0) for c in (ex, ey))
        clock.lap("projection")
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            A, b = normal_equations(x, y, 1.0 / Z, ex, ey)
            clock.lap("interaction_matrix")
            solution, tau, ok = solve_normal_equations(A, b)
        fast = ok & (tau < FAST_CONDITION**2) & (Z.min(axis=0) > 0.0)
        lam = gain[:, 0] if constant_gain else gain_of_error(gain, np.concatenate([ex, ey]).T)
        with np.errstate(invalid="ignore", over="ignore"):
            v = -lam * solution
        sv_min = np.full(m, np.nan)
        cond = np.full(m, np.nan)
        if k % values_every == 0 and fast.any():
            mu = np.linalg.eigvalsh(_matrices(A, fast))
            cond[fast] = np.sqrt(mu[:, -1] / mu[:, 0])
            sv_min[fast] = np.sqrt(mu[:, 0])
        if not fast.all():  # The generic scheme and the SVD (fast_inverse's slow path).
            slow = np.flatnonzero(~fast)
            s = _interleaved(x[:, slow], y[:, slow])
            L = features(pose_matrices(X[..., slow]), s, Z[:, slow].T).L
            exact = exact_inverse(L)
            e = _interleaved(ex[:, slow], ey[:, slow])
            with np.errstate(invalid="ignore", over="ignore"):
                v[:, slow] = servo_velocity(exact.L_pinv, e,
                                            np.where(lost[slow], 1.0, lam[slow])).T
            cond[slow], sv_min[slow] = exact.cond, exact.sv_min
        clock.lap("inverse_and_condition")
        # servo_step's statuses: lost, a twist not finite (zero), converged.
        with np.errstate(invalid="ignore", over="ignore"):
            v_squared = np.sum(v * v, axis=0)
        bad = ~lost & ~np.isfinite(v_squared)
        if odd or bad.any():
            v[:, lost | bad] = 0.0
            v_squared[lost | bad] = 0.0
        e_norm = np.sqrt(e_squared)
        clock.lap("law")
        converged = ~lost & ~bad & (e_norm < batch.stop_error)
        if odd:  # The error output's norm, NaN where s is not finite.
            s_finite = np.isfinite(x).all(axis=0) & np.isfinite(y).all(axis=0)
            e_norm = np.where(s_finite, np.sqrt(np.sum(ex * ex, axis=0)
                                                + np.sum(ey * ey, axis=0)), np.nan)
        # The recorder's reductions (SummaryRecorder), for the active runs.
        kept[_E_FINAL] = e_norm
        np.fmax(kept[_E_MAX], e_norm, out=kept[_E_MAX])
        Z_max = Z.max(axis=0)
        np.fmax(kept[_DEPTH_RATIO], Z_max / reference, out=kept[_DEPTH_RATIO])
        np.fmin(kept[_SV_MIN], sv_min, out=kept[_SV_MIN])
        np.fmax(kept[_COND_MAX], cond, out=kept[_COND_MAX])
        steps[ids] = k + 1
        # The runner's stop rules, in its order (run_batch).
        with np.errstate(invalid="ignore", over="ignore"):
            finite = np.isfinite(e_norm + np.sum(X, axis=(0, 1)))
        if not finite.all():
            finite &= np.isfinite(X).all(axis=(0, 1)) & np.isfinite(e_norm)
        stop = np.full(m, _RUNNING)
        if window is not None and k >= window:
            minimum = at_local_minimum(e_norm, history[k % window], np.sqrt(v_squared),
                                       lam, batch.stop_error, lm)
            stop[minimum] = _LOCAL_MINIMUM
        stop[~finite | (Z_max > limit)] = _DIVERGED
        stop[lost] = _LOST
        stop[converged] = _CONVERGED
        if window is not None:
            history[k % window] = e_norm
        done = stop != _RUNNING
        if done.any():
            _flush(recorder, ids[done], kept[:, done], X[..., done])
            status[ids[done]] = stop[done]
            keep = ~done
            if not keep.any():
                break
            ids, X, gain, limit = ids[keep], X[..., keep], gain[keep], limit[keep]
            reference, kept, history = reference[keep], kept[:, keep], history[:, keep]
            v = v[:, keep]
        if saturated:
            v = saturate_twist(v.T, batch.max_linear_speed, batch.max_angular_speed)[0].T
        X_recorded = X
        clock.lap("bookkeeping")
        X = step_pose_columns(X, v, (k + 1) * batch.period - k * batch.period)
        clock.lap("se3_step")
    else:  # max_steps reached: the reductions of the runs still going.
        _flush(recorder, ids, kept, X_recorded)
    return status, steps


def _matrices(A, rows):
    """The (rows, 6, 6) matrices of the entries A[i][j] (i ≥ j) at ``rows``."""
    M = np.empty((int(np.count_nonzero(rows)), 6, 6))
    for i in range(6):
        for j in range(i + 1):
            M[:, i, j] = M[:, j, i] = A[i][j][rows]
    return M


def _flush(recorder, ids, kept, X):
    """The reductions of the runs ``ids`` that stop, into the recorder."""
    recorder.e_final[ids] = kept[_E_FINAL]
    recorder.e_max[ids] = kept[_E_MAX]
    recorder.depth_ratio[ids] = kept[_DEPTH_RATIO]
    recorder.sv_min[ids] = kept[_SV_MIN]
    recorder.cond_max[ids] = kept[_COND_MAX]
    recorder.X_CO[ids] = pose_matrices(X)
