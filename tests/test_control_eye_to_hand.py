"""Layer-2 tests of drake_vs.control.eye_to_hand (34.9: 34.36, 34.37, 34.39, 34.40).

The kinematic chain is the real one: the Viper 850 in a MultibodyPlant of the
test's own, ᴺJ from Drake's CalcJacobianSpatialVelocity (link6, expressed in
link6). The references are central finite differences in q of the projected
marker points, computed from the plant's forward kinematics, and Drake's own
Jacobians at other points and in other frames.
"""

import functools
import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from drake_vs.control.eye_to_hand import (
    base_referenced_jacobian,
    eye_to_hand_feature_jacobian,
    eye_to_hand_feature_jacobian_from_base,
    joint_space_stability_margins,
)
from drake_vs.control.joint_space import feature_jacobian
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.scenes.arm import VIPER850_Q_READY, VIPER850_X_6C, AddViper850
from drake_vs.spatial import (
    homogeneous,
    inverse_pose,
    reorder_twist,
    rotation_from_theta_u,
    twist_transform,
)

# A generic configuration near "ready" (flange looking down), no symmetry.
Q0 = np.array(VIPER850_Q_READY) + np.array([0.2, 0.1, -0.2, 0.3, -0.2, 0.4])
# Four marker points 5 cm in front of the flange (along z6), a 6 cm square.
P_NM = np.array([[-0.03, -0.03, 0.05], [0.03, -0.03, 0.05],
                 [0.03, 0.03, 0.05], [-0.02, 0.03, 0.05]])
H = 1e-6  # Central-difference step [rad].


@functools.lru_cache(maxsize=1)
def _arm():
    plant = MultibodyPlant(0.0)
    AddViper850(plant)
    plant.Finalize()
    return plant, plant.GetFrameByName("link6"), plant.CreateDefaultContext()


def _X_0N(q):
    plant, link6, context = _arm()
    plant.SetPositions(context, q)
    return plant.CalcRelativeTransform(context, plant.world_frame(), link6).GetAsMatrix4()


def _drake_jacobian(q, p_NQ, expressed_in_world):
    """Drake's J of the point Q of link6 (at p_NQ in N), measured in the world,
    expressed in the world or in link6, reordered to (v, ω)."""
    plant, link6, context = _arm()
    plant.SetPositions(context, q)
    J = plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, link6, np.asarray(p_NQ, float),
        plant.world_frame(), plant.world_frame() if expressed_in_world else link6)
    return reorder_twist(J, axis=-2)


def _J_N(q):
    return _drake_jacobian(q, np.zeros(3), expressed_in_world=False)


def _camera_facing_marker(q, distance=0.5):
    """X_0C of a fixed camera `distance` in front of the marker at q, its optical
    axis back along −z6 and rolled a little (no special alignment)."""
    X_0N = _X_0N(q)
    R_0C = X_0N[:3, :3] @ rotation_from_theta_u([math.pi, 0.0, 0.0]) \
        @ rotation_from_theta_u([0.1, -0.15, 0.3])
    p_0C = X_0N[:3, :3] @ np.array([0.01, -0.02, 0.05]) + X_0N[:3, 3] \
        - distance * R_0C[:, 2]
    return homogeneous(R_0C, p_0C)


X_0C = _camera_facing_marker(Q0)
X_C0 = inverse_pose(X_0C)


def _s_eye_to_hand(q, X_C0=X_C0, p_NM=P_NM):
    s, Z = project_points(X_C0 @ _X_0N(q), p_NM)
    assert np.all(Z > 0.1)
    return s, Z


def _fd(f, q):
    cols = []
    for j in range(q.size):
        dq = np.zeros(q.size)
        dq[j] = H
        cols.append((f(q + dq) - f(q - dq)) / (2 * H))
    return np.stack(cols, axis=-1)


# ------------------------------------------------------------------ ⁰J


def test_base_referenced_jacobian_is_drakes_jacobian_at_the_base_origin():
    """⁰X_N ᴺJ = Drake's J of the link6 point that is at the world origin,
    expressed in the world (an independent computation of the same twist)."""
    X_0N = _X_0N(Q0)
    p_N0 = inverse_pose(X_0N)[:3, 3]
    npt.assert_allclose(base_referenced_jacobian(X_0N, _J_N(Q0)),
                        _drake_jacobian(Q0, p_N0, expressed_in_world=True),
                        atol=1e-12)


def test_base_referenced_jacobian_broadcasts():
    qs = [Q0, Q0 + 0.1, Q0 - 0.2]
    X, J = np.stack([_X_0N(q) for q in qs]), np.stack([_J_N(q) for q in qs])
    batch = base_referenced_jacobian(X, J)
    for i in range(3):
        npt.assert_allclose(batch[i], base_referenced_jacobian(X[i], J[i]), atol=1e-14)


# ------------------------------------------------------------------ J_s vs FD


def test_both_eye_to_hand_jacobians_match_finite_differences():
    """ṡ = J_s q̇ for the marker points seen by the fixed camera: (34.36) with
    X_CN = X_C0 X_0N(q) and (34.37) with the true ᶜX_0 agree with each other to
    round-off and with central differences of the projected points in q."""
    s, Z = _s_eye_to_hand(Q0)
    L = point_interaction_matrix(s, Z)
    X_0N, J_N = _X_0N(Q0), _J_N(Q0)
    J_36 = eye_to_hand_feature_jacobian(L, X_C0 @ X_0N, J_N)
    J_37 = eye_to_hand_feature_jacobian_from_base(
        L, X_C0, base_referenced_jacobian(X_0N, J_N))
    J_fd = _fd(lambda q: _s_eye_to_hand(q)[0], Q0)
    assert J_36.shape == (8, 6)
    npt.assert_allclose(J_36, J_37, atol=1e-12)
    scale = np.abs(J_fd).max()
    assert scale > 0.1
    npt.assert_allclose(J_36, J_fd, atol=1e-7 * scale)


def test_velocity_of_the_flange_origin_gives_the_wrong_jacobian():
    """Using the velocity of N's origin expressed in 0 (blockdiag(R_0N, R_0N) ᴺJ,
    Drake's J of link6's origin expressed in the world) in place of ⁰X_N ᴺJ in
    (34.37) is wrong: J_s is off by far more than the finite-difference error;
    the two Jacobians differ by p_0N × ω in their linear rows."""
    s, Z = _s_eye_to_hand(Q0)
    L = point_interaction_matrix(s, Z)
    X_0N, J_N = _X_0N(Q0), _J_N(Q0)
    R = X_0N[:3, :3]
    J_origin_in_0 = _drake_jacobian(Q0, np.zeros(3), expressed_in_world=True)
    npt.assert_allclose(J_origin_in_0, twist_transform(R, np.zeros(3)) @ J_N,
                        atol=1e-12)  # It is what the docstring says it is.
    J_wrong = eye_to_hand_feature_jacobian_from_base(L, X_C0, J_origin_in_0)
    J_fd = _fd(lambda q: _s_eye_to_hand(q)[0], Q0)
    error = np.abs(J_wrong - J_fd).max() / np.abs(J_fd).max()
    assert error > 0.2, error
    # ⁰J − J_origin_in_0: p_0N × ω in the linear rows (ω = R_0N ᴺJ_ω q̇), 0 below.
    difference = base_referenced_jacobian(X_0N, J_N) - J_origin_in_0
    p = X_0N[:3, 3]
    npt.assert_allclose(difference[:3], np.cross(p, (R @ J_N[3:]).T).T, atol=1e-12)
    npt.assert_allclose(difference[3:], 0.0, atol=1e-12)


# ------------------------------------------------------------------ Fig. 34.15


def test_eye_in_hand_and_eye_to_hand_see_opposite_image_motions():
    """Fig. 34.15: the mirror situation, made exact. Eye-in-hand: the camera C on
    link6 at X_NC (the arm's camera mount) looks at fixed world points p_0P, half
    a metre in front of it at q0. Eye-to-hand: a fixed camera C' placed where C is
    at q0 (X_0C' = X_0N(q0) X_NC) looks at points on the tool placed where the
    world points are at q0 (p_NM = X_N0(q0) p_0P). At q0 both cameras see the same
    image s with the same depths, so L_s and ᶜX_N are the same; then for every q̇

        J_s(eye-to-hand) q̇ = −J_s(eye-in-hand) q̇,

    both from the formulas, (34.36) and (34.35), and from central differences of
    the two image trajectories s(q) in q."""
    X_NC = VIPER850_X_6C
    X_0N = _X_0N(Q0)
    X_0C = X_0N @ X_NC
    p_CP = np.array([[-0.08, -0.05, 0.5], [0.1, -0.07, 0.55],
                     [0.06, 0.09, 0.45], [-0.07, 0.08, 0.5]])
    p_0P = p_CP @ X_0C[:3, :3].T + X_0C[:3, 3]
    X_N0 = inverse_pose(X_0N)
    p_NM = p_0P @ X_N0[:3, :3].T + X_N0[:3, 3]
    X_C0_fixed = inverse_pose(X_0C)

    def s_in_hand(q):
        return project_points(inverse_pose(_X_0N(q) @ X_NC), p_0P)

    def s_to_hand(q):
        return project_points(X_C0_fixed @ _X_0N(q), p_NM)

    (s1, Z1), (s2, Z2) = s_in_hand(Q0), s_to_hand(Q0)
    npt.assert_allclose(s1, s2, atol=1e-12)  # The same image at q0.
    npt.assert_allclose(Z1, Z2, atol=1e-12)
    L = point_interaction_matrix(s1, Z1)
    J_N = _J_N(Q0)
    X_CN = inverse_pose(X_NC)
    J_in_hand = feature_jacobian(L, twist_transform(X_CN[:3, :3], X_CN[:3, 3]), J_N)
    J_to_hand = eye_to_hand_feature_jacobian(L, X_C0_fixed @ X_0N, J_N)
    npt.assert_allclose(J_to_hand, -J_in_hand, atol=1e-12)

    fd_in = _fd(lambda q: s_in_hand(q)[0], Q0)
    fd_to = _fd(lambda q: s_to_hand(q)[0], Q0)
    scale = np.abs(fd_in).max()
    npt.assert_allclose(fd_in, J_in_hand, atol=1e-7 * scale)
    npt.assert_allclose(fd_to, J_to_hand, atol=1e-7 * scale)
    qdot = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.6])
    sdot_in, sdot_to = fd_in @ qdot, fd_to @ qdot
    assert np.linalg.norm(sdot_in) > 0.05
    npt.assert_allclose(sdot_to, -sdot_in, atol=1e-7 * scale)


# ------------------------------------------------------------------ margins


def _true_and_estimated(X_C0_hat, p_NM=P_NM, J_0=None):
    """J_s (true extrinsic) and Ĵ_s (the extrinsic X_C0_hat, L̂ = L) of (34.37)."""
    s, Z = _s_eye_to_hand(Q0, p_NM=p_NM)
    L = point_interaction_matrix(s, Z)
    if J_0 is None:
        J_0 = base_referenced_jacobian(_X_0N(Q0), _J_N(Q0))
    return (eye_to_hand_feature_jacobian_from_base(L, X_C0_hat, J_0),
            eye_to_hand_feature_jacobian_from_base(L, X_C0, J_0))


@pytest.mark.parametrize("points", [3, 4])
def test_exact_jacobian_has_unit_margins(points):
    """Ĵ_s = J_s of full column rank (k = 6 = n with three points, k = 8 > n with
    four): Ĵ_s⁺ J_s = I, both margins 1."""
    J_s_hat, J_s = _true_and_estimated(X_C0, p_NM=P_NM[:points])
    margins = joint_space_stability_margins(J_s_hat, J_s)
    assert margins.symmetric == pytest.approx(1.0, abs=1e-9)
    assert margins.eigenvalue == pytest.approx(1.0, abs=1e-9)


AXIS = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])


@pytest.mark.parametrize("points", [3, 4])
@pytest.mark.parametrize("theta_deg", [10.0, 45.0, 80.0, 100.0, 150.0])
@pytest.mark.parametrize("side", ["base", "camera"])
def test_rotated_extrinsic_margins_closed_form(points, theta_deg, side):
    """What holds exactly. Let X̂_C0 = X_C0 X_e (error on the base side) or
    X_e X_C0 (on the camera side, = X_C0 (X_0C X_e X_C0), a rigid error of the
    same angle); E = twist_transform of that base-side error, rotation angle θ.
    With L̂ = L, n = 6, ⁰J invertible and L ᶜX_0 of full column rank 6 (k ≥ 6),
    (A B)⁺ = B⁻¹ A⁺ gives

        Ĵ_s⁺ J_s = ⁰J⁻¹ E⁻¹ ⁰J,

    similar to E⁻¹ = blockdiag(R_eᵀ, R_eᵀ) (+ a translation block above the
    diagonal): eigenvalues 1, 1, e^{±iθ}, e^{±iθ}, whatever the translation error.
    So min Re λ = cos θ exactly (negative past 90°: at 100° the loop is locally
    unstable), and the symmetric-part margin is ≤ cos θ (Re λ ≥ λ_min of the
    symmetric part), with equality when ⁰J is orthogonal and the error a pure
    rotation (next test); for the arm's ⁰J it is well below."""
    theta = math.radians(theta_deg)
    X_e = homogeneous(rotation_from_theta_u(theta * AXIS), [0.02, -0.01, 0.03])
    X_C0_hat = X_C0 @ X_e if side == "base" else X_e @ X_C0
    J_s_hat, J_s = _true_and_estimated(X_C0_hat, p_NM=P_NM[:points])
    margins = joint_space_stability_margins(J_s_hat, J_s)
    # Each eigenvalue is double and (with the translation error) the matrix is
    # defective: round-off ε moves such an eigenvalue by ~√ε, hence 1e-6.
    assert margins.eigenvalue == pytest.approx(math.cos(theta), abs=1e-6)
    # For the arm's ⁰J (far from orthogonal) the sufficient condition is much
    # more conservative: at 45° it already fails (≈ −0.7) while Re λ = 0.71.
    assert margins.symmetric < math.cos(theta) - 0.1
    eig = list(np.linalg.eigvals(np.linalg.pinv(J_s_hat) @ J_s))
    for want in [1, 1] + [np.exp(1j * theta), np.exp(-1j * theta)] * 2:
        nearest = min(range(len(eig)), key=lambda i: abs(eig[i] - want))
        assert abs(eig.pop(nearest) - want) < 1e-6, want
    if theta_deg == 100.0:
        assert margins.eigenvalue < 0.0 and margins.symmetric < 0.0


@pytest.mark.parametrize("theta_deg", [10.0, 45.0, 100.0])
def test_rotated_extrinsic_with_orthogonal_jacobian_has_symmetric_margin_cos(theta_deg):
    """⁰J = I (a robot whose joints are the six twist components at 0) and a
    pure rotation error: Ĵ_s⁺ J_s = blockdiag(R_eᵀ, R_eᵀ), symmetric part
    blockdiag((R_e + R_eᵀ)/2) with eigenvalues 1 and cos θ: both margins cos θ."""
    theta = math.radians(theta_deg)
    X_e = homogeneous(rotation_from_theta_u(theta * AXIS), np.zeros(3))
    J_s_hat, J_s = _true_and_estimated(X_C0 @ X_e, J_0=np.eye(6))
    margins = joint_space_stability_margins(J_s_hat, J_s)
    assert margins.symmetric == pytest.approx(math.cos(theta), abs=1e-9)
    assert margins.eigenvalue == pytest.approx(math.cos(theta), abs=1e-9)


def test_margins_batch_and_non_finite_inputs():
    J_s_hat, J_s = _true_and_estimated(
        X_C0 @ homogeneous(rotation_from_theta_u(0.5 * AXIS), np.zeros(3)))
    one = joint_space_stability_margins(J_s_hat, J_s)
    bad = J_s_hat.copy()
    bad[0, 0] = np.nan
    batch = joint_space_stability_margins(np.stack([J_s_hat, bad, J_s]), J_s)
    npt.assert_allclose(batch.symmetric[[0, 2]], [one.symmetric, 1.0], atol=1e-9)
    npt.assert_allclose(batch.eigenvalue[[0, 2]], [one.eigenvalue, 1.0], atol=1e-9)
    assert np.isnan(batch.symmetric[1]) and np.isnan(batch.eigenvalue[1])
    single = joint_space_stability_margins(J_s_hat, np.full_like(J_s, np.inf))
    assert math.isnan(single.symmetric) and math.isnan(single.eigenvalue)
    with pytest.raises(ValueError, match="J_s_hat"):
        joint_space_stability_margins(J_s_hat[:, :5], J_s)


def test_rank_deficient_estimate_has_zero_margin():
    """Ĵ_s of rank < n (its column for joint 6 zeroed): Ĵ_s⁺ J_s has rank < n,
    so 0 is an eigenvalue and neither margin is positive."""
    J_s_hat, J_s = _true_and_estimated(X_C0)
    J_s_hat = J_s_hat.copy()
    J_s_hat[:, 5] = 0.0  # The law would never move joint 6.
    margins = joint_space_stability_margins(J_s_hat, J_s)
    assert margins.eigenvalue == pytest.approx(0.0, abs=1e-9)
    assert margins.symmetric <= 1e-9
