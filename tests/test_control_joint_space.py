"""Layer-2 tests of drake_vs.control.joint_space (34.5.1 redundancy, 34.9 joint space).

The references are independent of the code under test: numpy's pinv and the normal
equations Jᵀ(JJᵀ + μ²I)⁻¹, a product-of-exponentials arm written out here (its
forward kinematics in closed form, its Jacobian from the joint axes), central
finite differences and a numpy Euler integration.
"""

import math
import warnings

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.control.joint_space import (
    adaptive_damping,
    damped_pseudo_inverse,
    direct_joint_law,
    feature_jacobian,
    joint_limit_avoidance_gradient,
    joint_velocity_from_twist,
    null_space_projection,
    scale_to_velocity_limits,
)
from drake_vs.features.points import point_interaction_matrix
from drake_vs.spatial import twist_transform
from fixtures_reference_math import expm_taylor, twist_matrix

# ------------------------------------------------------------------ a numpy arm


def _rotation(axis, angle):
    """Rodrigues, written out."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


class PoeArm:
    """Revolute joints about world axes w_i through world points p_i (at q = 0),
    end-effector frame N at home pose M, camera C rigidly on N at X_NC."""

    def __init__(self, axes, points, M, X_NC):
        self.w = np.array([np.asarray(a, float) / np.linalg.norm(a) for a in axes])
        self.p = np.asarray(points, float)
        self.M = np.asarray(M, float)
        self.X_NC = np.asarray(X_NC, float)
        self.n = len(axes)

    def _joint_transform(self, i, angle):
        R = _rotation(self.w[i], angle)
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = (np.eye(3) - R) @ self.p[i]
        return T

    def X_WN(self, q):
        T = np.eye(4)
        for i in range(self.n):
            T = T @ self._joint_transform(i, q[i])
        return T @ self.M

    def X_WC(self, q):
        return self.X_WN(q) @ self.X_NC

    def J_N(self, q):
        """(v, ω) Jacobian of N, expressed in N, from the moved joint axes."""
        X_WN = self.X_WN(q)
        R_NW = X_WN[:3, :3].T
        J = np.zeros((6, self.n))
        T = np.eye(4)
        for i in range(self.n):
            w_W = T[:3, :3] @ self.w[i]
            p_W = T[:3, :3] @ self.p[i] + T[:3, 3]
            J[:3, i] = R_NW @ np.cross(w_W, X_WN[:3, 3] - p_W)
            J[3:, i] = R_NW @ w_W
            T = T @ self._joint_transform(i, q[i])
        return J

    def V_CN(self):
        R_NC, p_NC = self.X_NC[:3, :3], self.X_NC[:3, 3]
        return twist_transform(R_NC.T, -R_NC.T @ p_NC)

    def J_C(self, q):
        """Camera-frame (v, ω) Jacobian in C: ᶜX_N ᴺJ."""
        return self.V_CN() @ self.J_N(q)


def _seven_dof_arm():
    rng = np.random.default_rng(7)
    axes = [[0, 0, 1], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1], [0, 1, 0],
            [0, 0, 1]]
    axes = [np.asarray(a, float) + 0.2 * rng.standard_normal(3) for a in axes]
    points = [[0, 0, 0.3], [0, 0, 0.3], [0.02, 0, 0.7], [0, 0.01, 0.7],
              [0, 0, 1.1], [0.01, 0, 1.1], [0, 0, 1.25]]
    M = np.eye(4)
    M[:3, 3] = [0.0, 0.0, 1.35]
    X_NC = np.eye(4)
    X_NC[:3, :3] = _rotation([1, 1, 0], 0.4)
    X_NC[:3, 3] = [0.05, -0.03, 0.08]
    return PoeArm(axes, points, M, X_NC)


def _random_matrix(rng, m, n, singular_values):
    U, _ = np.linalg.qr(rng.standard_normal((m, m)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    S = np.zeros((m, n))
    S[:len(singular_values), :len(singular_values)] = np.diag(singular_values)
    return U @ S @ V.T, U, V


# ------------------------------------------------------------------ damped inverse


@pytest.mark.parametrize("shape", [(6, 6), (6, 7), (4, 7), (8, 6), (6, 3)])
def test_undamped_equals_numpy_pinv(shape):
    rng = np.random.default_rng(1)
    J = rng.standard_normal(shape)
    result = damped_pseudo_inverse(J, 0.0)
    npt.assert_allclose(result.pinv, np.linalg.pinv(J), atol=1e-12)
    npt.assert_allclose(result.singular_values, np.linalg.svd(J, compute_uv=False))
    assert result.valid
    # Adaptive damping with ε below σ_min: no damping at all.
    sigma_min = np.linalg.svd(J, compute_uv=False)[-1]
    adaptive = damped_pseudo_inverse(J, 0.5, singular_threshold=0.5 * sigma_min)
    npt.assert_allclose(adaptive.pinv, np.linalg.pinv(J), atol=1e-12)
    assert adaptive.damping == 0.0


def test_damped_equals_normal_equations_and_batches():
    rng = np.random.default_rng(2)
    J = rng.standard_normal((5, 6, 7))
    mu = 0.3
    result = damped_pseudo_inverse(J, mu)
    for b in range(5):
        Jb = J[b]
        expected = Jb.T @ np.linalg.inv(Jb @ Jb.T + mu * mu * np.eye(6))
        npt.assert_allclose(result.pinv[b], expected, atol=1e-12)
    npt.assert_allclose(result.damping, mu)


def test_singular_jacobian_stays_bounded_while_pinv_blows_up():
    rng = np.random.default_rng(3)
    mu = 0.05
    J_sing, _, _ = _random_matrix(rng, 6, 6, [2.0, 1.5, 1.0, 0.7, 0.4, 0.0])
    J_near, _, _ = _random_matrix(rng, 6, 6, [2.0, 1.5, 1.0, 0.7, 0.4, 1e-9])
    bound = 1.0 / (2.0 * mu)
    for J in (J_sing, J_near):
        J_pinv = damped_pseudo_inverse(J, mu).pinv
        for v in rng.standard_normal((50, 6)):
            assert np.linalg.norm(J_pinv @ v) <= bound * np.linalg.norm(v) * (1 + 1e-12)
        assert np.all(np.isfinite(J_pinv))
    # The plain inverse of the nearly singular J along its weak direction:
    v = np.linalg.svd(J_near)[0][:, -1]
    assert np.linalg.norm(np.linalg.pinv(J_near, rcond=1e-12) @ v) > 1e8
    assert np.linalg.norm(damped_pseudo_inverse(J_near, mu).pinv @ v) <= bound
    # Adaptive: at the exact singularity the full μ_max is applied.
    adaptive = damped_pseudo_inverse(J_sing, mu, singular_threshold=0.1)
    npt.assert_allclose(adaptive.damping, mu)


def test_adaptive_damping_shape():
    mu_max, eps = 0.2, 0.1
    sigma = np.array([0.0, 0.05, 0.0999, 0.1, 0.5])
    mu = adaptive_damping(sigma, mu_max, eps)
    npt.assert_allclose(mu[0], mu_max)
    npt.assert_allclose(mu[1], mu_max * math.sqrt(0.75))
    assert mu[2] ** 2 < 0.01 * mu_max ** 2  # μ² is continuous at ε...
    assert mu[3] == 0.0 and mu[4] == 0.0  # ...and zero above.
    assert np.all(np.diff(mu) <= 0.0)
    npt.assert_allclose(adaptive_damping(sigma, mu_max, 0.0), mu_max)  # Constant.


def test_non_finite_input_gives_zeros_and_flag():
    J = np.ones((6, 7))
    J[2, 3] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = damped_pseudo_inverse(J, 0.1)
        assert not result.valid
        assert np.all(result.pinv == 0.0)
        assert np.all(np.isfinite(result.singular_values))
        good = np.random.default_rng(0).standard_normal((6, 7))
        out = joint_velocity_from_twist(good, [0, np.inf, 0, 0, 0, 0], damping=0.0)
        assert not out.valid and np.all(out.joint_velocity == 0.0)
        out = joint_velocity_from_twist(J, np.ones(6), damping=0.0,
                                        secondary=np.ones(7))
        assert not out.valid and np.all(out.joint_velocity == 0.0)
        out = joint_velocity_from_twist(good, np.ones(6), damping=0.0,
                                        secondary=np.full(7, np.nan))
        assert not out.valid and np.all(out.joint_velocity == 0.0)
        zero = damped_pseudo_inverse(np.zeros((6, 6)), 0.0)
        assert zero.valid and np.all(zero.pinv == 0.0)
    with pytest.raises(ValueError):
        damped_pseudo_inverse(good, -1.0)


# ------------------------------------------------------------------ velocity limits


def test_velocity_scaling_keeps_direction_and_meets_tightest_limit():
    lower = np.array([-1.0, -2.0, -0.5, -np.inf])
    upper = np.array([1.0, 0.5, 3.0, np.inf])
    qdot = np.array([0.8, 2.0, -1.0, 100.0])  # joint 1 is 4× over, joint 2 2× over.
    scaled, scale = scale_to_velocity_limits(qdot, lower, upper)
    npt.assert_allclose(scale, 0.25)
    npt.assert_allclose(scaled, 0.25 * qdot)
    npt.assert_allclose(scaled[1], upper[1])  # The tightest limit, met exactly.
    assert np.all(scaled <= upper) and np.all(scaled >= lower)
    # Within limits: untouched.
    inside = np.array([0.5, -1.0, 2.0, -7.0])
    out, s = scale_to_velocity_limits(inside, lower, upper)
    assert s == 1.0 and np.array_equal(out, inside)
    # Batched, with a non-finite row.
    batch = np.stack([qdot, inside, np.array([np.nan, 0, 0, 0])])
    out, s = scale_to_velocity_limits(batch, lower, upper)
    npt.assert_allclose(s, [0.25, 1.0, 0.0])
    assert np.all(out[2] == 0.0)
    with pytest.raises(ValueError):
        scale_to_velocity_limits(qdot, -lower, upper)


# ------------------------------------------------------------------ redundancy


def test_null_space_term_leaves_the_task_unchanged():
    rng = np.random.default_rng(4)
    J = rng.standard_normal((6, 7))
    P = null_space_projection(J, np.linalg.pinv(J))
    for x in rng.standard_normal((20, 7)):
        npt.assert_allclose(J @ (P @ x), 0.0, atol=1e-12)
    npt.assert_allclose(P @ P, P, atol=1e-12)
    v_c = rng.standard_normal(6)
    g = rng.standard_normal(7)
    plain = joint_velocity_from_twist(J, v_c, damping=0.0).joint_velocity
    with_task = joint_velocity_from_twist(J, v_c, damping=0.0, secondary=g,
                                          secondary_gain=2.0).joint_velocity
    npt.assert_allclose(J @ with_task, v_c, atol=1e-12)
    npt.assert_allclose(plain, np.linalg.pinv(J) @ v_c, atol=1e-12)
    # The secondary term is −k P ∇h.
    npt.assert_allclose(with_task - plain, -2.0 * (P @ g), atol=1e-12)
    # The exact projector is kept under damping: J q̇ still equals J J⁺_μ v_c.
    damped = joint_velocity_from_twist(J, v_c, damping=0.3, secondary=g)
    damped_plain = joint_velocity_from_twist(J, v_c, damping=0.3)
    npt.assert_allclose(J @ damped.joint_velocity, J @ damped_plain.joint_velocity,
                        atol=1e-12)
    # A 6×6 full-rank J has no null space: the secondary task does nothing.
    J6 = rng.standard_normal((6, 6))
    a = joint_velocity_from_twist(J6, v_c, damping=0.0, secondary=g[:6]).joint_velocity
    npt.assert_allclose(a, np.linalg.solve(J6, v_c), atol=1e-10)
    # A 3-row task on 7 joints.
    J3 = rng.standard_normal((3, 7))
    b = joint_velocity_from_twist(J3, v_c[:3], damping=0.0, secondary=g).joint_velocity
    npt.assert_allclose(J3 @ b, v_c[:3], atol=1e-12)
    assert np.linalg.norm(b - np.linalg.pinv(J3) @ v_c[:3]) > 0.1


def _limit_cost(q, lower, upper):
    middle = 0.5 * (lower + upper)
    return 0.5 * np.sum(((q - middle) / (upper - lower)) ** 2)


def test_joint_limit_gradient_against_finite_differences():
    lower = np.array([-2.0, -1.0, 0.0, -np.inf])
    upper = np.array([2.0, 3.0, 0.5, np.inf])
    q = np.array([1.5, -0.7, 0.45, 10.0])
    g = joint_limit_avoidance_gradient(q, lower, upper)
    h = 1e-6
    for i in range(3):
        e = np.zeros(4)
        e[i] = h
        fd = (_limit_cost(q[:3] + e[:3], lower[:3], upper[:3])
              - _limit_cost(q[:3] - e[:3], lower[:3], upper[:3])) / (2 * h)
        npt.assert_allclose(g[i], fd, rtol=1e-7)
    assert g[3] == 0.0  # Infinite range: ignored.
    npt.assert_allclose(joint_limit_avoidance_gradient(
        0.5 * (lower[:3] + upper[:3]), lower[:3], upper[:3]), 0.0)
    assert np.all(np.isfinite(joint_limit_avoidance_gradient(
        np.array([np.nan, 0, 0, 0]), lower, upper)))


def _simulate(arm, q0, v_c, lower, upper, gain, dt=0.005, steps=300):
    q = q0.copy()
    residual = 0.0
    for _ in range(steps):
        J = arm.J_C(q)
        grad = joint_limit_avoidance_gradient(q, lower, upper)
        qdot = joint_velocity_from_twist(J, v_c, damping=0.0, secondary=grad,
                                         secondary_gain=gain).joint_velocity
        residual = max(residual, np.max(np.abs(J @ qdot - v_c)))
        q = q + dt * qdot
    return q, residual


def test_gradient_projection_moves_away_from_a_limit_while_the_twist_is_realised():
    arm = _seven_dof_arm()
    lower = np.full(7, -3.0)
    upper = np.full(7, 3.0)
    lower[6], upper[6] = -0.9, 0.9
    q0 = np.array([0.2, 0.5, 0.3, -1.0, 0.3, 0.8, 0.85])  # Joint 6: 0.05 from its limit.
    v_c = np.array([0.03, -0.02, 0.04, 0.05, -0.03, 0.02])
    steps, dt = 300, 0.005
    q_free, res_free = _simulate(arm, q0, v_c, lower, upper, 0.0, dt, steps)
    q_avoid, res_avoid = _simulate(arm, q0, v_c, lower, upper, 5.0, dt, steps)
    assert res_free < 1e-9 and res_avoid < 1e-9  # J q̇ = v_c at every step.
    margin0 = upper[6] - q0[6]
    assert upper[6] - q_avoid[6] > margin0 + 0.3  # Moved away from the limit...
    assert q_free[6] > upper[6]  # ...while the minimum-norm solution runs past it.
    assert _limit_cost(q_avoid, lower, upper) < _limit_cost(q_free, lower, upper)
    # Both realise the same camera motion: X_WC(q0) exp(v̂_c T).
    X_goal = arm.X_WC(q0) @ expm_taylor(twist_matrix(v_c * steps * dt))
    for q in (q_free, q_avoid):
        npt.assert_allclose(arm.X_WC(q), X_goal, atol=2e-3)


# ------------------------------------------------------------------ feature Jacobian


def _project(arm, q, P_W):
    X_CW = np.linalg.inv(arm.X_WC(q))
    p_C = X_CW[:3, :3] @ P_W + X_CW[:3, 3]
    return p_C[:2] / p_C[2], p_C[2]


def test_feature_jacobian_against_finite_differences():
    arm = _seven_dof_arm()
    q = np.array([0.3, -0.4, 0.2, -1.2, 0.5, 0.7, 0.1])
    X_WC = arm.X_WC(q)
    points_C = np.array([[0.1, -0.05, 0.6], [-0.12, 0.08, 0.8]])
    points_W = points_C @ X_WC[:3, :3].T + X_WC[:3, 3]
    s, Z = [], []
    for P in points_W:
        si, zi = _project(arm, q, P)
        s.extend(si)
        Z.append(zi)
    L_s = point_interaction_matrix(np.array(s), np.array(Z))
    J_s = feature_jacobian(L_s, arm.V_CN(), arm.J_N(q))
    assert J_s.shape == (4, 7)
    h = 1e-5
    for i in range(7):
        e = np.zeros(7)
        e[i] = h
        plus = np.concatenate([_project(arm, q + e, P)[0] for P in points_W])
        minus = np.concatenate([_project(arm, q - e, P)[0] for P in points_W])
        npt.assert_allclose(J_s[:, i], (plus - minus) / (2 * h), atol=1e-8)
    # With the camera's own Jacobian, ᶜX_N is already inside: V_CN = I.
    npt.assert_allclose(feature_jacobian(L_s, np.eye(6), arm.J_C(q)), J_s, atol=1e-12)


def test_direct_joint_law():
    arm = _seven_dof_arm()
    q = np.array([0.3, -0.4, 0.2, -1.2, 0.5, 0.7, 0.1])
    rng = np.random.default_rng(5)
    L_s = point_interaction_matrix(rng.uniform(-0.3, 0.3, 8), rng.uniform(0.5, 1.5, 4))
    J_s = feature_jacobian(L_s, arm.V_CN(), arm.J_N(q))  # 8×7: k > n.
    e = rng.standard_normal(8)
    out = direct_joint_law(J_s, e, 0.7, damping=0.0)
    npt.assert_allclose(out.joint_velocity, -0.7 * np.linalg.pinv(J_s) @ e, atol=1e-12)
    # k < n (three features, say): ė = J_s q̇ = −λ e exactly, and a secondary task
    # in the null space leaves that untouched.
    J3 = J_s[:3]
    g = rng.standard_normal(7)
    out = direct_joint_law(J3, e[:3], 0.7, damping=0.0, secondary=g)
    npt.assert_allclose(J3 @ out.joint_velocity, -0.7 * e[:3], atol=1e-12)
    # Batched gains.
    batch = direct_joint_law(np.stack([J_s, J_s]), np.stack([e, e]),
                             np.array([0.7, 1.4]), damping=0.0)
    npt.assert_allclose(batch.joint_velocity[1], 2 * batch.joint_velocity[0], atol=1e-12)


def test_blocked_joints_are_near_a_limit_and_clipped_into_it():
    from drake_vs.control.joint_limits import blocked_joints

    q_lower, q_upper = np.full(4, -1.0), np.array([1.0, 1.0, 1.0, np.inf])
    q = np.array([0.995, -0.995, 0.5, 1e9])
    lower, upper = np.full(4, -0.1), np.full(4, 0.1)
    # Joint 0 into its upper limit, joint 1 into its lower one, both within 0.01:
    # blocked. Joint 2 is clipped but far from its limits; joint 3 has none.
    requested = np.array([0.3, -0.3, 0.3, 0.3])
    np.testing.assert_array_equal(
        blocked_joints(q, q_lower, q_upper, requested, lower, upper, 0.01), [0, 1])
    # Moving away from the limits, or within the bounds: none.
    np.testing.assert_array_equal(
        blocked_joints(q, q_lower, q_upper, -requested, lower, upper, 0.01), [])
    np.testing.assert_array_equal(
        blocked_joints(q, q_lower, q_upper, np.full(4, 0.05), lower, upper, 0.01), [])
    np.testing.assert_array_equal(
        blocked_joints(q, q_lower, q_upper, np.full(4, np.nan), lower, upper, 0.01), [])
