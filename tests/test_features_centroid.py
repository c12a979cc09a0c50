"""Tests of drake_vs.features.centroid: the centroid of n points and its 2×6
interaction matrix, against the centroid's own motion under a small camera twist
(central differences of the exactly projected points) and closed forms."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.features.centroid import centroid_feature, centroid_interaction_matrix
from drake_vs.features.points import project_points
from drake_vs.spatial import inverse_pose, se3_exp
from fixtures_reference_math import pose_from_rpy

# Five points, not coplanar, not symmetric: the centroid's L is then not the
# L of a single point at the centroid (the mean of x·y is not x̄·ȳ).
P_OP = np.array([[-0.12, -0.08, 0.00],
                 [0.10, -0.11, 0.03],
                 [0.14, 0.09, -0.05],
                 [-0.07, 0.13, 0.02],
                 [0.02, 0.01, 0.10]])
POSES = [
    pose_from_rpy([0.0, 0.0, 0.0], [0.0, 0.0, 0.6]),
    pose_from_rpy([0.2, -0.3, 0.5], [0.08, -0.05, 0.8]),
    pose_from_rpy([-0.4, 0.25, -1.2], [-0.15, 0.1, 1.4]),
]


def _centroid_after_motion(X_CO, v_c, dt):
    """The centroid seen from the camera moved by the body twist v_c for dt:
    X_C'O = exp(dt v̂_c)⁻¹ X_CO."""
    s, _ = project_points(inverse_pose(se3_exp(v_c, dt)) @ X_CO, P_OP)
    return s.reshape(-1, 2).mean(axis=0)


def test_centroid_is_the_mean_of_the_points():
    s = np.array([0.1, -0.2, 0.3, 0.4, -0.7, 0.1])
    npt.assert_allclose(centroid_feature(s), [(0.1 + 0.3 - 0.7) / 3, (-0.2 + 0.4 + 0.1) / 3],
                        atol=1e-15)
    npt.assert_array_equal(centroid_feature([0.25, -0.5]), [0.25, -0.5])


@pytest.mark.parametrize("X_CO", POSES)
def test_interaction_matrix_against_finite_differences(X_CO):
    s, Z = project_points(X_CO, P_OP)
    L = centroid_interaction_matrix(s, Z)
    assert L.shape == (2, 6)
    npt.assert_allclose(centroid_feature(s), _centroid_after_motion(X_CO, np.zeros(6), 1.0),
                        atol=1e-15)
    h = 1e-6
    L_fd = np.column_stack([
        (_centroid_after_motion(X_CO, e, h) - _centroid_after_motion(X_CO, e, -h)) / (2 * h)
        for e in np.eye(6)])
    npt.assert_allclose(L, L_fd, rtol=0, atol=1e-8)
    # A twist that is no basis vector: ṡ = L v_c (linear in v_c).
    v_c = np.array([0.03, -0.02, 0.05, 0.2, -0.1, 0.3])
    s_dot = (_centroid_after_motion(X_CO, v_c, h)
             - _centroid_after_motion(X_CO, v_c, -h)) / (2 * h)
    npt.assert_allclose(L @ v_c, s_dot, rtol=0, atol=1e-8)


def test_interaction_matrix_closed_form_and_not_that_of_the_centroid_point():
    # Two points at depths 1 and 2: each row is the mean of (34.12)'s rows.
    x1, y1, Z1, x2, y2, Z2 = 0.2, -0.1, 1.0, -0.4, 0.3, 2.0
    L = centroid_interaction_matrix([x1, y1, x2, y2], [Z1, Z2])
    row_x = 0.5 * (np.array([-1 / Z1, 0, x1 / Z1, x1 * y1, -(1 + x1**2), y1])
                   + np.array([-1 / Z2, 0, x2 / Z2, x2 * y2, -(1 + x2**2), y2]))
    row_y = 0.5 * (np.array([0, -1 / Z1, y1 / Z1, 1 + y1**2, -x1 * y1, -x1])
                   + np.array([0, -1 / Z2, y2 / Z2, 1 + y2**2, -x2 * y2, -x2]))
    npt.assert_allclose(L, [row_x, row_y], atol=1e-15)
    # A single point's L at (x̄, ȳ, mean Z) differs: the centroid is not a point.
    xb, yb, Zb = (x1 + x2) / 2, (y1 + y2) / 2, 1.5
    L_point = np.array([[-1 / Zb, 0, xb / Zb, xb * yb, -(1 + xb**2), yb],
                        [0, -1 / Zb, yb / Zb, 1 + yb**2, -xb * yb, -xb]])
    assert np.abs(L - L_point).max() > 0.05


def test_scalar_depth_and_batches():
    s, Z = project_points(np.stack(POSES), P_OP)
    L = centroid_interaction_matrix(s, Z)
    assert L.shape == (len(POSES), 2, 6)
    assert centroid_feature(s).shape == (len(POSES), 2)
    for i in range(len(POSES)):
        npt.assert_allclose(L[i], centroid_interaction_matrix(s[i], Z[i]), atol=1e-15)
        npt.assert_allclose(centroid_feature(s)[i], centroid_feature(s[i]), atol=1e-15)
    npt.assert_allclose(centroid_interaction_matrix(s[0], 0.7),
                        centroid_interaction_matrix(s[0], np.full(5, 0.7)), atol=1e-15)


@pytest.mark.parametrize("s", [[], [0.1, 0.2, 0.3], [[0.1]], [0.1, np.nan], [np.inf, 0.0],
                               0.5])
def test_bad_points_name_s(s):
    with pytest.raises(ValueError, match=r"^s: "):
        centroid_feature(s)
    with pytest.raises(ValueError, match=r"^s: "):
        centroid_interaction_matrix(s, 1.0)


@pytest.mark.parametrize("depths", [[1.0, 2.0, 3.0], np.ones((2, 3)), [1.0, 0.0],
                                    [1.0, -2.0], [1.0, np.nan], np.inf])
def test_bad_depths_name_depths(depths):
    with pytest.raises(ValueError, match=r"^depths: "):
        centroid_interaction_matrix([0.1, 0.2, -0.1, 0.0], depths)


def test_depths_that_broadcast_are_accepted():
    s = [0.1, 0.2, -0.1, 0.0]
    L = centroid_interaction_matrix(s, [1.5])  # one depth for both points
    npt.assert_allclose(L, centroid_interaction_matrix(s, [1.5, 1.5]), atol=1e-15)
    assert centroid_interaction_matrix(s, [[1.0, 2.0], [3.0, 4.0]]).shape == (2, 2, 6)
