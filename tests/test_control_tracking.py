"""The tracking estimates of ∂e/∂t (34.30–34.33) against independent truth: a
finite difference of the projected points of a moving target, the linear model
ė = L v_c + b stepped by hand, the Riccati recursion iterated to convergence, and
the sampled loop simulated."""

import numpy as np
import pytest

from drake_vs.control.tracking import (
    ConstantVelocityKalman,
    check_integral_gain,
    finite_difference_error_rate,
    integral_error_rate,
    integral_loop_spectral_radius,
    known_error_rate,
)
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.spatial import homogeneous, rotation_from_theta_u, se3_exp

P_O = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.02]])
X_CO = homogeneous(rotation_from_theta_u([0.2, -0.1, 0.4]), [0.05, -0.03, 0.8])
RNG = np.random.default_rng(7)


def _interaction(X_CO):
    s, Z = project_points(X_CO, P_O)
    return point_interaction_matrix(s, Z)


@pytest.mark.parametrize("V_O", [np.array([0.02, 0, 0, 0, 0, 0]),
                                 np.array([0.01, -0.03, 0.02, 0.3, -0.2, 0.5])])
def test_known_rate_is_the_derivative_of_the_moving_targets_features(V_O):
    # The target moves X_CO(t) = X_CO · exp(t V_O) before a still camera: its
    # features' central difference is b (truncation ~ h² ≈ 1e-10, rounding 1e-11).
    h = 1e-5
    s_plus, _ = project_points(X_CO @ se3_exp(V_O, h), P_O)
    s_minus, _ = project_points(X_CO @ se3_exp(V_O, -h), P_O)
    b = known_error_rate(_interaction(X_CO), X_CO, V_O)
    np.testing.assert_allclose(b, (s_plus - s_minus) / (2 * h), atol=1e-8)


def test_known_rate_is_the_camera_moving_the_other_way():
    # 34.30: the camera moving with −ᶜV_O V_O changes s by the same b. The
    # camera's motion: X_CO(t) = exp(−t v_c) X_CO for ṡ = L v_c.
    V_O, h = np.array([0.0, 0.02, -0.01, 0.1, 0.0, -0.2]), 1e-5
    b = known_error_rate(_interaction(X_CO), X_CO, V_O)
    v_c = np.linalg.lstsq(_interaction(X_CO), b, rcond=None)[0]
    s_plus, _ = project_points(se3_exp(v_c, -h) @ X_CO, P_O)
    s_minus, _ = project_points(se3_exp(v_c, h) @ X_CO, P_O)
    np.testing.assert_allclose((s_plus - s_minus) / (2 * h), b, atol=1e-8)


def test_finite_difference_is_b_exactly_in_the_linear_model():
    L, b, dt = RNG.normal(size=(8, 6)), RNG.normal(size=8), 0.04
    e = RNG.normal(size=8)
    for _ in range(5):
        v_c = RNG.normal(size=6)
        e_next = e + dt * (L @ v_c + b)  # ė = L v_c + b over the period.
        np.testing.assert_allclose(finite_difference_error_rate(e_next, e, L, v_c, dt),
                                   b, atol=1e-12)
        e = e_next


def test_integral_is_mu_times_the_sum():
    errors = RNG.normal(size=(4, 3))
    np.testing.assert_allclose(integral_error_rate(0.3, errors.sum(axis=0)),
                               0.3 * errors[0] + 0.3 * errors[1] + 0.3 * errors[2]
                               + 0.3 * errors[3])


def _simulated_integral_loop(gain, mu, dt, steps=3000):
    """|e| after ``steps`` of e_{k+1} = e_k − Δt (λ e_k + µ Σ_{j≤k} e_j), e_0 = 1."""
    e, total = 1.0, 0.0
    for _ in range(steps):
        total += e
        e = e - dt * (gain * e + mu * total)
    return abs(e)


@pytest.mark.parametrize("gain, mu", [(1.0, 0.0), (1.0, 0.01), (1.0, 2.0), (2.0, 0.04),
                                      (10.0, 30.0), (40.0, 1.0)])
def test_integral_spectral_radius_predicts_the_simulated_loop(gain, mu):
    dt = 0.04
    radius = integral_loop_spectral_radius(gain, mu, dt)
    decayed = _simulated_integral_loop(gain, mu, dt) < 1e-6
    assert decayed == (radius < 1.0), (radius, gain, mu)


def test_integral_gain_check_names_the_field():
    assert check_integral_gain("tracking.gain", 0.01, 1.0, 0.04) == 0.01
    for mu, words in ((-0.1, "≥ 0"), (200.0, "unstable")):
        with pytest.raises(ValueError, match="tracking.gain") as info:
            check_integral_gain("tracking.gain", mu, 1.0, 0.04)
        assert words in str(info.value)


def _riccati_filter_gain(A, C, W, V, iterations=20000):
    """K = P Cᵀ (C P Cᵀ + V)⁻¹ of the a priori covariance P iterated to a fixed
    point of P ← A (P − P Cᵀ (C P Cᵀ + V)⁻¹ C P) Aᵀ + W."""
    P = np.eye(len(A))
    for _ in range(iterations):
        S = C @ P @ C.T + V
        P = A @ (P - P @ C.T @ np.linalg.solve(S, C @ P)) @ A.T + W
    return (P @ C.T @ np.linalg.inv(C @ P @ C.T + V)).ravel()


@pytest.mark.parametrize("sigma, q", [(1e-3, 0.5), (1e-2, 0.05), (1e-4, 5.0)])
def test_kalman_gain_is_the_riccati_fixed_point(sigma, q):
    kalman = ConstantVelocityKalman(period=0.04, measurement_noise=sigma,
                                    acceleration_noise=q)
    dt = 0.04
    W = q * q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
    expected = _riccati_filter_gain(kalman.transition, np.array([[1.0, 0.0]]), W,
                                    np.array([[sigma**2]]))
    np.testing.assert_allclose(kalman.gain, expected, rtol=1e-6)


def test_kalman_recovers_a_constant_rate_and_predicts_without_measurements():
    kalman = ConstantVelocityKalman(period=0.04, measurement_noise=1e-3,
                                    acceleration_noise=0.5)
    L, b = RNG.normal(size=(4, 6)), np.array([0.03, -0.01, 0.0, 0.02])
    e, state = np.zeros(4), np.zeros((2, 4))
    for _ in range(200):
        u = L @ RNG.normal(size=6) * 0.1
        e = e + 0.04 * (u + b)  # The model exactly, no noise.
        state = kalman.step(state, e, u)
    np.testing.assert_allclose(state[1], b, atol=1e-9)
    np.testing.assert_allclose(state[0], e, atol=1e-9)
    u = L @ RNG.normal(size=6)
    predicted = kalman.step(state, None, u)
    np.testing.assert_allclose(predicted[0], state[0] + 0.04 * (u + state[1]))
    np.testing.assert_allclose(predicted[1], state[1])


def test_kalman_smooths_noise_that_the_finite_difference_amplifies():
    # With σ = 1e-3 on e, the finite difference's noise is σ√2/Δt ≈ 0.035; the
    # filter's b̂ with a small q (a slowly changing b) is several times quieter
    # (a property of filtering, with the seed fixed).
    sigma, dt, b = 1e-3, 0.04, 0.02
    kalman = ConstantVelocityKalman(period=dt, measurement_noise=sigma,
                                    acceleration_noise=0.01)
    rng = np.random.default_rng(3)
    e_true, state, previous, fd, kf = 0.0, np.zeros((2, 1)), None, [], []
    for k in range(2000):
        e_true += dt * b
        y = np.array([e_true + sigma * rng.normal()])
        state = kalman.step(state, y, np.zeros(1))
        if previous is not None and k > 500:
            fd.append(finite_difference_error_rate(y, previous, np.zeros((1, 6)),
                                                   np.zeros(6), dt)[0])
            kf.append(state[1, 0])
        previous = y
    fd_error, kf_error = np.std(np.array(fd) - b), np.std(np.array(kf) - b)
    assert fd_error == pytest.approx(sigma * np.sqrt(2) / dt, rel=0.1)
    assert kf_error < fd_error / 5


@pytest.mark.parametrize("field, kwargs", [
    ("period", dict(period=0.0, measurement_noise=1e-3, acceleration_noise=1.0)),
    ("measurement_noise", dict(period=0.04, measurement_noise=0.0, acceleration_noise=1.0)),
    ("acceleration_noise", dict(period=0.04, measurement_noise=1e-3,
                                acceleration_noise=float("nan"))),
])
def test_kalman_refuses_bad_parameters(field, kwargs):
    with pytest.raises(ValueError, match=field):
        ConstantVelocityKalman(**kwargs)
