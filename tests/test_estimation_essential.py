"""Tests of drake_vs.estimation.epipolar: the essential matrix and the pose up to
scale on exact synthetic images, and the degeneracies near convergence."""

import numpy as np
import numpy.testing as npt

from drake_vs.estimation import EstimationStatus, estimate_essential
from drake_vs.scenes.arm import TARGET_POINTS_O
from test_estimation_geometry import (
    axis_angle,
    box_points,
    inverse,
    look_at,
    planar_points,
    pose,
    project,
    rotation_error_deg,
)

OK, AMBIGUOUS = EstimationStatus.OK, EstimationStatus.AMBIGUOUS
# The data are exact, so a recovered pose differs from the true one by the
# solver's round-off only (measured: ≤ 2e-10° and 1e-12 on these cases), while
# every other root of the five-point solver here is more than 40° away: 1e-6
# tells the true root from any other with nine orders of magnitude to spare.
ROTATION_TOL_DEG = 1e-6
DIRECTION_TOL = 1e-6
# The status of each of the five 5-point cases of seed 30. Five matches fit all
# the (up to 10) real roots of the five-point polynomial exactly; the roots
# that put all five points in front of both cameras are, case by case, 3, 2, 2,
# 2 and 1 (this is geometry, not round-off: the wrong ones are ≥ 40° off), so
# the first four are AMBIGUOUS and only the last is determined.
FIVE_POINT_STATUSES = (AMBIGUOUS, AMBIGUOUS, AMBIGUOUS, AMBIGUOUS, OK)


def _cross(t):
    return np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])


def _views(rng, p_OP):
    """A desired and a current view with a good baseline (≥ 0.15 m)."""
    while True:
        X_CdO, X_CO = look_at(rng), look_at(rng)
        X_CdC = X_CdO @ inverse(X_CO)
        if np.linalg.norm(X_CdC[:3, 3]) > 0.15:
            return X_CdO, X_CO, X_CdC


def _assert_true_pose(result, X_CdC):
    """The result's ᶜ*R_c and ᶜ*t_c direction are those of X_CdC, and its E is
    [ᶜt_c*]× ᶜR_c* with a unit translation."""
    assert rotation_error_deg(result.R_CdC, X_CdC[:3, :3]) < ROTATION_TOL_DEG
    direction = X_CdC[:3, 3] / np.linalg.norm(X_CdC[:3, 3])
    npt.assert_allclose(result.p_CdC_direction, direction, atol=DIRECTION_TOL)
    X_CCd = inverse(X_CdC)
    t = X_CCd[:3, 3] / np.linalg.norm(X_CCd[:3, 3])
    npt.assert_allclose(result.E, _cross(t) @ X_CCd[:3, :3], atol=DIRECTION_TOL)


def _assert_explains_the_matches(result, s, s_star):
    """The returned pose is a physical solution of the matches, whatever root it
    is: xᵀ E x* = 0 for every match, E = [ᶜt_c*]× ᶜR_c* of the returned
    R_CdC and direction, and every point triangulates in front of both cameras."""
    n = s.shape[0]
    x = np.column_stack([s, np.ones(n)])
    x_star = np.column_stack([s_star, np.ones(n)])
    npt.assert_allclose(np.sum(x * (x_star @ result.E.T), axis=1), 0.0, atol=1e-9)
    R, p = result.R_CdC, result.p_CdC_direction
    npt.assert_allclose(np.linalg.norm(p), 1.0, atol=1e-12)
    npt.assert_allclose(result.E, _cross(-R.T @ p) @ R.T, atol=1e-12)
    for b_star, b in zip(x_star, x):
        # In C*: λ* x* = ᶜ*t_c + λ ᶜ*R_c x, the two rays meeting at the point.
        A = np.column_stack([b_star, -R @ b])
        depths, *_ = np.linalg.lstsq(A, p, rcond=None)
        npt.assert_allclose(A @ depths, p, atol=1e-9)
        assert np.all(depths > 0.0), depths


def test_exact_points_recover_rotation_and_translation_direction():
    rng = np.random.default_rng(30)
    # One more point, to resolve the five-point ambiguity (any box point is in
    # front of every look_at camera); its own generator keeps the cases of seed
    # 30 unchanged.
    p_extra = box_points(np.random.default_rng(35), 1)
    for count in (5, 6, 10):
        for case in range(5):
            p_OP = box_points(rng, count)
            X_CdO, X_CO, X_CdC = _views(rng, p_OP)
            s, s_star = project(X_CO, p_OP)[0], project(X_CdO, p_OP)[0]
            result = estimate_essential(s, s_star)
            expected = FIVE_POINT_STATUSES[case] if count == 5 else OK
            assert result.status == expected, (count, case)
            assert result.inliers == count
            assert result.parallax > 0.01
            _assert_explains_the_matches(result, s, s_star)
            if expected == OK:
                assert result.candidates == ()
                _assert_true_pose(result, X_CdC)
            else:
                # Several roots are physical and the result holds one of them
                # (case 2's is 49° from the true pose): the true pose is
                # exactly one of the candidates listed, and a sixth match of the
                # same views rejects every root but it.
                assert len(result.candidates) >= 2
                npt.assert_array_equal(result.candidates[0][0], result.R_CdC)
                npt.assert_array_equal(result.candidates[0][1], result.p_CdC_direction)
                direction = X_CdC[:3, 3] / np.linalg.norm(X_CdC[:3, 3])
                assert sum(rotation_error_deg(R, X_CdC[:3, :3]) < ROTATION_TOL_DEG
                           and np.abs(p - direction).max() < DIRECTION_TOL
                           for R, p in result.candidates) == 1, case
                p_six = np.vstack([p_OP, p_extra])
                s6, s6_star = project(X_CO, p_six)[0], project(X_CdO, p_six)[0]
                six = estimate_essential(s6, s6_star)
                assert six.status == OK and six.inliers == 6, (case, six.status)
                _assert_true_pose(six, X_CdC)


def test_pure_rotation_is_degenerate_but_gives_the_rotation():
    rng = np.random.default_rng(31)
    p_OP = box_points(rng, 10)
    X_CdO = look_at(rng)
    X_CdC = pose(axis_angle([0.2, 1.0, -0.3], np.radians(12.0)), np.zeros(3))
    X_CO = inverse(X_CdC) @ X_CdO
    s, s_star = project(X_CO, p_OP)[0], project(X_CdO, p_OP)[0]
    result = estimate_essential(s, s_star)
    assert result.status == EstimationStatus.DEGENERATE
    assert result.parallax < 1e-12
    assert rotation_error_deg(result.R_CdC, X_CdC[:3, :3]) < 1e-9
    npt.assert_array_equal(result.p_CdC_direction, 0.0)
    npt.assert_array_equal(result.E, 0.0)


def test_near_convergence_is_degenerate():
    """s ≈ s*: the camera 0.2 mm and 0.01° from the desired pose; and s = s*."""
    rng = np.random.default_rng(32)
    p_OP = box_points(rng, 10)
    X_CdO = look_at(rng)
    X_CdC = pose(axis_angle([1.0, 0.0, 0.5], np.radians(0.01)), [2e-4, -1e-4, 1e-4])
    s_star = project(X_CdO, p_OP)[0]
    for s in (project(inverse(X_CdC) @ X_CdO, p_OP)[0], s_star.copy()):
        result = estimate_essential(s, s_star)
        assert result.status == EstimationStatus.DEGENERATE
        assert result.parallax < 1e-3
        assert np.all(np.isfinite(result.R_CdC))
    # The same small motion, 100 times larger, is not.
    X_far = pose(axis_angle([1.0, 0.0, 0.5], np.radians(1.0)), [0.02, -0.01, 0.01])
    result = estimate_essential(project(inverse(X_far) @ X_CdO, p_OP)[0], s_star)
    assert result.status == EstimationStatus.OK
    assert rotation_error_deg(result.R_CdC, X_far[:3, :3]) < 1e-5


def test_coplanar_points_are_ambiguous():
    """Two essential matrices explain the matches of a plane exactly."""
    rng = np.random.default_rng(33)
    p_OP = planar_points(rng, 8)[0]
    X_CdO, X_CO, _ = _views(rng, p_OP)
    s, s_star = project(X_CO, p_OP)[0], project(X_CdO, p_OP)[0]
    result = estimate_essential(s, s_star)
    assert result.status == EstimationStatus.AMBIGUOUS
    x = np.column_stack([s, np.ones(8)])
    x_star = np.column_stack([s_star, np.ones(8)])
    npt.assert_allclose(np.sum(x * (x_star @ result.E.T), axis=1), 0.0, atol=1e-6)


def test_four_target_points_are_too_few():
    s = project(look_at(np.random.default_rng(34)), TARGET_POINTS_O)[0]
    result = estimate_essential(s, s + 0.05)
    assert result.status == EstimationStatus.TOO_FEW_POINTS
    npt.assert_array_equal(result.R_CdC, np.eye(3))
