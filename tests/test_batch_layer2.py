"""The layer-2 functions the batched engine calls on a leading batch axis: each
batch entry equals the unbatched call on it (the engine's statuses are then the
single loop's), and the fast inverse gives the SVD's statuses."""

import numpy as np
import pytest

from drake_vs.batch.engine import exact_inverse
from drake_vs.batch.fast_inverse import FAST_CONDITION, fast_inverse
from drake_vs.control.diagnostics import servo_diagnostics
from drake_vs.control.law import DEFAULT_RCOND, adaptive_gain_value, pseudo_inverse
from drake_vs.control.servo import servo_step
from drake_vs.control.status import ServoStatus


def _matrices(rng, count=40, k=8):
    """Random k×6 matrices with the cases the law meets: well and badly
    conditioned, rank lost, zero (L̂ not formed), not finite."""
    L = rng.normal(size=(count, k, 6))
    for i, cond in zip(range(5), (1e2, 1e4, 5e5, 2e6, 1e9)):
        U, _, Vt = np.linalg.svd(L[i], full_matrices=False)
        L[i] = U @ np.diag(np.geomspace(1.0, 1.0 / cond, min(k, 6))) @ Vt
    L[5, :, 5] = L[5, :, 4]
    L[6] = 0.0
    L[7, 2, 3] = np.nan
    return L


def test_batched_pseudo_inverse_has_the_unbatched_bits():
    L = _matrices(np.random.default_rng(1))
    L_pinv, rank, sv = pseudo_inverse(L)
    for i, matrix in enumerate(L):
        if not np.isfinite(matrix).all():
            assert not L_pinv[i].any() and rank[i] == 0
            continue
        expected, expected_rank, expected_sv = pseudo_inverse(matrix)
        assert np.array_equal(L_pinv[i], expected)
        assert rank[i] == expected_rank
        assert np.array_equal(sv[i], expected_sv)


def test_batched_servo_step_decides_as_the_single_step():
    rng = np.random.default_rng(2)
    N, k = 60, 8
    s, s_star = rng.normal(size=(N, k)), rng.normal(size=k)
    L_pinv = rng.normal(size=(N, 6, k))
    visible = np.ones((N, 4))
    cond = rng.uniform(1.0, 10.0, N)
    gain = rng.uniform(0.1, 2.0, N)
    s[0, 3] = np.nan                                 # Not finite: lost.
    visible[1, 2] = 0.0                              # Not visible: lost.
    visible[2, 0] = np.nan                           # NaN visibility: lost.
    cond[3], cond[4] = 2e6, np.inf                   # Singular.
    s[5] = s_star + 1e-9                             # Converged.
    L_pinv[6, 0, 0] = 1e300                          # A twist not finite.
    s[6] = 1e10
    command = servo_step(s, s_star, L_pinv, gain, visible=visible, condition_number=cond,
                         convergence_threshold=1e-6)
    for i in range(N):
        with np.errstate(over="ignore", invalid="ignore"):
            single = servo_step(s[i], s_star, L_pinv[i], gain[i], visible=visible[i],
                                condition_number=cond[i], convergence_threshold=1e-6)
        assert command.status[i] == single.status, i
        np.testing.assert_array_equal(command.camera_twist[i], single.camera_twist)
        np.testing.assert_array_equal(command.error[i], single.error)
    assert set(command.status[:7]) == {ServoStatus.FEATURES_LOST, ServoStatus.SINGULAR,
                                        ServoStatus.CONVERGED}


def test_adaptive_gain_with_numbers_per_entry_is_each_entrys_gain():
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.uniform(0.0, 2.0, 20), [0.0, np.inf]])
    gains = [(4.0, 0.4, 30.0), (0.5, 0.5, 0.0), (2.0, 1.0, 5.0)]
    numbers = np.array([gains[i % 3] for i in range(len(x))])
    batched = adaptive_gain_value(x, *numbers.T)
    for value, xi, (g0, ginf, slope) in zip(batched, x, numbers):
        np.testing.assert_allclose(value, adaptive_gain_value(float(xi), g0, ginf, slope),
                                   rtol=1e-15)
    assert np.all(batched[1::3] == 0.5)  # A constant λ exactly.


def test_batched_diagnostics_are_each_samples():
    rng = np.random.default_rng(4)
    L = _matrices(rng)
    L_pinv = pseudo_inverse(L)[0]
    L_e = L + 1e-3 * rng.normal(size=L.shape)
    L_e[8] = np.nan
    for true in (None, L_e):
        batched = servo_diagnostics(L, L_pinv, true)
        for i in range(len(L)):
            single = servo_diagnostics(L[i], L_pinv[i], None if true is None else true[i])
            for name, value in single._asdict().items():
                np.testing.assert_allclose(getattr(batched, name)[i], value, rtol=1e-9,
                                           atol=1e-12, err_msg=f"{name} of {i}")


@pytest.mark.parametrize("k", [4, 6, 8, 12])
def test_fast_inverse_gives_the_svds_statuses(k):
    rng = np.random.default_rng(5 + k)
    L = _matrices(rng, k=k)
    fast, exact = fast_inverse(L), exact_inverse(L)
    singular = ~(fast.cond <= 1.0 / DEFAULT_RCOND)
    assert np.array_equal(singular, ~(exact.cond <= 1.0 / DEFAULT_RCOND))
    # Where it is not the SVD's, cond is a bound that proves the status.
    assert np.all((fast.cond >= exact.cond * (1 - 1e-9)) | (fast.cond == exact.cond))
    np.testing.assert_allclose(fast.cond_value, exact.cond, rtol=1e-8)
    np.testing.assert_allclose(fast.sv_min, exact.sv_min, rtol=1e-8, atol=1e-300)
    # L̂⁺ to the rounding of the normal equations: ε cond² ≤ 1e-10 relative.
    well = exact.cond < FAST_CONDITION
    scale = np.abs(exact.L_pinv).max(axis=(-2, -1))[:, None, None]
    np.testing.assert_allclose(fast.L_pinv[well] / scale[well],
                               exact.L_pinv[well] / scale[well], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(fast.L_pinv[~well], exact.L_pinv[~well])
    # Without the values, cond(L̂) and σ_min are NaN only where not computed.
    quick = fast_inverse(L, values=False)
    assert np.array_equal(quick.cond, fast.cond)
    skipped = np.isnan(quick.cond_value)
    assert np.all(quick.cond[skipped] < FAST_CONDITION)
    assert np.array_equal(quick.cond_value[~skipped], exact.cond[~skipped])
    assert skipped.any() == (k >= 6)
