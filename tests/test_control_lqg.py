"""Layer-2 tests of drake_vs.control.lqg: the PBH tests on hand-built pairs, the LQR
and Kalman gains against their scalar closed forms, the refusals by name, and one
sample of the law written out with numpy.

No pair that the Riccati solver would abort on is ever passed to a solver here
except through the functions under test, which must refuse it first: a failure
of that contract kills the test process rather than failing one test.
"""

import math

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.control.lqg import (
    feature_space_model,
    input_weight_for_gain,
    is_detectable,
    is_stabilizable,
    kalman_gain,
    lqg_update,
    lqr_gain,
    predicted_error,
    process_noise_covariance,
    task_space_model,
    warm_start_gain,
)
from drake_vs.features.points import point_interaction_matrix, project_points

T = 0.04
SQUARE = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])


def _tutorial_L():
    """L of the tutorial's four points seen from 0.75 m (8×6, rank 6)."""
    X_CO = np.eye(4)
    X_CO[2, 3] = 0.75
    s, Z = project_points(X_CO, SQUARE)
    return point_interaction_matrix(s, Z)


ROTATION = np.array([[math.cos(0.5), -math.sin(0.5)], [math.sin(0.5), math.cos(0.5)]])


@pytest.mark.parametrize("A, B, expected", [
    (np.diag([0.5, 2.0]), [[1.0], [0.0]], False),   # λ = 2 unreached.
    (np.diag([0.5, 2.0]), [[0.0], [1.0]], True),    # Only the stable λ = 0.5 unreached.
    (np.diag([0.5, 0.2]), np.zeros((2, 1)), True),  # Stable: nothing to reach.
    ([[1.0, 1.0], [0.0, 1.0]], [[0.0], [1.0]], True),   # Jordan block, controllable.
    ([[1.0, 1.0], [0.0, 1.0]], [[1.0], [0.0]], False),  # Jordan block, the chain's end.
    (ROTATION, np.zeros((2, 1)), False),         # |λ| = 1, complex pair.
    (ROTATION, [[1.0], [0.0]], True),
    (np.eye(3), np.eye(3)[:, :2], False),           # A repeated λ = 1, two inputs for 3.
    (np.eye(2), [[1.0, 0.0], [0.0, math.nan]], False),  # Not finite: not.
])
def test_pbh_stabilizability_of_hand_built_pairs(A, B, expected):
    assert is_stabilizable(A, B) is expected


@pytest.mark.parametrize("A, C, expected", [
    (np.diag([0.5, 2.0]), [[1.0, 0.0]], False),
    (np.diag([0.5, 2.0]), [[0.0, 1.0]], True),
    ([[1.0, 1.0], [0.0, 1.0]], [[1.0, 0.0]], True),   # Sees the chain's start.
    ([[1.0, 1.0], [0.0, 1.0]], [[0.0, 1.0]], False),
    (np.eye(8), np.eye(8), True),                      # The feature filter's pair.
])
def test_pbh_detectability_of_hand_built_pairs(A, C, expected):
    assert is_detectable(A, C) is expected


def test_feature_space_pair_of_eight_features_is_not_stabilizable():
    """(I, T L̂) for k = 8: the 2 directions outside the range of L̂ stay at λ = 1."""
    L = _tutorial_L()
    assert np.linalg.matrix_rank(L) == 6
    A, B = feature_space_model(L, T)
    npt.assert_array_equal(A, np.eye(8))
    npt.assert_array_equal(B, T * L)
    assert not is_stabilizable(A, B)
    with pytest.raises(ValueError, match=r"^\(A, B\): not stabilisable, the mode at "
                                         r"λ = 1 ") as raised:
        lqr_gain(A, B, np.eye(8), np.eye(6))  # Refused: the solver would abort.
    assert "\n" not in str(raised.value)


def test_task_space_pair_is_stabilizable():
    A, B = task_space_model(T)
    npt.assert_array_equal(A, np.eye(6))
    npt.assert_array_equal(B, T * np.eye(6))
    assert is_stabilizable(A, B)
    L = _tutorial_L()  # x = L̂⁺ e moves by L̂⁺ (T L̂ v) = T v: the same pair.
    assert is_stabilizable(np.eye(6), np.linalg.pinv(L) @ (T * L))


def _scalar_riccati_lqr_gain(q, r, period):
    """x⁺ = x + T u, cost q x² + r u²: P = q + P − (T P)² / (r + T² P), i.e.
    T² P² − q T² P − q r = 0, and K = T P / (r + T² P)."""
    P = (q + math.sqrt(q * q + 4.0 * q * r / period**2)) / 2.0
    return period * P / (r + period**2 * P)


@pytest.mark.parametrize("q, r", [(1.0, 1.0), (1.0, 0.01), (10.0, 3.0), (0.2, 50.0)])
def test_lqr_gain_matches_the_scalar_closed_form(q, r):
    K = lqr_gain(*task_space_model(T), q * np.eye(6), r * np.eye(6))
    npt.assert_allclose(K, _scalar_riccati_lqr_gain(q, r, T) * np.eye(6), rtol=1e-9,
                        atol=1e-12)


def test_lqr_gain_of_diagonal_weights_is_the_closed_form_per_axis():
    q = np.array([1.0, 2.0, 3.0, 0.5, 0.25, 4.0])
    r = np.array([0.1, 1.0, 10.0, 0.3, 2.0, 0.05])
    K = lqr_gain(*task_space_model(T), np.diag(q), np.diag(r))
    expected = [_scalar_riccati_lqr_gain(qi, ri, T) for qi, ri in zip(q, r)]
    npt.assert_allclose(K, np.diag(expected), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("gain", [0.1, 0.5, 2.0, 20.0])
def test_input_weight_for_gain_gives_the_ibvs_gain(gain):
    r = input_weight_for_gain(gain, T)
    npt.assert_allclose(_scalar_riccati_lqr_gain(1.0, r, T), gain, rtol=1e-12)
    npt.assert_allclose(lqr_gain(*task_space_model(T), np.eye(6), r * np.eye(6)),
                        gain * np.eye(6), rtol=1e-9)


def _scalar_kalman_gain(a, w, v):
    """x⁺ = a x + w, y = x + n: P = a² P − a² P² / (P + v) + w, i.e.
    P² + (v (1 − a²) − w) P − w v = 0, and the predictor's L = a P / (P + v)."""
    b = v * (1.0 - a * a) - w
    P = (-b + math.sqrt(b * b + 4.0 * w * v)) / 2.0
    return a * P / (P + v)


@pytest.mark.parametrize("a, w, v", [(1.0, 1e-6, 1e-4), (1.0, 1.0, 1.0), (0.9, 0.01, 0.5),
                                     (1.2, 0.3, 0.1)])
def test_kalman_gain_matches_the_scalar_closed_form(a, w, v):
    L = kalman_gain([[a]], [[1.0]], [[w]], [[v]])
    npt.assert_allclose(L, [[_scalar_kalman_gain(a, w, v)]], rtol=1e-9)


def test_kalman_gain_of_the_feature_filter_is_the_closed_form_per_feature():
    w = np.linspace(1e-8, 1e-6, 8)
    v = np.linspace(1e-6, 4e-6, 8)
    L = kalman_gain(np.eye(8), np.eye(8), np.diag(w), np.diag(v))
    npt.assert_allclose(L, np.diag([_scalar_kalman_gain(1.0, wi, vi)
                                    for wi, vi in zip(w, v)]), rtol=1e-8, atol=1e-14)


@pytest.mark.parametrize("Q, R, name", [
    ([[1.0, 0.5], [0.0, 1.0]], np.eye(2), "Q: must be symmetric"),
    (np.diag([1.0, -0.1]), np.eye(2), "Q: must be positive semi-definite"),
    (np.diag([1.0, 0.0]), np.eye(2), r"Q: \(A, Q\^½\) is not detectable"),
    (np.eye(2), np.diag([1.0, 0.0]), "R: must be positive definite"),
    (np.eye(2), [[1.0, 2.0], [2.0, 1.0]], "R: must be positive definite"),
    (np.eye(3), np.eye(2), r"Q: expected shape \(2, 2\)"),
    (np.eye(2), [[1.0, math.nan], [math.nan, 1.0]], "R: values must be finite"),
])
def test_bad_weights_are_refused_by_name(Q, R, name):
    with pytest.raises(ValueError, match="^" + name) as raised:
        lqr_gain(np.eye(2), T * np.eye(2), Q, R)
    assert "\n" not in str(raised.value)


@pytest.mark.parametrize("A, C, W, V, name", [
    (np.eye(2), np.eye(2), np.diag([1.0, 0.0]), np.eye(2),
     "process noise covariance W: must be positive definite"),
    (np.eye(2), np.eye(2), np.eye(2), -np.eye(2),
     "measurement noise covariance V: must be positive definite"),
    (np.eye(2), np.eye(2), np.eye(2), [[1.0, 0.1], [0.2, 1.0]],
     "measurement noise covariance V: must be symmetric"),
    (np.eye(2), [[1.0, 0.0]], np.eye(2), np.eye(1), r"\(A, C\): not detectable"),
    (np.eye(2), [[1.0, 0.0, 0.0]], np.eye(2), np.eye(1), r"C: expected finite values"),
])
def test_bad_noise_and_undetectable_pairs_are_refused_by_name(A, C, W, V, name):
    with pytest.raises(ValueError, match="^" + name) as raised:
        kalman_gain(A, C, W, V)
    assert "\n" not in str(raised.value)


def test_process_noise_covariance_adds_the_twist_noise_seen_through_L():
    L = _tutorial_L()
    sigma_w = np.full(8, 1e-4)
    sigma_v = np.array([0.01, 0.02, 0.03, 0.1, 0.2, 0.3])
    npt.assert_array_equal(process_noise_covariance(L, T, sigma_w), np.diag(sigma_w**2))
    expected = np.diag(sigma_w**2) + T**2 * L @ np.diag(sigma_v**2) @ L.T
    npt.assert_allclose(process_noise_covariance(L, T, sigma_w, sigma_v), expected,
                        rtol=1e-12)


def test_predicted_error_is_the_trapezoidal_step_of_34_3():
    rng = np.random.default_rng(0)
    L0, L1 = _tutorial_L(), _tutorial_L() + 0.01 * rng.standard_normal((8, 6))
    e0, v0 = rng.standard_normal(8) * 0.01, rng.standard_normal(6) * 0.1
    partial = e0 + 0.5 * T * L0 @ v0
    npt.assert_allclose(predicted_error(partial, v0, L1, T),
                        e0 + T * 0.5 * (L0 + L1) @ v0, rtol=1e-12)


def test_lqg_update_first_sample_is_the_lqr_on_the_measured_task_error():
    L = _tutorial_L()
    L_pinv = np.linalg.pinv(L)
    e = np.array([0.01, -0.02, 0.03, 0.0, -0.01, 0.02, 0.005, -0.004])
    K = 0.5 * np.eye(6)
    update = lqg_update(e, L, L_pinv, None, K, 0.1 * np.eye(8), T)
    npt.assert_allclose(update.camera_twist, -0.5 * L_pinv @ e, rtol=1e-12)
    npt.assert_array_equal(update.estimated_error, e)
    npt.assert_allclose(update.partial_prediction, e + 0.5 * T * L @ update.camera_twist)


def test_lqg_update_blends_prior_and_measurement_by_the_gain():
    L = _tutorial_L()
    L_pinv = np.linalg.pinv(L)
    e, prior = np.full(8, 0.02), np.full(8, 0.01)
    update = lqg_update(e, L, L_pinv, prior, np.eye(6), 0.25 * np.eye(8), T)
    npt.assert_allclose(update.estimated_error, np.full(8, 0.0125))
    npt.assert_allclose(update.camera_twist, -L_pinv @ np.full(8, 0.0125))


def test_warm_start_gain_averages_the_first_samples_down_to_the_steady_gain():
    steady = 0.01 * np.eye(3)
    npt.assert_allclose(warm_start_gain(steady, 0), np.eye(3))
    npt.assert_allclose(warm_start_gain(steady, 1), (0.01 + 0.99 / 2) * np.eye(3))
    npt.assert_allclose(warm_start_gain(steady, 1e9), steady, atol=1e-9)


def test_input_weight_for_gain_refuses_a_gain_beyond_one_per_period():
    with pytest.raises(ValueError, match=r"^gain: λ·period must be < 1"):
        input_weight_for_gain(25.0, T)
