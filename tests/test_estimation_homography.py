"""Tests of drake_vs.estimation.homography on exact synthetic images of a plane:
H against R + t n*ᵀ/d* built from the true poses, and its decomposition against
the true ᶜ*R_c, ᶜ*t_c/d*, n* and depth ratios Z/Z*."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.estimation import (
    EstimationStatus,
    decompose_homography,
    estimate_homography,
)
from drake_vs.features.pose import pose_feature_cstar_tc
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.spatial import theta_u_from_rotation
from test_estimation_geometry import (
    axis_angle,
    inverse,
    look_at,
    plane_in_camera,
    planar_points,
    project,
    rotation_error_deg,
)

Z_O = np.array([0.0, 0.0, 1.0])


def _scene(rng, name):
    if name == "square":
        return TARGET_POINTS_O, np.zeros(3), Z_O
    return planar_points(rng, 8)


def _truth(X_CO, X_CdO, q_O, m_O):
    """H = ᶜR_c* + ᶜt_c* n*ᵀ/d* and ᶜ*R_c, ᶜ*t_c/d*, n*, d* of the two poses."""
    X_CCd = X_CO @ inverse(X_CdO)
    n_star, d_star = plane_in_camera(X_CdO, q_O, m_O)
    H = X_CCd[:3, :3] + np.outer(X_CCd[:3, 3], n_star) / d_star
    X_CdC = inverse(X_CCd)
    return H, X_CdC[:3, :3], X_CdC[:3, 3] / d_star, n_star, d_star


@pytest.mark.parametrize("name", ["square", "planar8"])
def test_exact_points_recover_h_and_its_decomposition(name):
    rng = np.random.default_rng(20)
    angles = []
    for _ in range(10):
        p_OP, q_O, m_O = _scene(rng, name)
        X_CdO, X_CO = look_at(rng), look_at(rng, max_tilt_deg=60.0)
        s, Z = project(X_CO, p_OP)
        s_star, Z_star = project(X_CdO, p_OP)
        H, R_CdC, p_over_d, n_star, d_star = _truth(X_CO, X_CdO, q_O, m_O)

        estimate = estimate_homography(s, s_star)
        assert estimate.status == EstimationStatus.OK and estimate.rms < 1e-12
        npt.assert_allclose(estimate.H, H, atol=1e-9)

        result = decompose_homography(
            estimate.H, n_star_hint=n_star, s=s, s_star=s_star)
        assert result.status == EstimationStatus.OK
        assert rotation_error_deg(result.R_CdC, R_CdC) < 1e-6
        angles.append(rotation_error_deg(R_CdC, np.eye(3)))
        npt.assert_allclose(result.p_CdC_over_d, p_over_d, atol=1e-6)
        npt.assert_allclose(result.n_star, n_star, atol=1e-6)
        npt.assert_allclose(result.theta_u, theta_u_from_rotation(R_CdC), atol=1e-6)
        npt.assert_allclose(result.rho_Z, Z / Z_star, atol=1e-9)
        assert any(rotation_error_deg(c.R_CdC, R_CdC) < 1e-6
                   for c in result.candidates)

        # The reference point: the plane point seen at the centroid of s*.
        ray = np.append(s_star.mean(axis=0), 1.0)
        p_Cd = d_star / (n_star @ ray) * ray
        p_C = R_CdC.T @ (p_Cd - p_over_d * d_star)
        assert abs(result.rho_Z_reference - p_C[2] / p_Cd[2]) < 1e-9
        npt.assert_allclose(result.s_reference, p_C[:2] / p_C[2], atol=1e-9)
    assert max(angles) > 120.0  # Large rotations between the views are covered.


def test_convention_matches_the_pose_features():
    """θu and d*·(ᶜ*t_c/d*) are the features (ᶜ*t_c, θu) of 34.24 that
    drake_vs.features.pose builds from the two poses."""
    rng = np.random.default_rng(23)
    X_CdO, X_CO = look_at(rng), look_at(rng)
    s, s_star = project(X_CO, TARGET_POINTS_O)[0], project(X_CdO, TARGET_POINTS_O)[0]
    n_star, d_star = plane_in_camera(X_CdO, np.zeros(3), Z_O)
    result = decompose_homography(estimate_homography(s, s_star).H,
                                  n_star_hint=n_star, s=s, s_star=s_star)
    features = pose_feature_cstar_tc(X_CO, X_CdO)
    npt.assert_allclose(result.theta_u, features.s[3:], atol=1e-9)
    npt.assert_allclose(d_star * result.p_CdC_over_d, features.s[:3], atol=1e-9)


def test_without_hint_the_true_solution_is_a_candidate():
    rng = np.random.default_rng(21)
    statuses = set()
    for _ in range(20):
        X_CdO, X_CO = look_at(rng), look_at(rng)
        s, s_star = project(X_CO, TARGET_POINTS_O)[0], project(X_CdO, TARGET_POINTS_O)[0]
        H, R_CdC, p_over_d, _, _ = _truth(X_CO, X_CdO, np.zeros(3), Z_O)
        result = decompose_homography(H, s=s, s_star=s_star)
        statuses.add(result.status)
        assert 1 <= len(result.candidates) <= 2
        ambiguous = result.status == EstimationStatus.AMBIGUOUS
        assert (len(result.candidates) == 2) == ambiguous
        assert any(rotation_error_deg(c.R_CdC, R_CdC) < 1e-6
                   and np.allclose(c.p_CdC_over_d, p_over_d, atol=1e-6)
                   for c in result.candidates)
    assert statuses <= {EstimationStatus.OK, EstimationStatus.AMBIGUOUS}


def test_documented_factorisation_and_scale_invariance():
    """H = ᶜ*R_cᵀ (I − ᶜ*t_c n*ᵀ/d*), whatever the scale and sign H comes in."""
    rng = np.random.default_rng(22)
    X_CdO, X_CO = look_at(rng), look_at(rng)
    s, s_star = project(X_CO, TARGET_POINTS_O)[0], project(X_CdO, TARGET_POINTS_O)[0]
    H, _, _, n_star, _ = _truth(X_CO, X_CdO, np.zeros(3), Z_O)
    for scale in (1.0, -3.0, 1e-3):
        result = decompose_homography(scale * H, n_star_hint=n_star, s_star=s_star)
        assert result.status == EstimationStatus.OK
        rebuilt = result.R_CdC.T @ (np.eye(3) - np.outer(result.p_CdC_over_d,
                                                         result.n_star))
        npt.assert_allclose(rebuilt, H, atol=1e-9)


def test_pure_rotation_and_convergence():
    """A camera turning about its centre: H = ᶜR_c*, t = 0; at the desired pose
    H = I. The normal is unobservable and comes back as the hint."""
    R_CCd = axis_angle([0.3, -1.0, 0.2], 0.7)
    for H, R_CdC in ((R_CCd, R_CCd.T), (np.eye(3), np.eye(3))):
        hint = np.array([0.0, 0.6, 0.8])
        result = decompose_homography(2.0 * H, n_star_hint=hint,
                                      s_star=TARGET_POINTS_O[:, :2])
        assert result.status == EstimationStatus.OK
        assert rotation_error_deg(result.R_CdC, R_CdC) < 1e-9
        npt.assert_allclose(result.p_CdC_over_d, 0.0, atol=1e-9)
        npt.assert_allclose(result.n_star, hint, atol=1e-12)
        x = np.column_stack([TARGET_POINTS_O[:, :2], np.ones(4)])
        npt.assert_allclose(result.rho_Z, (x @ H.T)[:, 2], atol=1e-12)


def test_points_behind_a_camera_are_degenerate():
    """Mixed signs of e₃ᵀ H x*: no physical plane is in front of both cameras."""
    H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [4.0, 0.0, 1.0]])
    s_star = np.array([[-0.5, -0.1], [-0.4, 0.1], [0.1, 0.1], [0.2, -0.1]])
    result = decompose_homography(H, s_star=s_star)
    assert result.status == EstimationStatus.DEGENERATE
    assert np.all(np.isfinite(result.R_CdC)) and result.rho_Z.shape == (4,)
