"""Summary mode's fast path for IbvsPoints (drake_vs/batch/point_math.py,
point_engine.py) against the layer-2 definitions it specialises: the
projection, L_x (34.12) and its normal equations, the law's twist (34.5), the
camera's motion, and the generic engine's statuses, steps and summaries."""

import dataclasses

import numpy as np
import pytest

from drake_vs.batch import resolve_batch, simulate_summaries
from drake_vs.batch.engine import STATUSES, run_batch
from drake_vs.batch.fast_inverse import fast_inverse
from drake_vs.batch.point_engine import has_point_path, run_point_summaries
from drake_vs.batch.point_math import (normal_equations, pose_columns, pose_matrices,
                                       project_columns, solve_normal_equations,
                                       step_pose_columns)
from drake_vs.batch.random_starts import random_starts
from drake_vs.batch.records import SummaryRecorder
from drake_vs.batch.run import VALUES_EVERY
from drake_vs.batch.schemes import scheme_features
from drake_vs.control.law import pseudo_inverse, servo_velocity
from drake_vs.diagrams import free_camera
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.loops import scheme_configs as configs
from drake_vs.loops.law_configs import Adaptive
from drake_vs.loops.stall import LocalMinimumStop
from drake_vs.spatial import inverse_pose, rotation_from_theta_u, se3_exp

from fixtures_paths import REPO

EPS = np.finfo(float).eps


def _points(rng, N=200, n=4):
    """Random normalised points (n, N), depths and errors, as the loop meets them."""
    x, y = rng.uniform(-0.6, 0.6, (2, n, N))
    Z = rng.uniform(0.2, 3.0, (n, N))
    ex, ey = rng.normal(scale=0.1, size=(2, n, N))
    return x, y, Z, ex, ey


def _interleave(x, y):
    return np.stack([x.T, y.T], axis=-1).reshape(x.shape[1], -1)


def _full(A):
    """(N, 6, 6) of the entries A[i][j], i ≥ j."""
    M = np.empty((len(A[0][0]), 6, 6))
    for i in range(6):
        for j in range(i + 1):
            M[:, i, j] = M[:, j, i] = A[i][j]
    return M


def test_normal_equations_are_those_of_the_stacked_point_interaction_matrix():
    x, y, Z, ex, ey = _points(np.random.default_rng(0))
    L = point_interaction_matrix(_interleave(x, y), Z.T)  # (N, 8, 6), 34.12.
    e = _interleave(ex, ey)
    A, b = normal_equations(x, y, 1.0 / Z, ex, ey)
    LtL = np.swapaxes(L, -1, -2) @ L
    scale = np.abs(LtL).max(axis=(-2, -1))[:, None, None]
    np.testing.assert_allclose(_full(A) / scale, LtL / scale, rtol=0, atol=1e-13)
    Lte = (np.swapaxes(L, -1, -2) @ e[..., None])[..., 0]
    np.testing.assert_allclose(b.T, Lte, rtol=0, atol=1e-13 * np.abs(Lte).max())


def test_fast_twist_is_the_laws_twist_within_the_bound():
    x, y, Z, ex, ey = _points(np.random.default_rng(1))
    L = point_interaction_matrix(_interleave(x, y), Z.T)
    e = _interleave(ex, ey)
    gain = 0.7
    A, b = normal_equations(x, y, 1.0 / Z, ex, ey)
    solution, tau, ok = solve_normal_equations(A, b)
    assert ok.all()
    expected = servo_velocity(pseudo_inverse(L)[0], e, gain)  # 34.5 by the SVD.
    got = (-gain * solution).T
    # τ bounds cond(L)² (fast_inverse's proof) ...
    sv = np.linalg.svd(L, compute_uv=False)
    assert np.all(tau >= (sv[:, 0] / sv[:, -1]) ** 2 * (1 - 1e-12))
    # ... and the normal equations' rounding is about ε cond²: relative ε τ.
    error = np.linalg.norm(got - expected, axis=-1) / np.linalg.norm(expected, axis=-1)
    assert np.all(error <= 10 * EPS * tau)
    assert np.median(error) < 1e-12


def test_solve_refuses_a_matrix_without_full_rank():
    x, y, Z, ex, ey = _points(np.random.default_rng(2), N=3, n=2)  # 4×6: rank 4.
    _, tau, ok = solve_normal_equations(*normal_equations(x, y, 1.0 / Z, ex, ey))
    assert np.all(~ok | ~(tau < 1e6))


def _poses(rng, N):
    X = np.zeros((N, 4, 4))
    X[:, :3, :3] = rotation_from_theta_u(rng.normal(size=(N, 3)))
    X[:, :3, 3] = rng.normal(size=(N, 3))
    X[:, 3, 3] = 1.0
    return X


def test_projection_is_project_points_also_behind_the_camera():
    rng = np.random.default_rng(3)
    p_OP = rng.normal(scale=0.2, size=(4, 3))
    X_CO = _poses(rng, 100)
    X_CO[:, 2, 3] = rng.uniform(-0.5, 2.0, 100)  # Some points behind the camera.
    s, Z = project_points(X_CO, p_OP)
    x, y, Z_columns = project_columns(pose_columns(X_CO), p_OP)
    assert np.any(Z <= 0.0)
    np.testing.assert_allclose(Z_columns.T, Z, rtol=0, atol=1e-15)
    np.testing.assert_allclose(_interleave(x, y), s, rtol=1e-13, atol=1e-15)
    assert np.array_equal(pose_matrices(pose_columns(X_CO)), X_CO)


@pytest.mark.parametrize("angular_scale", [1.0, 1e-5, 0.0])
def test_pose_step_is_the_camera_moving_by_se3_exp(angular_scale):
    rng = np.random.default_rng(4)
    N, dt = 50, 0.04
    X_WC, X_WO = _poses(rng, N), _poses(rng, N)
    v = rng.normal(size=(N, 6))
    v[:, 3:] *= angular_scale  # Large, series-range and zero rotations.
    expected = inverse_pose(X_WC @ se3_exp(v, np.full(N, dt))) @ X_WO
    got = step_pose_columns(pose_columns(inverse_pose(X_WC) @ X_WO), v.T.copy(), dt)
    np.testing.assert_allclose(pose_matrices(got), expected, rtol=0, atol=1e-13)


def _scenarios():
    """Random starts that reach every outcome (converged, features lost, local
    minimum under low speed limits, diverged at the half turn), with constant
    gains (one per run) and the adaptive gain."""
    tutorial = free_camera.load_scenario(
        filename=str(REPO / "diagrams" / "free_camera_tutorial.yaml"))
    base = dataclasses.replace(tutorial, gain=2.0, max_steps=250, stop_error=1e-4)
    half_turn = free_camera.load_scenario(filename=str(
        REPO / "diagrams" / "free_camera_rot180_current.yaml")).X_CO_initial
    wide = (random_starts(base, 7, seed=7, max_rotation_deg=90.0)
            + random_starts(base, 3, seed=8, max_rotation_deg=175.0, distance=(0.4, 0.7))
            + [dataclasses.replace(base, X_CO_initial=half_turn)]
            # λT = 1.6: the law overshoots and the points leave the image.
            + random_starts(dataclasses.replace(base, gain=40.0), 6, seed=5))
    slow = dataclasses.replace(
        base, max_linear_speed=2e-3, max_angular_speed=2e-3, max_steps=200,
        local_minimum=LocalMinimumStop(window_steps=20, min_decrease=0.01,
                                       max_descent_ratio=100.0))
    return [wide, [dataclasses.replace(s, gain=Adaptive()) for s in wide],
            random_starts(slow, 4, seed=13)]


@pytest.mark.parametrize("which", [0, 1, 2], ids=["constant", "adaptive", "limited"])
def test_fast_path_ends_every_run_as_the_generic_engine(which):
    batch = resolve_batch(_scenarios()[which])
    assert has_point_path(batch.scheme)
    generic = SummaryRecorder(batch)
    with np.errstate(invalid="ignore", divide="ignore"):
        codes, steps = run_batch(batch, scheme_features(batch.scheme, batch.goal),
                                 inverse=fast_inverse, on_step=generic,
                                 values_every=VALUES_EVERY)
        fast = SummaryRecorder(batch)
        fast_codes, fast_steps = run_point_summaries(batch, fast, VALUES_EVERY)
    assert np.array_equal(fast_codes, codes)
    assert np.array_equal(fast_steps, steps)
    outcomes = {str(STATUSES[c]) for c in codes}
    assert outcomes >= [{"converged", "features_lost", "diverged"}, {"converged"},
                        {"local_minimum"}][which]
    # Reductions over the run that rounding does not move: the largest ‖e‖ and
    # depth (at the start), σ_min and cond where the samples are the same steps.
    for name in ("e_max", "depth_ratio", "sv_min", "cond_max"):
        np.testing.assert_allclose(getattr(fast, name), getattr(generic, name),
                                   rtol=1e-9, err_msg=name)


def test_only_the_current_measured_point_scheme_takes_the_fast_path():
    assert has_point_path(configs.IbvsPoints(interaction="current"))
    for scheme in (configs.IbvsPoints(interaction="desired"),
                   configs.IbvsPoints(interaction="mean"),
                   configs.IbvsPoints(interaction="current", depth="desired"),
                   configs.PbvsCto(), configs.IbvsPolar()):
        assert not has_point_path(scheme)


def test_two_workers_refuse_what_one_refuses():
    # The workers start while the scenarios are checked: a bad one still fails
    # the call with the one-line ValueError naming the field.
    tutorial = free_camera.load_scenario(
        filename=str(REPO / "diagrams" / "free_camera_tutorial.yaml"))
    scenarios = [tutorial, dataclasses.replace(tutorial, stop_error=1e-3)]
    for workers in (1, 2):
        with pytest.raises(ValueError, match="^stop_error: scenarios\\[1\\] differs"):
            simulate_summaries(scenarios, workers=workers)


def test_runs_cut_at_max_steps_keep_their_last_step():
    tutorial = free_camera.load_scenario(
        filename=str(REPO / "diagrams" / "free_camera_tutorial.yaml"))
    batch = resolve_batch(random_starts(dataclasses.replace(tutorial, max_steps=5), 6,
                                        seed=21))
    generic, fast = SummaryRecorder(batch), SummaryRecorder(batch)
    with np.errstate(invalid="ignore", divide="ignore"):
        codes, steps = run_batch(batch, scheme_features(batch.scheme, batch.goal),
                                 inverse=fast_inverse, on_step=generic,
                                 values_every=VALUES_EVERY)
        fast_codes, fast_steps = run_point_summaries(batch, fast, VALUES_EVERY)
    assert {str(STATUSES[c]) for c in fast_codes} == {"max_steps"}
    assert np.array_equal(fast_codes, codes) and np.array_equal(fast_steps, steps)
    # Five steps of rounding apart: the pose and ‖e‖ of the fifth step, not the sixth.
    np.testing.assert_allclose(fast.X_CO, generic.X_CO, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.e_final, generic.e_final, rtol=1e-10)
