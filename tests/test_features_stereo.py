"""Tests of drake_vs.features.stereo: stacked stereo points and L_xs (34.2.5)."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.features.stereo import (
    project_stereo,
    stereo_interaction_matrix,
    stereo_point_features,
    stereo_twist_transform,
)
from drake_vs.spatial import inverse_pose
from fixtures_geometry import P_OP, POSES, TWISTS
from fixtures_reference_math import pose_from_rpy, twist_derivative

# Right camera 12 cm to the right, verged 8° towards the left one, slightly tilted.
X_LR = pose_from_rpy([0.02, -0.14, 0.03], [0.12, 0.005, 0.01])


def test_projection_is_both_cameras():
    s, Z_l, Z_r = project_stereo(POSES[0], P_OP, X_LR)
    s_l, Zl = project_points(POSES[0], P_OP)
    s_r, Zr = project_points(inverse_pose(X_LR) @ POSES[0], P_OP)
    pts = s.reshape(-1, 4)
    npt.assert_allclose(pts[:, :2].ravel(), s_l, atol=1e-15)
    npt.assert_allclose(pts[:, 2:].ravel(), s_r, atol=1e-15)
    npt.assert_allclose(Z_l, Zl, atol=1e-15)
    npt.assert_allclose(Z_r, Zr, atol=1e-15)


def test_interaction_matrix_finite_differences():
    for X_LO in POSES:
        fs = stereo_point_features(X_LO, P_OP, X_LR)
        assert fs.L.shape == (24, 6)
        for v_c in TWISTS:
            # The rig moves with the left camera's body twist.
            d = twist_derivative(lambda X: project_stereo(X, P_OP, X_LR)[0], X_LO, v_c)
            npt.assert_allclose(d, fs.L @ v_c, rtol=1e-6, atol=1e-7)


def test_left_rows_are_the_point_rows_and_right_rows_use_V():
    s, Z_l, Z_r = project_stereo(POSES[1], P_OP, X_LR)
    L = stereo_interaction_matrix(s, Z_l, Z_r, X_LR).reshape(-1, 2, 2, 6)
    pts = s.reshape(-1, 2, 2)
    npt.assert_allclose(L[:, 0].reshape(-1, 6),
                        point_interaction_matrix(pts[:, 0].ravel(), Z_l), atol=1e-15)
    # The right rows: L_xr applied to the twist moved to R. With X_LR = I the
    # two cameras coincide and V = I.
    npt.assert_allclose(stereo_twist_transform(np.eye(4)), np.eye(6), atol=0)
    V = stereo_twist_transform(X_LR)
    npt.assert_allclose(L[:, 1].reshape(-1, 6),
                        point_interaction_matrix(pts[:, 1].ravel(), Z_r) @ V, atol=1e-14)
    # V maps the left camera's twist to the right camera's: a pure rotation of the
    # rig about the left centre is, at R, the same ω plus v = ω × (−p_LR) in R.
    w = np.array([0.3, -0.2, 0.5])
    v_R = V @ np.concatenate([np.zeros(3), w])
    R_RL = X_LR[:3, :3].T
    npt.assert_allclose(v_R[3:], R_RL @ w, atol=1e-15)
    npt.assert_allclose(v_R[:3], R_RL @ np.cross(w, X_LR[:3, 3]), atol=1e-15)


def test_ranks_one_two_three_points():
    for X_LO in POSES:
        L = stereo_point_features(X_LO, P_OP, X_LR).L
        assert np.linalg.matrix_rank(L[:4]) == 3  # The epipolar constraint.
        assert np.linalg.matrix_rank(L[:8]) == 5
        assert np.linalg.matrix_rank(L[:12]) == 6
        assert np.linalg.matrix_rank(L) == 6


def test_batch_desired_and_bad_input():
    X = np.stack(POSES)
    fs = stereo_point_features(X, P_OP, X_LR, POSES[0])
    assert fs.s.shape == (3, 24) and fs.L.shape == (3, 24, 6)
    for i, X_LO in enumerate(POSES):
        one = stereo_point_features(X_LO, P_OP, X_LR, POSES[0])
        npt.assert_allclose(fs.L[i], one.L, atol=1e-15)
    npt.assert_allclose(fs.error[0], 0.0, atol=0)
    # Behind the right camera only: strongly verged right camera, point at its side.
    X_LR_side = pose_from_rpy([0.0, -np.pi / 2, 0.0], [1.0, 0.0, 0.0])
    p = np.array([[1.5, 0.0, 1.0]])
    assert project_stereo(np.eye(4), p, X_LR_side)[2][0] < 0
    with pytest.raises(ValueError, match="behind"):
        stereo_point_features(np.eye(4), p, X_LR_side)
    lost = stereo_point_features(np.eye(4), p, X_LR_side, invalid="nan")
    assert np.all(np.isnan(lost.s)) and np.all(lost.L == 0.0)
    with pytest.raises(ValueError, match="Z_r"):
        stereo_interaction_matrix(np.zeros(4), 1.0, 0.0, X_LR)
    with pytest.raises(ValueError, match="4N"):
        stereo_interaction_matrix(np.zeros(6), 1.0, 1.0, X_LR)
    with pytest.raises(ValueError, match="rigid"):
        stereo_twist_transform(np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="X_LR"):
        project_stereo(POSES[0], P_OP, np.eye(3))
