"""Tests of drake_vs.estimation.stereo: midpoint triangulation against the points
the two images were made from, and the per-point statuses."""

import numpy as np
import numpy.testing as npt

from drake_vs.estimation import EstimationStatus, triangulate_stereo
from test_estimation_geometry import axis_angle, inverse, pose, project

# The right camera 0.12 m to the right of the left one, toed in by 3°.
X_LR = pose(axis_angle([0.0, 1.0, 0.1], np.radians(-3.0)), [0.12, 0.005, -0.01])


def _points(rng, count):
    return np.column_stack([rng.uniform(-0.4, 0.4, (count, 2)),
                            rng.uniform(0.4, 2.0, count)])


def test_exact_points_are_recovered():
    rng = np.random.default_rng(40)
    p_LP = _points(rng, 50)
    s_left, Z_L = project(np.eye(4), p_LP)
    s_right, Z_R = project(inverse(X_LR), p_LP)
    result = triangulate_stereo(s_left, s_right, X_LR)
    assert result.status == EstimationStatus.OK
    npt.assert_array_equal(result.point_status, EstimationStatus.OK)
    npt.assert_allclose(result.p_LP, p_LP, atol=1e-12)
    npt.assert_allclose(result.Z_L, Z_L, atol=1e-12)
    npt.assert_allclose(result.Z_R, Z_R, atol=1e-12)


def test_parallel_rays():
    """A point at infinity (both rays along the same direction) and a point on
    the baseline's line seen by a camera pair looking along the baseline."""
    direction = np.array([0.1, -0.05, 1.0])
    s_left = (direction / direction[2])[:2]
    d_R = X_LR[:3, :3].T @ direction
    s_right = (d_R / d_R[2])[:2]
    rng = np.random.default_rng(41)
    p_LP = _points(rng, 2)
    s_l, s_r = project(np.eye(4), p_LP)[0], project(inverse(X_LR), p_LP)[0]
    result = triangulate_stereo(np.vstack([s_l[:1], s_left, s_l[1:]]),
                                np.vstack([s_r[:1], s_right, s_r[1:]]), X_LR)
    npt.assert_array_equal(result.point_status, [EstimationStatus.OK,
                                                 EstimationStatus.PARALLEL,
                                                 EstimationStatus.OK])
    assert result.status == EstimationStatus.PARALLEL
    npt.assert_array_equal(result.p_LP[1], 0.0)
    npt.assert_allclose(result.p_LP[[0, 2]], p_LP, atol=1e-12)

    X_ahead = pose(np.eye(3), [0.0, 0.0, 0.2])  # Right camera straight ahead.
    result = triangulate_stereo([[0.0, 0.0]], [[0.0, 0.0]], X_ahead)
    npt.assert_array_equal(result.point_status, [EstimationStatus.PARALLEL])


def test_point_behind_a_camera():
    """Rays that meet behind the cameras: the point is returned, flagged BEHIND."""
    p_LP = np.array([[0.1, 0.2, -1.0]])
    s_left = p_LP[:, :2] / p_LP[:, 2:]
    p_RP = (p_LP - X_LR[:3, 3]) @ X_LR[:3, :3]
    s_right = p_RP[:, :2] / p_RP[:, 2:]
    result = triangulate_stereo(s_left, s_right, X_LR)
    assert result.status == EstimationStatus.BEHIND
    npt.assert_allclose(result.p_LP, p_LP, atol=1e-12)
    assert result.Z_L[0] < 0.0 and result.Z_R[0] < 0.0


def test_non_finite_rows_and_pose():
    rng = np.random.default_rng(42)
    p_LP = _points(rng, 3)
    s_left, s_right = project(np.eye(4), p_LP)[0], project(inverse(X_LR), p_LP)[0]
    s_left[1, 0] = np.nan
    result = triangulate_stereo(s_left, s_right, X_LR)
    npt.assert_array_equal(result.point_status, [0, EstimationStatus.NON_FINITE, 0])
    assert result.status == EstimationStatus.NON_FINITE
    assert np.all(np.isfinite(result.p_LP)) and np.all(np.isfinite(result.Z_R))
    npt.assert_allclose(result.p_LP[[0, 2]], p_LP[[0, 2]], atol=1e-12)

    bad_pose = X_LR.copy()
    bad_pose[0, 3] = np.inf
    result = triangulate_stereo(s_right, s_right, bad_pose)
    assert result.status == EstimationStatus.NON_FINITE
    assert np.all(np.isfinite(result.p_LP))
