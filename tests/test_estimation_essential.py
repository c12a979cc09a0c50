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


def _views(rng, p_OP):
    """A desired and a current view with a good baseline (≥ 0.15 m)."""
    while True:
        X_CdO, X_CO = look_at(rng), look_at(rng)
        X_CdC = X_CdO @ inverse(X_CO)
        if np.linalg.norm(X_CdC[:3, 3]) > 0.15:
            return X_CdO, X_CO, X_CdC


def test_exact_points_recover_rotation_and_translation_direction():
    rng = np.random.default_rng(30)
    for count in (5, 6, 10):
        for _ in range(5):
            p_OP = box_points(rng, count)
            X_CdO, X_CO, X_CdC = _views(rng, p_OP)
            s, s_star = project(X_CO, p_OP)[0], project(X_CdO, p_OP)[0]
            result = estimate_essential(s, s_star)
            if count == 5 and result.status == EstimationStatus.AMBIGUOUS:
                continue  # Several roots of the five-point solver are physical.
            assert result.status == EstimationStatus.OK, count
            assert result.inliers == count
            assert rotation_error_deg(result.R_CdC, X_CdC[:3, :3]) < 1e-6
            direction = X_CdC[:3, 3] / np.linalg.norm(X_CdC[:3, 3])
            npt.assert_allclose(result.p_CdC_direction, direction, atol=1e-6)
            # xᵀ E x* = 0, and E = [ᶜt_c*]× ᶜR_c* with a unit translation.
            x = np.column_stack([s, np.ones(count)])
            x_star = np.column_stack([s_star, np.ones(count)])
            npt.assert_allclose(np.sum(x * (x_star @ result.E.T), axis=1), 0.0,
                                atol=1e-9)
            X_CCd = X_CO @ inverse(X_CdO)
            t = X_CCd[:3, 3] / np.linalg.norm(X_CCd[:3, 3])
            t_cross = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
            npt.assert_allclose(result.E, t_cross @ X_CCd[:3, :3], atol=1e-6)
            assert result.parallax > 0.01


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
