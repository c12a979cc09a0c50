"""Tests of drake_vs.interaction.numerical: L̂ = B A⁺ (34.18), L̂⁺ = A B⁺ (34.19)
and the Broyden update (34.2.9), against independent truth.

The truth is the analytic point interaction matrix L (34.12) at the ViSP tutorial's
start pose, and the feature changes Δs are exact projections after the camera moved
by exp(Δv) (X_WC ← X_WC · exp(Δv), as FreeFlyingCamera moves it, so the target is
seen at exp(Δv)⁻¹ · ᶜX_o). Joint space: a random linear map J recovered from
linear data.
"""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.interaction.numerical import (batch_interaction, batch_interaction_pinv,
                                            broyden_update, central_differences,
                                            probe_twists)
from drake_vs.spatial import inverse_pose, se3_exp
from fixtures_geometry import SQUARE, X_CO_INITIAL

S0, Z0 = project_points(X_CO_INITIAL, SQUARE)
L_TRUE = point_interaction_matrix(S0, Z0)
L_PINV_TRUE = np.linalg.pinv(L_TRUE)


def _features_after(motion):
    """s after the camera moved by exp(motion) from the probing pose."""
    return project_points(inverse_pose(se3_exp(motion, 1.0)) @ X_CO_INITIAL, SQUARE)[0]


def _probe_data(delta, pattern, **kwargs):
    A = probe_twists(kwargs.pop("num_probes", 6), delta, pattern, **kwargs)
    B = np.stack([_features_after(a) - S0 for a in A.T], axis=1)
    return A, B


def _relative(M, truth):
    return np.linalg.norm(M - truth) / np.linalg.norm(truth)


def _slope(deltas, errors):
    return np.polyfit(np.log10(deltas), np.log10(errors), 1)[0]


def test_probe_twists_symmetric_axes():
    A = probe_twists(6, 1e-3, "symmetric")
    assert A.shape == (6, 12)
    npt.assert_array_equal(A[:, 0::2], 1e-3 * np.eye(6))
    npt.assert_array_equal(A[:, 1::2], -1e-3 * np.eye(6))
    npt.assert_array_equal(probe_twists(6, 1e-3, "one_sided"), 1e-3 * np.eye(6))


def test_probe_twists_directions_normalised_and_extra_directions():
    directions = np.vstack([np.eye(6) * 3.0, np.ones((2, 6))])
    A = probe_twists(None, 0.01, "one_sided", directions=directions)
    npt.assert_allclose(np.linalg.norm(A, axis=0), 0.01, rtol=1e-15)
    extra = probe_twists(9, 0.01, "symmetric")
    assert extra.shape == (6, 18) and np.linalg.matrix_rank(extra) == 6
    npt.assert_array_equal(extra, probe_twists(9, 0.01, "symmetric"))  # Fixed seed.
    assert probe_twists(4, 0.1, "one_sided", dimension=4).shape == (4, 4)


@pytest.mark.parametrize("kwargs, name", [
    ({"num_probes": 5, "amplitude": 1e-3}, "num_probes"),
    ({"num_probes": 6, "amplitude": 0.0}, "amplitude"),
    ({"num_probes": 6, "amplitude": np.nan}, "amplitude"),
    ({"num_probes": 6, "amplitude": np.inf}, "amplitude"),
    ({"num_probes": 6, "amplitude": 1e-3, "pattern": "both"}, "pattern"),
    ({"num_probes": None, "amplitude": 1e-3, "directions": np.eye(6)[:5]}, "directions"),
    ({"num_probes": None, "amplitude": 1e-3,
      "directions": np.vstack([np.eye(6)[:5], np.eye(6)[:2]])}, "directions"),
    ({"num_probes": None, "amplitude": 1e-3,
      "directions": np.vstack([np.eye(6), np.zeros(6)])}, "directions"),
    ({"num_probes": None, "amplitude": 1e-3,
      "directions": np.full((6, 6), np.nan)}, "directions"),
    ({"num_probes": 7, "amplitude": 1e-3, "directions": np.eye(6)}, "num_probes"),
])
def test_probe_twists_refusals_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}") as error:
        probe_twists(**kwargs)
    assert "\n" not in str(error.value)


def test_batch_symmetric_equals_analytic_L_at_1e_3():
    A, B = _probe_data(1e-3, "symmetric")
    assert _relative(batch_interaction(A, B), L_TRUE) <= 1e-5
    L_pinv = batch_interaction_pinv(A, B)  # rank min(8, 6) = 6
    assert L_pinv.shape == (6, 8)
    assert _relative(L_pinv, L_PINV_TRUE) <= 1e-5


def test_batch_symmetric_uses_central_differences():
    A, B = _probe_data(1e-2, "symmetric")
    A_c, B_c = central_differences(A, B)
    npt.assert_allclose(A_c, 1e-2 * np.eye(6), rtol=0, atol=0)
    npt.assert_allclose(batch_interaction(A, B), B_c / 1e-2, rtol=1e-12, atol=1e-12)
    npt.assert_allclose(batch_interaction_pinv(A, B),
                        batch_interaction_pinv(A_c, B_c), rtol=1e-12, atol=1e-12)
    # The same columns used one-sided: the 12 columns of B have rank 8, and the
    # plain B⁺ (rank 8) inverts the second-order terms.
    raw = batch_interaction_pinv(A, B, rank=8, pattern="one_sided")
    assert _relative(raw, L_PINV_TRUE) > 1.0
    assert _relative(batch_interaction_pinv(A, B), L_PINV_TRUE) < 1e-3


def test_error_orders_one_sided_delta_symmetric_delta_squared():
    deltas = np.array([1e-1, 1e-2, 1e-3, 1e-4])
    errors = {(pattern, which): [] for pattern in ("one_sided", "symmetric")
              for which in ("L", "L_pinv")}
    for delta in deltas:
        for pattern in ("one_sided", "symmetric"):
            A, B = _probe_data(delta, pattern)
            errors[pattern, "L"].append(_relative(batch_interaction(A, B), L_TRUE))
            errors[pattern, "L_pinv"].append(
                _relative(batch_interaction_pinv(A, B), L_PINV_TRUE))
    for which in ("L", "L_pinv"):
        assert 0.9 < _slope(deltas, errors["one_sided", which]) < 1.1
        assert 1.9 < _slope(deltas, errors["symmetric", which]) < 2.1


def test_pinv_rank_argument():
    A, B = _probe_data(1e-3, "symmetric")
    assert np.linalg.matrix_rank(batch_interaction_pinv(A, B, rank=3)) == 3
    for bad in (0, 7, 2.5):
        with pytest.raises(ValueError, match="^rank"):
            batch_interaction_pinv(A, B, rank=bad)


def test_batch_refusals_name_the_argument():
    A, B = _probe_data(1e-3, "one_sided")
    with pytest.raises(ValueError, match="^B"):
        batch_interaction(A, B[:, :5])
    with pytest.raises(ValueError, match="^B"):
        batch_interaction(A, np.where(B == B[0, 0], np.nan, B))
    with pytest.raises(ValueError, match="^A"):
        batch_interaction(A, B, pattern="symmetric")  # Not ± pairs.
    with pytest.raises(ValueError, match="^pattern"):
        batch_interaction_pinv(A, B, pattern="central")


def test_broyden_converges_toward_L_on_random_small_motions():
    rng = np.random.default_rng(3)
    L_hat = L_TRUE + 0.3 * rng.normal(size=L_TRUE.shape)  # A rough start.
    errors = [_relative(L_hat, L_TRUE)]
    for _ in range(200):
        delta_v = 1e-4 * rng.normal(size=6)
        L_hat, updated = broyden_update(L_hat, _features_after(delta_v) - S0, delta_v)
        assert updated
        errors.append(_relative(L_hat, L_TRUE))
    # Down to the O(‖Δv‖) bias of one-sided changes (~1e-4 here), then level.
    checkpoints = [errors[i] for i in (0, 10, 25, 50, 100)]
    assert all(later < earlier for earlier, later in zip(checkpoints, checkpoints[1:]))
    assert max(errors[100:]) < 1e-3 * errors[0]


def test_broyden_secant_condition_and_partial_step():
    rng = np.random.default_rng(4)
    L_hat = rng.normal(size=(8, 6))
    delta_v = 1e-3 * rng.normal(size=6)
    delta_s = _features_after(delta_v) - S0
    L_new, updated = broyden_update(L_hat, delta_s, delta_v, alpha=1.0)
    assert updated
    npt.assert_allclose(L_new @ delta_v, delta_s, rtol=0, atol=1e-15)
    # Unchanged on the directions orthogonal to Δv.
    orthogonal = np.linalg.svd(delta_v[None, :])[2][1:]
    npt.assert_allclose(L_new @ orthogonal.T, L_hat @ orthogonal.T, atol=1e-13)
    L_half, _ = broyden_update(L_hat, delta_s, delta_v, alpha=0.5)
    npt.assert_allclose(L_half, 0.5 * (L_hat + L_new), atol=1e-12)


def test_broyden_skip_rules():
    L_hat = L_TRUE.copy()
    delta_s = np.full(8, 1e-3)
    for delta_v, min_motion in ((np.zeros(6), 0.0), (np.full(6, 1e-6), 1e-5),
                                (np.full(6, np.nan), 0.0)):
        L_new, updated = broyden_update(L_hat, delta_s, delta_v, min_motion=min_motion)
        assert not updated
        npt.assert_array_equal(L_new, L_hat)
    L_new, updated = broyden_update(L_hat, np.full(8, np.inf), np.ones(6))
    assert not updated and np.isfinite(L_new).all()


@pytest.mark.parametrize("kwargs, name", [
    ({"alpha": 0.0}, "alpha"), ({"alpha": 1.5}, "alpha"), ({"alpha": np.nan}, "alpha"),
    ({"min_motion": -1e-3}, "min_motion"),
    ({"delta_v": np.ones(5)}, "delta_s, delta_v"),
])
def test_broyden_refusals_name_the_argument(kwargs, name):
    arguments = {"L_hat": L_TRUE, "delta_s": np.zeros(8), "delta_v": np.ones(6), **kwargs}
    with pytest.raises(ValueError, match=f"^{name}"):
        broyden_update(**arguments)


@pytest.mark.parametrize("num_joints", [4, 7])
def test_joint_space_linear_map_recovered_exactly(num_joints):
    rng = np.random.default_rng(num_joints)
    J = rng.normal(size=(8, num_joints))
    for pattern in ("symmetric", "one_sided"):
        A = probe_twists(num_joints + 2, 0.05, pattern, dimension=num_joints)
        B = J @ A
        npt.assert_allclose(batch_interaction(A, B), J, rtol=1e-12, atol=1e-12)
        npt.assert_allclose(batch_interaction_pinv(A, B), np.linalg.pinv(J),
                            rtol=1e-10, atol=1e-10)
    # Broyden with α = 1 fixes L̂ on each motion and leaves it on the orthogonal
    # ones: n orthogonal motions recover J exactly, random ones converge.
    J_hat = np.zeros_like(J)
    for delta_q in 0.1 * np.eye(num_joints):
        J_hat, _ = broyden_update(J_hat, J @ delta_q, delta_q)
    npt.assert_allclose(J_hat, J, rtol=1e-13, atol=1e-13)
    J_hat = np.zeros_like(J)
    for _ in range(400):
        delta_q = rng.normal(size=num_joints)
        J_hat, _ = broyden_update(J_hat, J @ delta_q, delta_q)
    npt.assert_allclose(J_hat, J, atol=1e-8)
