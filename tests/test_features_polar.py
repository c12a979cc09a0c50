"""Tests of drake_vs.features.polar: (ρ, θ) of image points and L_γ (34.16)."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.features.polar import (
    cartesian_to_polar,
    polar_error,
    polar_features,
    polar_interaction_matrix,
    polar_to_cartesian,
    wrap_angle,
)
from fixtures_geometry import P_OP, POSES
from fixtures_reference_math import moved, pose_from_rpy, twist_derivative


def _gamma(X_CO):
    s, _ = project_points(X_CO, P_OP)
    return cartesian_to_polar(s)[0]


def test_round_trip_and_range():
    rng = np.random.default_rng(0)
    s = rng.normal(scale=0.5, size=(5, 8))
    gamma, defined = cartesian_to_polar(s)
    assert defined.all()
    npt.assert_allclose(polar_to_cartesian(gamma), s, atol=1e-15)
    assert np.all(gamma[..., 1::2] <= np.pi) and np.all(gamma[..., 1::2] > -np.pi)
    npt.assert_allclose(cartesian_to_polar([-1.0, 0.0])[0], [1.0, np.pi])


def test_interaction_matrix_finite_differences():
    rng = np.random.default_rng(1)
    for X_CO in POSES:
        s, Z = project_points(X_CO, P_OP)
        gamma, defined = cartesian_to_polar(s)
        assert defined.all()
        L = polar_interaction_matrix(gamma, Z)
        for v_c in list(np.eye(6)) + [rng.normal(size=6)]:
            d = twist_derivative(_gamma, X_CO, v_c, difference=polar_error)
            npt.assert_allclose(d, L @ v_c, rtol=1e-6, atol=1e-7)


def test_matches_chain_rule_through_cartesian_rows():
    # L_ρ = (x L_x + y L_y)/ρ and L_θ = (x L_y − y L_x)/ρ² (34.16 from 34.12).
    rng = np.random.default_rng(2)
    s = rng.normal(scale=0.4, size=(3, 10))
    Z = rng.uniform(0.5, 3.0, size=(3, 5))
    Lx = point_interaction_matrix(s, Z).reshape(3, 5, 2, 6)
    x, y = s[..., 0::2, None], s[..., 1::2, None]
    rho2 = x * x + y * y
    L = polar_interaction_matrix(cartesian_to_polar(s)[0], Z).reshape(3, 5, 2, 6)
    npt.assert_allclose(L[..., 0, :], (x * Lx[..., 0, :] + y * Lx[..., 1, :]) / np.sqrt(rho2),
                        atol=1e-12)
    npt.assert_allclose(L[..., 1, :], (x * Lx[..., 1, :] - y * Lx[..., 0, :]) / rho2,
                        atol=1e-12)


def test_rotation_about_optical_axis_changes_theta_only():
    # ω_z = 1: θ̇ = −1 for every point, ρ̇ = 0 (the decoupling of 34.2.6).
    X_CO = POSES[0]
    w = np.array([0, 0, 0, 0, 0, 1.0])
    g0, g1 = _gamma(X_CO), _gamma(moved(X_CO, w, 0.3))
    d = polar_error(g1, g0)
    npt.assert_allclose(d[0::2], 0.0, atol=1e-12)
    npt.assert_allclose(d[1::2], -0.3, atol=1e-12)
    s, Z = project_points(X_CO, P_OP)
    L = polar_interaction_matrix(cartesian_to_polar(s)[0], Z)
    npt.assert_allclose(L[:, 5], np.tile([0.0, -1.0], len(P_OP)), atol=0)
    # v_z moves ρ only.
    npt.assert_allclose(L[1::2, 2], 0.0, atol=0)


def test_principal_point_is_flagged_not_nan():
    with np.errstate(all="raise"):
        gamma, defined = cartesian_to_polar([0.0, 0.0, 0.3, 0.4])
        L = polar_interaction_matrix(gamma, [2.0, 2.0])
    npt.assert_array_equal(defined, [False, True])
    assert np.all(np.isfinite(L))
    npt.assert_array_equal(L[1], [0, 0, 0, 0, 0, -1])
    # A target point on the optical axis: features flag it.
    X_CO = pose_from_rpy([0, 0, 0], [0.1, 0.1, 1.0])
    (fs, defined) = polar_features(X_CO, P_OP, X_CO)
    npt.assert_array_equal(defined, [False, True, True, True, True, True])
    assert np.all(np.isfinite(fs.L))


def test_wrap_around_of_the_error():
    npt.assert_allclose(wrap_angle([np.pi + 0.1, -np.pi - 0.1, 0.2]),
                        [-np.pi + 0.1, np.pi - 0.1, 0.2], atol=1e-15)
    # Current θ just above −π, desired just below π: the error is small.
    gamma = np.array([1.0, -np.pi + 0.05])
    gamma_star = np.array([1.0, np.pi - 0.05])
    npt.assert_allclose(polar_error(gamma, gamma_star), [0.0, 0.1], atol=1e-14)
    # polar_features: a ~180° turn about the optical axis; the error is wrapped.
    X_CO = POSES[0]
    X_CdO = moved(X_CO, [0, 0, 0, 0, 0, 1.0], 3.0)
    fs, defined = polar_features(X_CO, P_OP, X_CdO)
    assert defined.all()
    npt.assert_allclose(fs.error[1::2], 3.0, atol=1e-12)
    npt.assert_allclose(fs.error[0::2], 0.0, atol=1e-12)


def test_batched_features_match_single():
    X = np.stack(POSES)
    fs, defined = polar_features(X, P_OP, POSES[0])
    assert fs.s.shape == (3, 12) and fs.L.shape == (3, 12, 6) and defined.shape == (3, 6)
    for i, X_CO in enumerate(POSES):
        one, _ = polar_features(X_CO, P_OP, POSES[0])
        npt.assert_allclose(fs.s[i], one.s, atol=1e-15)
        npt.assert_allclose(fs.L[i], one.L, atol=1e-15)
        npt.assert_allclose(fs.error[i], one.error, atol=1e-15)


def test_diagram_free_camera_bad_input():
    with pytest.raises(ValueError, match="2N"):
        cartesian_to_polar(np.zeros(3))
    with pytest.raises(ValueError, match="Z"):
        polar_interaction_matrix([1.0, 0.0], 0.0)
    with pytest.raises(ValueError, match="Z"):
        polar_interaction_matrix([1.0, 0.0], -1.0)
    with pytest.raises(ValueError, match="points"):
        polar_interaction_matrix([1.0, 0.0, 1.0, 0.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="behind"):
        polar_features(pose_from_rpy([0, 0, 0], [0, 0, -1.0]), P_OP)


def test_invalid_nan_reports_lost_features():
    X = np.stack([POSES[0], pose_from_rpy([0, 0, 0], [0, 0, -1.0])])
    fs, _ = polar_features(X, P_OP, POSES[0], invalid="nan")
    assert np.all(np.isfinite(fs.s[0])) and np.all(np.isnan(fs.s[1]))
    npt.assert_array_equal(fs.L[1], 0.0)
    assert np.all(np.isfinite(fs.s_star))
    with pytest.raises(ValueError, match="invalid"):
        polar_features(POSES[0], P_OP, invalid="ignore")
