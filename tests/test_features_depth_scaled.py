"""Tests of drake_vs.features.depth_scaled: s = (uZ, vZ, Z) per point ([41])."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.camera_model import PinholeCamera
from drake_vs.features.depth_scaled import (
    depth_scaled_from_image,
    depth_scaled_interaction_matrix,
    depth_scaled_pixel_points,
    intrinsic_matrix,
)
from drake_vs.features.points import project_points
from drake_vs.spatial import inverse_pose, rotation_from_theta_u, se3_exp
from fixtures_geometry import POSES, SQUARE, TWISTS
from fixtures_reference_math import moved, pose_from_rpy, twist_derivative

CAMERA = PinholeCamera(width=640, height=480, focal_x=800.0, focal_y=780.0,
                       center_x=320.0, center_y=240.0)
K_PIX = intrinsic_matrix(CAMERA)
# Non-coplanar, with distinct principal moments.
P_OP = np.array([[-0.1, -0.1, 0.0], [0.14, -0.08, 0.02], [0.1, 0.1, -0.05],
                 [-0.07, 0.12, 0.06]])
X_CdO = pose_from_rpy([0.0, 0.0, 0.0], [0.0, 0.0, 0.6])


@pytest.mark.parametrize("K", [None, K_PIX])
def test_interaction_matrix_finite_differences(K):
    for X_CO in POSES:
        fs = depth_scaled_pixel_points(X_CO, P_OP, K=K)
        for v_c in TWISTS:
            d = twist_derivative(lambda X: depth_scaled_pixel_points(X, P_OP, K=K).s,
                                 X_CO, v_c)
            npt.assert_allclose(d, fs.L @ v_c, rtol=1e-6,
                                atol=1e-7 * np.abs(fs.L).max())


def test_values_are_pixels_times_depth():
    s_xy, Z = project_points(POSES[0], P_OP)
    uv = CAMERA.normalized_to_pixel(s_xy.reshape(-1, 2)).ravel()
    fs = depth_scaled_pixel_points(POSES[0], P_OP, K=CAMERA)
    npt.assert_allclose(fs.s, depth_scaled_from_image(uv, Z), rtol=1e-14)
    npt.assert_allclose(fs.s[2::3], Z, rtol=1e-15)
    # K = I: the features are the 3-D points in the camera frame.
    s = depth_scaled_pixel_points(POSES[0], P_OP).s
    npt.assert_allclose(s, (P_OP @ POSES[0][:3, :3].T + POSES[0][:3, 3]).ravel(),
                        atol=1e-15)


def test_rank():
    for K in (None, K_PIX):
        L = depth_scaled_pixel_points(POSES[1], P_OP, K=K).L
        assert np.linalg.matrix_rank(L[:3]) == 3  # One point.
        assert np.linalg.matrix_rank(L[:6]) == 5  # Two points.
        assert np.linalg.matrix_rank(L[:9]) == 6  # Three non-collinear points.
        collinear = np.array([[0.0, 0.0, 0.0], [0.1, 0.05, 0.0], [0.25, 0.125, 0.0]])
        Lc = depth_scaled_pixel_points(POSES[1], collinear, K=K).L
        assert np.linalg.matrix_rank(Lc) == 5


def _cost(X_CO, p, K=None):
    return 0.5 * np.sum(depth_scaled_pixel_points(X_CO, p, X_CdO, K=K).error ** 2,
                        axis=-1)


def _hessian(X_CO, p, h=1e-3):
    """Hessian of ½‖e‖² in the camera's body twist coordinates, by differences."""
    E = np.eye(6)
    H = np.zeros((6, 6))
    for i in range(6):
        for j in range(i, 6):
            q = [_cost(moved(X_CO, E[i] + sgn * E[j], h), p) +
                 _cost(moved(X_CO, E[i] + sgn * E[j], -h), p) for sgn in (1.0, -1.0)]
            H[i, j] = H[j, i] = (q[0] - q[1]) / (4 * h * h)
    return H


def test_no_attractive_local_minima_at_the_procrustes_critical_points():
    # With K = I, ‖e‖² is the Procrustes cost: its critical poses are the target
    # turned by π about a principal axis of its scatter (about the centroid).
    R_d, t_d = X_CdO[:3, :3], X_CdO[:3, 3]
    q_bar = P_OP.mean(axis=0)
    _, U = np.linalg.eigh((P_OP - q_bar).T @ (P_OP - q_bar))
    H = _hessian(X_CdO, P_OP)
    assert np.linalg.eigvalsh(H).min() > 1e-3  # The goal: a strict minimum.
    for k in range(3):
        D = -np.ones(3)
        D[k] = 1.0
        R = R_d @ U @ np.diag(D) @ U.T
        X_CO = np.eye(4)
        X_CO[:3, :3] = R
        X_CO[:3, 3] = t_d + R_d @ q_bar - R @ q_bar
        fs = depth_scaled_pixel_points(X_CO, P_OP, X_CdO)
        assert np.linalg.norm(fs.error) > 0.05
        npt.assert_allclose(fs.L.T @ fs.error, 0.0, atol=1e-14)  # v_c = 0 here,
        assert np.linalg.eigvalsh(_hessian(X_CO, P_OP)).min() < -1e-3  # not a minimum.


def _servo(X0, p, K=None, steps=250, gain=0.1):
    """v_c = −λ L⁺ e (34.5), integrated exactly over unit periods, batched."""
    X = X0.copy()
    for _ in range(steps):
        fs = depth_scaled_pixel_points(X, p, X_CdO, K=K)
        v = -gain * (np.linalg.pinv(fs.L) @ fs.error[..., None])[..., 0]
        X = inverse_pose(se3_exp(v, 1.0)) @ X
    return depth_scaled_pixel_points(X, p, X_CdO, K=K)


def _random_starts(n, seed):
    rng = np.random.default_rng(seed)
    tu = rng.normal(size=(n, 3))
    tu *= (rng.uniform(0.0, 0.99 * np.pi, n) / np.linalg.norm(tu, axis=1))[:, None]
    X = np.tile(np.eye(4), (n, 1, 1))
    X[:, :3, :3] = rotation_from_theta_u(tu)
    X[:, :3, 3] = rng.uniform([-0.3, -0.3, 0.8], [0.3, 0.3, 2.0], (n, 3))
    return X


def test_servo_converges_from_large_errors_in_normalised_coordinates():
    starts = _random_starts(40, 0)
    # … and a 179.9° turn about the optical axis, where image points fail (34.2.3).
    turned = np.eye(4)
    turned[:3, :3] = rotation_from_theta_u([0.0, 0.0, 0.9995 * np.pi])
    turned[:3, 3] = [0.0, 0.0, 1.0]
    starts = np.concatenate([starts, turned[None]])
    for p in (SQUARE, P_OP):
        fs = _servo(starts, p)
        assert np.linalg.norm(fs.error, axis=-1).max() < 1e-8


def test_pixel_coordinates_weight_the_law_and_can_stall():
    # With pixels, L⁺ is a least-squares weighted by KᵀK (f² on X, Y against ~c²
    # on Z): the weighted cost has attractive local minima. Normalised coordinates
    # (s_n = K⁻¹ s) converge from the same starts.
    starts = _random_starts(12, 0)
    fs = _servo(starts, SQUARE, K=K_PIX)
    err = np.linalg.norm(fs.error, axis=-1)
    stalled = err > 1e-2
    assert stalled.any() and (~stalled).any()
    grad = np.linalg.norm((np.swapaxes(fs.L, -1, -2) @ fs.error[..., None])[..., 0], axis=-1)
    assert np.all(grad[stalled] < 1e-6 * err[stalled] * np.abs(fs.L).max())
    assert np.linalg.norm(_servo(starts, SQUARE).error, axis=-1).max() < 1e-8


def test_diagram_free_camera_bad_input():
    with pytest.raises(ValueError, match="behind"):
        depth_scaled_pixel_points(pose_from_rpy([0, 0, 0], [0, 0, -1.0]), P_OP)
    lost = depth_scaled_pixel_points(
        np.stack([POSES[0], pose_from_rpy([0, 0, 0], [0, 0, -1.0])]), P_OP, invalid="nan")
    assert np.all(np.isfinite(lost.s[0])) and np.all(np.isnan(lost.s[1]))
    with pytest.raises(ValueError, match="3N"):
        depth_scaled_interaction_matrix(np.zeros(4))
    with pytest.raises(ValueError, match="K"):
        depth_scaled_interaction_matrix(np.zeros(3), K=np.ones((3, 3)))
    with pytest.raises(ValueError, match="focal"):
        intrinsic_matrix(np.diag([-1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="p_OP"):
        depth_scaled_pixel_points(np.eye(4), np.zeros(3))
