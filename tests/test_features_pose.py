"""Tests of drake_vs.features.pose: PBVS features (34.22)–(34.25)."""

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RotationMatrix

from drake_vs.control import pseudo_inverse
from drake_vs.features.pose import (
    desired_camera_pose,
    pose_feature,
    pose_feature_cstar_tc,
    pose_feature_cto,
)
from fixtures_geometry import fd_jacobian
from fixtures_reference_math import theta_u


def _pose_from_theta_u(tu, p):
    tu = np.asarray(tu, dtype=float)
    theta = np.linalg.norm(tu)
    X = np.eye(4)
    if theta > 0:
        X[:3, :3] = RotationMatrix(AngleAxis(theta, tu / theta)).matrix()
    X[:3, 3] = p
    return X


X_CO = _pose_from_theta_u(np.radians([10.0, -10.0, 50.0]), [0.15, -0.1, 1.0])
X_CDO_LIST = [
    _pose_from_theta_u([0.0, 0.0, 0.0], [0.0, 0.0, 0.75]),
    _pose_from_theta_u([0.2, 0.3, -0.4], [0.05, 0.02, 0.75]),
]
FEATURES = [pose_feature_cto, pose_feature_cstar_tc]


def _fd_and_L(feature, desired):
    """The feature's Jacobian by finite differences at X_CO, and its L."""
    X_CdO = X_CDO_LIST[desired]
    return fd_jacobian(lambda X: feature(X, X_CdO).s, X_CO), feature(X_CO, X_CdO).L


@pytest.mark.parametrize("feature", FEATURES)
@pytest.mark.parametrize("desired", range(len(X_CDO_LIST)))
def test_translation_rows_finite_differences(feature, desired):
    J, L = _fd_and_L(feature, desired)
    assert L.shape == (6, 6)
    npt.assert_allclose(J[:3], L[:3], atol=1e-6)
    # θu does not depend on the camera's translation.
    npt.assert_allclose(J[3:, :3], 0.0, atol=1e-6)
    npt.assert_array_equal(L[3:, :3], 0.0)


@pytest.mark.parametrize("feature", FEATURES)
@pytest.mark.parametrize("desired", range(len(X_CDO_LIST)))
def test_rotation_rows_finite_differences(feature, desired):
    # The θu rows need I + θ/2 [u]× + … for θu of ᶜ*R_c (the sign printed in
    # 34.21 fails here); see test_math_spatial.py::test_theta_u_interaction_matrix_*.
    J, L = _fd_and_L(feature, desired)
    npt.assert_allclose(J[3:], L[3:], atol=1e-6)


@pytest.mark.parametrize("feature", FEATURES)
def test_errors_zero_at_the_goal(feature):
    for X_CdO in X_CDO_LIST:
        f = feature(X_CdO, X_CdO)
        npt.assert_allclose(f.error, 0.0, atol=1e-14)


def test_cstar_tc_desired_value_is_zero():
    f = pose_feature_cstar_tc(X_CO, X_CDO_LIST[1])
    npt.assert_array_equal(f.s_star, np.zeros(6))


@pytest.mark.parametrize("feature", FEATURES)
@pytest.mark.parametrize("desired", range(len(X_CDO_LIST)))
def test_feature_values(feature, desired):
    X_CdO = X_CDO_LIST[desired]
    X_CdC = X_CdO @ np.linalg.inv(X_CO)
    f = feature(X_CO, X_CdO)
    # The θu error is θu of ᶜ*R_c (its desired value is 0).
    npt.assert_allclose(f.error[3:], theta_u(X_CdC[:3, :3]), atol=1e-13)
    npt.assert_allclose(f.s_star[3:], 0.0, atol=0)
    if feature is pose_feature_cto:
        npt.assert_allclose(f.s[:3], X_CO[:3, 3], atol=0)
        npt.assert_allclose(f.s_star[:3], X_CdO[:3, 3], atol=0)
    else:
        npt.assert_allclose(f.s[:3], X_CdC[:3, 3], atol=1e-14)
    npt.assert_allclose(desired_camera_pose(X_CO, X_CdO), X_CdC, atol=1e-14)


def _pseudo_inverse_law(feature, X_CdO, lam):
    """v_c = −λ L⁺ e (34.5) of the feature at X_CO, its L of full rank."""
    f = feature(X_CO, X_CdO)
    L_pinv, rank, _ = pseudo_inverse(f.L)
    assert rank == 6
    return -lam * L_pinv @ f.error


@pytest.mark.parametrize("desired", range(len(X_CDO_LIST)))
def test_cto_closed_form_law(desired):
    # (34.23): v = −λ((ᶜ*t_o − ᶜt_o) + [ᶜt_o]× θu), ω = −λ θu.
    X_CdO = X_CDO_LIST[desired]
    lam = 0.7
    v_c = _pseudo_inverse_law(pose_feature_cto, X_CdO, lam)
    t = X_CO[:3, 3]
    t_star = X_CdO[:3, 3]
    tu = theta_u((X_CdO @ np.linalg.inv(X_CO))[:3, :3])
    npt.assert_allclose(v_c[:3], -lam * ((t_star - t) + np.cross(t, tu)), atol=1e-12)
    npt.assert_allclose(v_c[3:], -lam * tu, atol=1e-12)


@pytest.mark.parametrize("desired", range(len(X_CDO_LIST)))
def test_cstar_tc_closed_form_law(desired):
    # (34.25): v = −λ ᶜ*R_cᵀ ᶜ*t_c, ω = −λ θu.
    X_CdO = X_CDO_LIST[desired]
    lam = 0.7
    v_c = _pseudo_inverse_law(pose_feature_cstar_tc, X_CdO, lam)
    X_CdC = X_CdO @ np.linalg.inv(X_CO)
    R, t = X_CdC[:3, :3], X_CdC[:3, 3]
    npt.assert_allclose(v_c[:3], -lam * R.T @ t, atol=1e-12)
    npt.assert_allclose(v_c[3:], -lam * theta_u(R), atol=1e-12)


def test_batched_poses():
    X = np.stack([X_CO, X_CDO_LIST[1], X_CDO_LIST[0]])
    for feature in FEATURES:
        f = feature(X, X_CDO_LIST[1])
        assert f.s.shape == f.s_star.shape == (3, 6)
        assert f.L.shape == (3, 6, 6)
        for i in range(3):
            fi = feature(X[i], X_CDO_LIST[1])
            npt.assert_allclose(f.s[i], fi.s, atol=1e-15)
            npt.assert_allclose(f.L[i], fi.L, atol=1e-15)


def test_pose_feature_dispatch():
    for kind, feature in (("cto", pose_feature_cto), ("cstar_tc", pose_feature_cstar_tc)):
        a = pose_feature(kind, X_CO, X_CDO_LIST[1])
        b = feature(X_CO, X_CDO_LIST[1])
        npt.assert_array_equal(a.s, b.s)
        npt.assert_array_equal(a.L, b.L)
    with pytest.raises(ValueError):
        pose_feature("bogus", X_CO, X_CDO_LIST[0])
