"""Tests of drake_vs.spatial against independent references (Drake, Taylor series,
finite differences, closed-form properties)."""

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialVelocity

from drake_vs.spatial import (
    homogeneous,
    inverse_pose,
    reorder_twist,
    rotation_from_theta_u,
    se3_exp,
    skew,
    spatial_velocity_from_twist,
    theta_u_from_rotation,
    theta_u_interaction_matrix,
    twist_from_spatial_velocity,
    twist_transform,
)
from fixtures_reference_math import expm_taylor, twist_matrix

AXES = [
    np.array([1.0, 0.0, 0.0]),
    np.array([0.0, 1.0, 0.0]),
    np.array([0.0, 0.0, 1.0]),
    np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0),
    np.array([0.3, -0.8, 0.52]) / np.linalg.norm([0.3, -0.8, 0.52]),
]


def _rng(seed=0):
    return np.random.default_rng(seed)


def _random_unit(rng):
    u = rng.normal(size=3)
    return u / np.linalg.norm(u)


def _drake_rotation(angle, axis):
    return RotationMatrix(AngleAxis(angle, np.asarray(axis, dtype=float))).matrix()


# ---------------------------------------------------------------- skew


def test_skew_matches_cross_product_batched():
    rng = _rng(1)
    w = rng.normal(size=(5, 3))
    x = rng.normal(size=(5, 3))
    S = skew(w)
    assert S.shape == (5, 3, 3)
    npt.assert_allclose(np.einsum("nij,nj->ni", S, x), np.cross(w, x), atol=1e-14)
    # Antisymmetric, and a single vector works too.
    npt.assert_array_equal(S, -np.swapaxes(S, -1, -2))
    npt.assert_allclose(skew(w[0]) @ x[0], np.cross(w[0], x[0]), atol=1e-14)


# ---------------------------------------------------------------- twist order


def test_spatial_velocity_from_twist_against_drake():
    rng = _rng(2)
    for _ in range(5):
        v = rng.normal(size=3)
        w = rng.normal(size=3)
        V = spatial_velocity_from_twist(np.concatenate([v, w]))
        assert isinstance(V, SpatialVelocity)
        npt.assert_array_equal(V.rotational(), w)
        npt.assert_array_equal(V.translational(), v)
        # And back.
        npt.assert_array_equal(twist_from_spatial_velocity(V), np.concatenate([v, w]))
        npt.assert_array_equal(
            twist_from_spatial_velocity(SpatialVelocity(w=w, v=v)), np.concatenate([v, w]))


def test_reorder_twist_vector_against_drake_coeffs():
    rng = _rng(3)
    v = rng.normal(size=3)
    w = rng.normal(size=3)
    drake_vector = SpatialVelocity(w=w, v=v).get_coeffs()
    npt.assert_array_equal(reorder_twist(drake_vector), np.concatenate([v, w]))
    npt.assert_array_equal(reorder_twist(np.concatenate([v, w])), drake_vector)


def test_reorder_twist_is_involution():
    a = _rng(4).normal(size=(4, 6))
    npt.assert_array_equal(reorder_twist(reorder_twist(a)), a)
    assert not np.array_equal(reorder_twist(a), a)


def test_reorder_twist_jacobian_rows():
    rng = _rng(5)
    n = 7
    J_drake = rng.normal(size=(6, n))  # Rows (ω, v), as Drake's Jacobians.
    qdot = rng.normal(size=n)
    J_chapter = reorder_twist(J_drake, axis=-2)
    assert J_chapter.shape == (6, n)
    npt.assert_array_equal(J_chapter[:3], J_drake[3:])
    npt.assert_array_equal(J_chapter[3:], J_drake[:3])
    V = SpatialVelocity(J_drake @ qdot)
    npt.assert_allclose(J_chapter @ qdot, twist_from_spatial_velocity(V), atol=1e-14)
    # Batched Jacobians.
    Jb = rng.normal(size=(3, 6, n))
    npt.assert_array_equal(reorder_twist(Jb, axis=-2)[:, :3], Jb[:, 3:])


def test_reorder_twist_wrong_size():
    with pytest.raises(ValueError):
        reorder_twist(np.zeros(5))
    with pytest.raises(ValueError):
        reorder_twist(np.zeros((5, 6)), axis=-2)


# ---------------------------------------------------------------- rotations


def test_rotation_from_theta_u_against_drake():
    rng = _rng(6)
    angles = [0.0, 1e-9, 1e-5, 9.9e-5, 1.01e-4, 0.3, 1.5, 3.0, np.pi]
    for angle in angles:
        for axis in AXES + [_random_unit(rng)]:
            R = rotation_from_theta_u(angle * axis)
            npt.assert_allclose(R, _drake_rotation(angle, axis), atol=1e-14)
            npt.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
            npt.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)


def test_rotation_from_theta_u_batched():
    rng = _rng(7)
    tu = rng.normal(size=(2, 4, 3))
    R = rotation_from_theta_u(tu)
    assert R.shape == (2, 4, 3, 3)
    for i in range(2):
        for j in range(4):
            theta = np.linalg.norm(tu[i, j])
            npt.assert_allclose(R[i, j], _drake_rotation(theta, tu[i, j] / theta), atol=1e-14)


@pytest.mark.parametrize("theta", [1e-9, 1e-5, 0.5, 2.0, np.pi - 1e-3, np.pi - 1e-7])
@pytest.mark.parametrize("axis_index", range(len(AXES)))
def test_theta_u_round_trip(theta, axis_index):
    tu = theta * AXES[axis_index]
    got = theta_u_from_rotation(rotation_from_theta_u(tu))
    npt.assert_allclose(got, tu, rtol=1e-9, atol=1e-15)
    # Also against a Drake-built rotation.
    got_drake = theta_u_from_rotation(_drake_rotation(theta, AXES[axis_index]))
    npt.assert_allclose(got_drake, tu, rtol=1e-9, atol=1e-15)


def test_theta_u_round_trip_random():
    rng = _rng(8)
    theta = rng.uniform(0.0, np.pi, size=50)
    tu = theta[:, None] * np.stack([_random_unit(rng) for _ in range(50)])
    npt.assert_allclose(theta_u_from_rotation(rotation_from_theta_u(tu)), tu, atol=1e-10)


@pytest.mark.parametrize("axis_index", range(len(AXES)))
def test_theta_u_at_exactly_pi(axis_index):
    u = AXES[axis_index]
    R = _drake_rotation(np.pi, u)
    tu = theta_u_from_rotation(R)
    # The sign of u is ambiguous at π: check the norm, the axis up to sign, and exp.
    npt.assert_allclose(np.linalg.norm(tu), np.pi, atol=1e-12)
    npt.assert_allclose(np.abs(tu @ u), np.pi, atol=1e-12)
    npt.assert_allclose(rotation_from_theta_u(tu), R, atol=1e-12)


def test_theta_u_identity_is_zero():
    npt.assert_array_equal(theta_u_from_rotation(np.eye(3)), np.zeros(3))


def test_theta_u_batched_mixed_cases():
    # Identity, tiny, regular, near π and exactly π in one call: both branches of
    # the implementation are evaluated and then selected per entry.
    cases = [
        (0.0, AXES[0]),
        (1e-9, AXES[1]),
        (0.5, AXES[3]),
        (np.pi - 1e-3, AXES[4]),
        (np.pi - 1e-7, AXES[2]),
        (2.0, AXES[4]),
    ]
    R = np.stack([_drake_rotation(t, u) for t, u in cases])
    R_pi = _drake_rotation(np.pi, AXES[3])
    R_all = np.concatenate([R, R_pi[None]], axis=0)
    got = theta_u_from_rotation(R_all)
    assert got.shape == (7, 3)
    for i, (t, u) in enumerate(cases):
        npt.assert_allclose(got[i], t * u, rtol=1e-9, atol=1e-15)
    npt.assert_allclose(rotation_from_theta_u(got[6]), R_pi, atol=1e-12)
    # A (2, 3, 3, 3)-shaped batch gives the same values.
    R6 = R.reshape(2, 3, 3, 3)
    npt.assert_allclose(theta_u_from_rotation(R6).reshape(6, 3), got[:6], atol=0)


# ---------------------------------------------------------------- L_θu


def _theta_u_rate_fd(tu, w, h=1e-6):
    """d/dt θu(R · exp([ω t]×)) at t = 0, central differences: the camera C turns with
    body angular velocity ω (in C), so ᶜ*R_c(t + dt) = ᶜ*R_c(t) · exp([ω dt]×)."""
    R = rotation_from_theta_u(tu)
    plus = theta_u_from_rotation(R @ _drake_rotation(h * np.linalg.norm(w), w / np.linalg.norm(w)))
    minus = theta_u_from_rotation(R @ _drake_rotation(-h * np.linalg.norm(w), w / np.linalg.norm(w)))
    return (plus - minus) / (2.0 * h)


@pytest.mark.parametrize("theta", [1e-3, 0.3, 1.2, 2.5])
def test_theta_u_interaction_matrix_finite_differences(theta):
    # For θu of ᶜ*R_c with ω the camera's angular velocity in C, the derivative is
    # L_θu = I + W/2 + c W² (ViSP's vpFeatureThetaU::cdRc uses +θ/2 [u]×); the
    # sign printed in the chapter (34.21), −W/2, is the Jacobian for a left
    # perturbation exp([ω dt]×) · R and fails here.
    rng = _rng(9)
    u = _random_unit(rng)
    tu = theta * u
    L = theta_u_interaction_matrix(tu)
    for w in list(np.eye(3)) + [rng.normal(size=3)]:
        npt.assert_allclose(_theta_u_rate_fd(tu, w), L @ w, atol=1e-6)


def test_theta_u_interaction_matrix_symmetric_part_finite_differences():
    # The part of L_θu that does not depend on the sign convention of the [u]× term:
    # the symmetric part (I + c W²) matches the symmetric part of the finite-
    # difference Jacobian. Passes with the current code; the full check is above.
    rng = _rng(10)
    for theta in [1e-3, 0.3, 2.5]:
        tu = theta * _random_unit(rng)
        J = np.stack([_theta_u_rate_fd(tu, w) for w in np.eye(3)], axis=-1)
        L = theta_u_interaction_matrix(tu)
        npt.assert_allclose(0.5 * (L + L.T), 0.5 * (J + J.T), atol=1e-6)


def test_theta_u_interaction_matrix_identity_at_zero():
    npt.assert_array_equal(theta_u_interaction_matrix(np.zeros(3)), np.eye(3))
    npt.assert_allclose(theta_u_interaction_matrix(1e-12 * AXES[3]), np.eye(3), atol=1e-11)


def test_theta_u_interaction_matrix_fixes_theta_u():
    # L_θu θu = θu, hence L_θu⁻¹ θu = θu (the property behind ω = −λ θu).
    rng = _rng(11)
    tu = rng.uniform(0.0, 3.0, size=(6, 1)) * np.stack([_random_unit(rng) for _ in range(6)])
    L = theta_u_interaction_matrix(tu)
    assert L.shape == (6, 3, 3)
    npt.assert_allclose(np.einsum("nij,nj->ni", L, tu), tu, atol=1e-13)
    npt.assert_allclose(np.linalg.solve(L, tu[..., None])[..., 0], tu, atol=1e-12)


# ---------------------------------------------------------------- twist transform


def _random_pose(rng):
    rpy = RollPitchYaw(rng.uniform(-np.pi, np.pi, size=3))
    return RotationMatrix(rpy).matrix(), rng.normal(size=3)


def test_twist_transform_point_velocities():
    rng = _rng(12)
    for _ in range(5):
        R_AB, p_AB = _random_pose(rng)
        v_B = rng.normal(size=6)  # (v, ω) of the moving body, expressed in B.
        p_BP = rng.normal(size=3)  # A point fixed on the body, in B.
        v_A = twist_transform(R_AB, p_AB) @ v_B
        # Point velocity from the B twist, rotated to A.
        vel_from_B = R_AB @ (v_B[:3] + np.cross(v_B[3:], p_BP))
        # Point velocity from the A twist, the point expressed in A.
        p_AP = R_AB @ p_BP + p_AB
        vel_from_A = v_A[:3] + np.cross(v_A[3:], p_AP)
        npt.assert_allclose(vel_from_A, vel_from_B, atol=1e-12)
        npt.assert_allclose(v_A[3:], R_AB @ v_B[3:], atol=1e-14)


def test_twist_transform_against_drake_shift():
    rng = _rng(13)
    R_AB, p_AB = _random_pose(rng)
    v_B = rng.normal(size=6)
    V_B = SpatialVelocity(w=v_B[3:], v=v_B[:3])
    # Re-express in A, then shift the reference point from Bo to Ao (p_BoAo = −p_AB).
    V_A = V_B.Rotate(RotationMatrix(R_AB)).Shift(-p_AB)
    expected = np.concatenate([V_A.translational(), V_A.rotational()])
    npt.assert_allclose(twist_transform(R_AB, p_AB) @ v_B, expected, atol=1e-12)


def test_twist_transform_is_adjoint_and_batched():
    rng = _rng(14)
    poses = [_random_pose(rng) for _ in range(4)]
    R = np.stack([p[0] for p in poses])
    p = np.stack([p[1] for p in poses])
    V = twist_transform(R, p)
    assert V.shape == (4, 6, 6)
    for i in range(4):
        X = np.eye(4)
        X[:3, :3] = R[i]
        X[:3, 3] = p[i]
        v_B = rng.normal(size=6)
        npt.assert_allclose(
            twist_matrix(V[i] @ v_B), X @ twist_matrix(v_B) @ np.linalg.inv(X), atol=1e-12)


# ---------------------------------------------------------------- se3_exp


@pytest.mark.parametrize("w_norm", [0.0, 1e-6, 1e-3, 0.7, 3.0])
def test_se3_exp_against_taylor_series(w_norm):
    rng = _rng(15)
    for _ in range(5):
        v = rng.normal(size=3)
        w = w_norm * _random_unit(rng)
        dt = rng.uniform(0.2, 1.0)
        v_c = np.concatenate([v, w / dt])  # |ω dt| = w_norm.
        expected = expm_taylor(dt * twist_matrix(v_c))
        npt.assert_allclose(se3_exp(v_c, dt), expected, atol=1e-12, rtol=0)


def test_se3_exp_one_parameter_subgroup_and_batch():
    rng = _rng(16)
    v_c = rng.normal(size=6)
    a, b = 0.37, 1.21
    npt.assert_allclose(se3_exp(v_c, a) @ se3_exp(v_c, b), se3_exp(v_c, a + b), atol=1e-12)
    npt.assert_allclose(se3_exp(v_c, a) @ se3_exp(v_c, -a), np.eye(4), atol=1e-12)
    npt.assert_array_equal(se3_exp(v_c, 0.0), np.eye(4))
    # Batched twists and times.
    vb = rng.normal(size=(3, 6))
    dts = np.array([0.1, 0.5, 2.0])
    E = se3_exp(vb, dts)
    assert E.shape == (3, 4, 4)
    for i in range(3):
        npt.assert_allclose(E[i], expm_taylor(dts[i] * twist_matrix(vb[i]), terms=40), atol=1e-11)


# ---------------------------------------------------------------- poses


def test_inverse_pose_and_homogeneous():
    rng = _rng(17)
    R = np.stack([_random_pose(rng)[0] for _ in range(3)])
    p = rng.normal(size=(3, 3))
    X = homogeneous(R, p)
    assert X.shape == (3, 4, 4)
    npt.assert_array_equal(X[:, :3, :3], R)
    npt.assert_array_equal(X[:, :3, 3], p)
    npt.assert_array_equal(X[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (3, 1)))
    Xi = inverse_pose(X)
    npt.assert_allclose(Xi @ X, np.broadcast_to(np.eye(4), X.shape), atol=1e-14)
    npt.assert_allclose(X @ Xi, np.broadcast_to(np.eye(4), X.shape), atol=1e-14)
    npt.assert_allclose(Xi, np.linalg.inv(X), atol=1e-14)
    npt.assert_array_equal(Xi[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (3, 1)))


def test_se3_log_inverts_se3_exp():
    # The twist·time of a known exponential comes back, single and batched; a
    # rotation near π too (θ < π), and the identity gives zero.
    from drake_vs.spatial import se3_log

    rng = np.random.default_rng(34)
    twists = rng.normal(size=(20, 6))
    twists[0, 3:] = [0.0, 0.0, 3.1]  # θ close to π.
    for v in twists:
        np.testing.assert_allclose(se3_log(se3_exp(v, 0.5)), 0.5 * v, atol=1e-12)
    np.testing.assert_allclose(se3_log(se3_exp(twists, 0.25)), 0.25 * twists, atol=1e-12)
    np.testing.assert_array_equal(se3_log(np.eye(4)), np.zeros(6))
