"""ServoDiagnostics (and drake_vs.control.diagnostics under it): the singular values
of L̂, the motion perceptibility w = √det(L̂ᵀL̂) (34.5.1, [47]) and the positivity
margins of (34.13), (34.14), against numpy (svd, det, eigvalsh) and closed forms;
never a NaN on an output."""

import math

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.control.diagnostics import (
    motion_perceptibility,
    padded_singular_values,
    servo_diagnostics,
)
from drake_vs.features.points import project_points
from drake_vs.systems.servo_diagnostics import ServoDiagnostics
from fixtures_geometry import SQUARE, X_CO_INITIAL, X_CdO
from fixtures_reference_math import L_points

OUTPUTS = {"singular_values": 6, "perceptibility": 1, "stability_margins": 2,
           "margins_valid": 1}


def _evaluate(L_hat, L_hat_pinv=None, L_e=None):
    """The four outputs of a ServoDiagnostics for k = rows of L̂."""
    L_hat = np.asarray(L_hat, dtype=float)
    k = L_hat.shape[0]
    if L_hat_pinv is None:
        L_hat_pinv = np.linalg.pinv(L_hat) if np.all(np.isfinite(L_hat)) \
            else np.zeros((6, k))
    system = ServoDiagnostics(num_features=k)
    context = system.CreateDefaultContext()
    system.GetInputPort("interaction_matrix").FixValue(context, L_hat.ravel())
    system.GetInputPort("interaction_matrix_pinv").FixValue(
        context, np.asarray(L_hat_pinv, dtype=float).ravel())
    if L_e is not None:
        system.GetInputPort("true_interaction_matrix").FixValue(
            context, np.asarray(L_e, dtype=float).ravel())
    out = {name: system.GetOutputPort(name).Eval(context).copy() for name in OUTPUTS}
    for name, value in out.items():
        assert np.all(np.isfinite(value)), name
    return out


def _numpy_margins(L_hat_pinv, L_e):
    def lambda_min(M):
        return np.linalg.eigvalsh((M + M.T) / 2).min()
    return lambda_min(L_hat_pinv @ L_e), lambda_min(L_e @ L_hat_pinv)


def test_ports():
    system = ServoDiagnostics(num_features=8)
    for name in ("interaction_matrix", "interaction_matrix_pinv",
                 "true_interaction_matrix"):
        assert system.GetInputPort(name).size() == 48
    for name, size in OUTPUTS.items():
        assert system.GetOutputPort(name).size() == size
    with pytest.raises(ValueError, match="num_features"):
        ServoDiagnostics(num_features=0)


@pytest.mark.parametrize("k", [6, 8, 12])
def test_singular_values_and_perceptibility_against_numpy(k):
    L = np.random.default_rng(k).normal(size=(k, 6))
    out = _evaluate(L)
    npt.assert_allclose(out["singular_values"], np.linalg.svd(L, compute_uv=False),
                        rtol=1e-13)
    assert out["perceptibility"][0] == pytest.approx(
        math.sqrt(np.linalg.det(L.T @ L)), rel=1e-12)
    assert out["margins_valid"][0] == 0.0  # no L_e connected
    npt.assert_array_equal(out["stability_margins"], [0.0, 0.0])


def test_fewer_than_six_features_pad_with_zeros_and_perceive_nothing():
    L = np.random.default_rng(4).normal(size=(4, 6))
    out = _evaluate(L)
    npt.assert_allclose(out["singular_values"][:4], np.linalg.svd(L, compute_uv=False),
                        rtol=1e-13)
    npt.assert_array_equal(out["singular_values"][4:], [0.0, 0.0])
    assert out["perceptibility"][0] == 0.0
    assert np.linalg.det(L.T @ L) == pytest.approx(0.0, abs=1e-10)


def test_rank_deficient_interaction_matrix_has_zero_perceptibility():
    rng = np.random.default_rng(5)
    L = rng.normal(size=(8, 5)) @ rng.normal(size=(5, 6))  # rank 5
    sv = np.linalg.svd(L, compute_uv=False)
    assert 0.0 < np.prod(sv) < 1e-12  # rounding, not motion the image sees
    out = _evaluate(L)
    assert out["perceptibility"][0] == 0.0
    npt.assert_allclose(out["singular_values"], sv, rtol=1e-12, atol=1e-14)


def test_perceptibility_of_the_tutorial_points():
    """L of the four points (34.12) at the tutorial start: w = √det(LᵀL)."""
    s, Z = project_points(X_CO_INITIAL, SQUARE)
    L = L_points(s, Z)
    out = _evaluate(L)
    assert out["perceptibility"][0] == pytest.approx(
        math.sqrt(np.linalg.det(L.T @ L)), rel=1e-10)


def test_exact_interaction_matrix_of_six_features_has_margins_one():
    """L̂ = L_e full rank 6×6: L̂⁺L_e = L_e L̂⁺ = I, both margins 1."""
    L = np.random.default_rng(6).normal(size=(6, 6))
    out = _evaluate(L, L_e=L)
    npt.assert_allclose(out["stability_margins"], [1.0, 1.0], atol=1e-12)
    assert out["margins_valid"][0] == 1.0


def test_eight_features_the_global_condition_cannot_hold():
    """k = 8, L̂ = L_e (the tutorial's current L): L̂⁺L_e = I₆, margin 1 for
    (34.14); L_e L̂⁺ is the projector onto the range of L_e, eigenvalues
    {0 (twice), 1 (six times)}, so the (34.13) margin is 0: never > 0 for k > 6."""
    s, Z = project_points(X_CO_INITIAL, SQUARE)
    L = L_points(s, Z)
    projector = L @ np.linalg.pinv(L)
    npt.assert_allclose(np.linalg.eigvalsh((projector + projector.T) / 2),
                        [0, 0, 1, 1, 1, 1, 1, 1], atol=1e-12)
    out = _evaluate(L, L_e=L)
    npt.assert_allclose(out["stability_margins"], [1.0, 0.0], atol=1e-12)


def test_margins_of_an_approximate_interaction_matrix_against_numpy():
    """L̂ = L(s*, Z*) (34.2.2, desired) while the camera is at the start: L_e there.
    That far from s* the local margin is negative (−0.43): (34.14) is a condition
    near e = 0 only. The global one is ≤ 0, as for any k > 6 (ker L̂⁺ ≠ {0})."""
    s_star, Z_star = project_points(X_CdO, SQUARE)
    s, Z = project_points(X_CO_INITIAL, SQUARE)
    L_hat, L_e = L_points(s_star, Z_star), L_points(s, Z)
    L_hat_pinv = np.linalg.pinv(L_hat)
    out = _evaluate(L_hat, L_hat_pinv, L_e)
    local, global_ = _numpy_margins(L_hat_pinv, L_e)
    npt.assert_allclose(out["stability_margins"], [local, global_], rtol=1e-12,
                        atol=1e-14)
    assert local < 0.0 and global_ <= 1e-12


def test_non_finite_inputs_give_zeros_never_nan():
    L = np.random.default_rng(7).normal(size=(8, 6))
    bad = L.copy()
    bad[3, 2] = math.nan
    out = _evaluate(bad, np.zeros((6, 8)), L_e=L)
    npt.assert_array_equal(out["singular_values"], np.zeros(6))
    assert out["perceptibility"][0] == 0.0
    # L̂⁺ is finite (zeros, as InteractionMatrixEstimator gives it): margins 0, valid.
    npt.assert_array_equal(out["stability_margins"], [0.0, 0.0])
    for L_e, L_pinv in ((L * math.inf, np.linalg.pinv(L)), (L, np.full((6, 8), math.nan))):
        out = _evaluate(L, L_pinv, L_e=L_e)
        assert out["margins_valid"][0] == 0.0
        npt.assert_array_equal(out["stability_margins"], [0.0, 0.0])
        assert out["perceptibility"][0] > 0.0


def test_layer_two_functions():
    sv = np.array([3.0, 2.0, 0.5])
    npt.assert_array_equal(padded_singular_values(sv), [3.0, 2.0, 0.5, 0, 0, 0])
    npt.assert_array_equal(padded_singular_values(np.ones((2, 3)))[1], [1, 1, 1, 0, 0, 0])
    six = np.array([3.0, 2.0, 1.5, 1.0, 0.5, 0.25])
    assert motion_perceptibility(six, 6) == pytest.approx(np.prod(six), rel=1e-15)
    assert motion_perceptibility(six, 5) == 0.0 and motion_perceptibility(sv, 3) == 0.0
    npt.assert_array_equal(motion_perceptibility(np.stack([six, six]), [6, 5]),
                           [np.prod(six), 0.0])
    sample = servo_diagnostics(np.eye(6), np.eye(6))
    assert sample.perceptibility == 1.0 and sample.margins_valid == 0.0
