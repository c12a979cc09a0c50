"""Tests of drake_vs.features.spherical: the sphere x_s = X/R and the unified
camera model x = X/(Z + ξR) (34.2.8), with their interaction matrices."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.features.spherical import (
    project_to_sphere,
    project_unified,
    sphere_from_perspective,
    sphere_interaction_matrix,
    spherical_features,
    unified_features,
    unified_interaction_matrix,
    unified_lift,
)
from fixtures_geometry import P_OP, POSES, TWISTS
from fixtures_reference_math import moved, pose_from_rpy, twist_derivative

# Wide-angle points: one ends up behind the image plane (Z < 0), yet a mirror sees it.
P_WIDE = np.array([[1.0, 0.2, -0.1], [-0.8, 0.9, 0.3], [0.1, -0.2, 1.0],
                   [0.3, -1.5, -0.2]])


def test_sphere_interaction_matrix_finite_differences():
    for X_CO in POSES:
        s, R = project_to_sphere(X_CO, P_OP)
        L = sphere_interaction_matrix(s, R)
        assert L.shape == (18, 6)
        for v_c in TWISTS:
            d = twist_derivative(lambda X: project_to_sphere(X, P_OP)[0], X_CO, v_c)
            npt.assert_allclose(d, L @ v_c, rtol=1e-6, atol=1e-7)


def test_sphere_redundancy_and_rotation_invariance():
    s, R = project_to_sphere(POSES[1], P_OP)
    xs = s.reshape(-1, 3)
    npt.assert_allclose(np.linalg.norm(xs, axis=1), 1.0, atol=1e-15)
    L = sphere_interaction_matrix(s, R).reshape(-1, 3, 6)
    # x_sᵀ L = 0: the norm does not change; each point's block has rank 2.
    npt.assert_allclose(np.einsum("ni,nij->nj", xs, L), 0.0, atol=1e-15)
    assert all(np.linalg.matrix_rank(Li) == 2 for Li in L)
    # Pure rotation: the Gram matrix of the x_s (the shape on the sphere) is fixed.
    for w in [[0, 0, 0, 1, 0, 0], [0, 0, 0, 0.3, -0.7, 1.1]]:
        s1, _ = project_to_sphere(moved(POSES[1], w, 0.4), P_OP)
        g0, g1 = xs @ xs.T, s1.reshape(-1, 3) @ s1.reshape(-1, 3).T
        npt.assert_allclose(g1, g0, atol=1e-13)
    # ... and the ω columns of L preserve every x_si · x_sj to first order.
    Lw = L[:, :, 3:]
    dG = np.einsum("ia,jab->ijb", xs, Lw) + np.einsum("ja,iab->ijb", xs, Lw)
    npt.assert_allclose(dG, 0.0, atol=1e-15)


def test_sphere_from_perspective():
    s_xy, Z = project_points(POSES[0], P_OP)
    xs, R = sphere_from_perspective(s_xy, Z)
    xs_ref, R_ref = project_to_sphere(POSES[0], P_OP)
    npt.assert_allclose(xs, xs_ref, atol=1e-15)
    npt.assert_allclose(R, R_ref, atol=1e-15)


def test_unified_xi_zero_is_the_pinhole():
    for X_CO in POSES:
        s, R, visible = project_unified(X_CO, P_OP, 0.0)
        s_ref, Z = project_points(X_CO, P_OP)
        assert visible.all()
        npt.assert_allclose(s, s_ref, atol=1e-15)
        npt.assert_allclose(unified_interaction_matrix(s, R, 0.0),
                            point_interaction_matrix(s_ref, Z), atol=1e-12)


@pytest.mark.parametrize("xi", [0.3, 0.8, 1.0])
def test_unified_interaction_matrix_finite_differences(xi):
    for X_CO, p in [(POSES[0], P_OP), (POSES[2], P_OP),
                    (pose_from_rpy([0.2, 0, 0.1], [0, 0, 0.2]), P_WIDE)]:
        s, R, visible = project_unified(X_CO, p, xi)
        assert visible.all()
        L = unified_interaction_matrix(s, R, xi)
        for v_c in TWISTS:
            d = twist_derivative(lambda X: project_unified(X, p, xi)[0], X_CO, v_c)
            npt.assert_allclose(d, L @ v_c, rtol=1e-6, atol=2e-7)


@pytest.mark.parametrize("xi", [0.0, 0.5, 1.0])
def test_unified_lift_inverts_the_projection(xi):
    X_CO = pose_from_rpy([0.2, 0, 0.1], [0, 0, 0.2])
    p = P_WIDE if xi > 0.5 else P_OP + [0, 0, 0.5]
    s, _, visible = project_unified(X_CO, p, xi)
    assert visible.all()
    npt.assert_allclose(unified_lift(s, xi), project_to_sphere(X_CO, p)[0], atol=1e-14)


def test_unified_visibility_flag_and_features():
    # A point straight behind the centre is never visible for ξ ≤ 1.
    p = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    with np.errstate(all="raise"):
        s, R, visible = project_unified(np.eye(4), p, 1.0)
    npt.assert_array_equal(visible, [False, True])
    npt.assert_array_equal(s, 0.0)
    with pytest.raises(ValueError, match="not visible"):
        unified_features(np.eye(4), p, 1.0)
    fs = unified_features(np.eye(4), p, 1.0, invalid="nan")
    assert np.all(np.isnan(fs.s)) and np.all(fs.L == 0.0)
    fs = unified_features(np.stack(POSES), P_OP, 0.7, POSES[0])
    assert fs.L.shape == (3, 12, 6)
    npt.assert_allclose(fs.error[0], 0.0, atol=0)


def test_spherical_features_batch_and_bad_input():
    fs = spherical_features(np.stack(POSES), P_OP, POSES[0])
    assert fs.s.shape == (3, 18) and fs.L.shape == (3, 18, 6)
    for i, X_CO in enumerate(POSES):
        one = spherical_features(X_CO, P_OP, POSES[0])
        npt.assert_allclose(fs.L[i], one.L, atol=1e-15)
    npt.assert_allclose(fs.error[0], 0.0, atol=0)
    with pytest.raises(ValueError, match="centre"):
        spherical_features(np.eye(4), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="R"):
        sphere_interaction_matrix([0, 0, 1.0], 0.0)
    with pytest.raises(ValueError, match="3N"):
        sphere_interaction_matrix([0, 0, 1.0, 0], 1.0)
    with pytest.raises(ValueError, match="xi"):
        project_unified(np.eye(4), P_OP, 1.5)
    with pytest.raises(ValueError, match="xi"):
        unified_interaction_matrix([0.1, 0.2], 1.0, -0.1)
    with pytest.raises(ValueError, match="p_OP"):
        project_to_sphere(np.eye(4), np.zeros(3))
    with pytest.raises(ValueError, match="depth"):
        sphere_from_perspective([0.1, 0.2], -1.0)
