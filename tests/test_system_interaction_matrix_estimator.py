"""Layer-3 tests of the InteractionMatrixEstimator system on its own: inputs fixed,
outputs evaluated.

Expected values are computed here independently (the eq. 34.12 rows written out,
numpy's pinv and SVD), never copied from the code under test.
"""

import math

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.systems import InteractionMatrixEstimator
from fixtures_geometry import eval_output
from fixtures_reference_math import L_points


S_STAR = np.array([-0.13, -0.13, 0.13, -0.13, 0.13, 0.13, -0.13, 0.13])
Z_STAR = np.array([0.75, 0.75, 0.75, 0.75])
S_CUR = np.array([0.05, -0.2, 0.21, -0.08, 0.12, 0.09, -0.04, 0.02])
Z_CUR = np.array([1.0, 1.1, 0.95, 0.9])


def _estimator_context(estimator, s, Z):
    context = estimator.CreateDefaultContext()
    estimator.GetInputPort("features").FixValue(context, np.asarray(s, float))
    estimator.GetInputPort("depths").FixValue(context, np.asarray(Z, float))
    return context


def _expected_L(mode):
    if mode == "current":
        return L_points(S_CUR, Z_CUR)
    if mode == "desired":
        return L_points(S_STAR, Z_STAR)
    return 0.5 * (L_points(S_CUR, Z_CUR) + L_points(S_STAR, Z_STAR))


def test_estimator_ports():
    estimator = InteractionMatrixEstimator(
        mode="current", desired_features=S_STAR, desired_depths=Z_STAR)
    assert estimator.GetInputPort("features").size() == 8
    assert estimator.GetInputPort("depths").size() == 4
    assert estimator.GetOutputPort("interaction_matrix").size() == 48
    assert estimator.GetOutputPort("interaction_matrix_pinv").size() == 48
    assert estimator.GetOutputPort("condition_number").size() == 1
    assert estimator.GetOutputPort("rank").size() == 1


@pytest.mark.parametrize("mode", ["current", "desired", "mean"])
def test_estimator_modes(mode):
    estimator = InteractionMatrixEstimator(
        mode=mode, desired_features=S_STAR, desired_depths=Z_STAR)
    context = _estimator_context(estimator, S_CUR, Z_CUR)
    L_expected = _expected_L(mode)
    L = eval_output(estimator, context, "interaction_matrix").reshape(8, 6)
    npt.assert_allclose(L, L_expected, rtol=1e-14, atol=1e-14)
    L_pinv = eval_output(estimator, context, "interaction_matrix_pinv").reshape(6, 8)
    npt.assert_allclose(L_pinv, np.linalg.pinv(L_expected), rtol=1e-9, atol=1e-11)
    sv = np.linalg.svd(L_expected, compute_uv=False)
    npt.assert_allclose(eval_output(estimator, context, "condition_number")[0],
                        sv.max() / sv.min(), rtol=1e-10)
    npt.assert_array_equal(eval_output(estimator, context, "rank"), [6.0])


def test_estimator_modes_differ():
    # Otherwise the parametrised test above could not tell the modes apart.
    Ls = [_expected_L(m) for m in ("current", "desired", "mean")]
    assert min(np.abs(Ls[0] - Ls[1]).max(), np.abs(Ls[1] - Ls[2]).max(),
               np.abs(Ls[0] - Ls[2]).max()) > 1e-2


def test_estimator_desired_mode_ignores_inputs():
    estimator = InteractionMatrixEstimator(
        mode="desired", desired_features=S_STAR, desired_depths=Z_STAR)
    context = _estimator_context(estimator, S_CUR * 3, Z_CUR * 2)
    npt.assert_allclose(eval_output(estimator, context, "interaction_matrix").reshape(8, 6),
                        L_points(S_STAR, Z_STAR), rtol=1e-14, atol=1e-14)


def test_estimator_one_point():
    s_star, Z_star = np.array([0.1, -0.2]), np.array([0.8])
    estimator = InteractionMatrixEstimator(
        mode="current", desired_features=s_star, desired_depths=Z_star)
    context = _estimator_context(estimator, [0.3, 0.05], [1.5])
    L = L_points([0.3, 0.05], [1.5])
    npt.assert_allclose(eval_output(estimator, context, "interaction_matrix").reshape(2, 6), L,
                        rtol=0, atol=1e-15)
    npt.assert_allclose(eval_output(estimator, context, "interaction_matrix_pinv").reshape(6, 2),
                        np.linalg.pinv(L), rtol=1e-10, atol=1e-12)
    sv = np.linalg.svd(L, compute_uv=False)
    npt.assert_allclose(eval_output(estimator, context, "condition_number")[0],
                        sv[0] / sv[1], rtol=1e-10)


def test_estimator_rank_deficient():
    # Four copies of one point: L̂ has rank 2, so σ_min = 0 and cond = inf; the
    # pseudo-inverse drops the zero singular values.
    s = np.tile([0.1, -0.05], 4)
    Z = np.full(4, 0.9)
    estimator = InteractionMatrixEstimator(
        mode="current", desired_features=S_STAR, desired_depths=Z_STAR)
    context = _estimator_context(estimator, s, Z)
    L = L_points(s, Z)
    assert np.linalg.matrix_rank(L) == 2
    assert eval_output(estimator, context, "condition_number")[0] == math.inf
    npt.assert_array_equal(eval_output(estimator, context, "rank"), [2.0])
    npt.assert_allclose(eval_output(estimator, context, "interaction_matrix_pinv").reshape(6, 8),
                        np.linalg.pinv(L, rcond=1e-6), rtol=1e-9, atol=1e-11)


@pytest.mark.parametrize("mode", ["current", "mean"])
@pytest.mark.parametrize("Z, s", [
    ([1.0, 0.0, 0.9, 1.0], S_CUR),
    ([1.0, 1.0, -0.5, 1.0], S_CUR),
    ([1.0, np.nan, 0.9, 1.0], S_CUR),
    (Z_CUR, np.where(np.arange(8) == 3, np.nan, S_CUR)),
    (Z_CUR, np.where(np.arange(8) == 0, np.inf, S_CUR)),
])
def test_estimator_degenerate_inputs(mode, Z, s):
    estimator = InteractionMatrixEstimator(
        mode=mode, desired_features=S_STAR, desired_depths=Z_STAR)
    context = _estimator_context(estimator, s, Z)
    assert eval_output(estimator, context, "condition_number")[0] == math.inf
    for name in ("interaction_matrix", "interaction_matrix_pinv"):
        value = eval_output(estimator, context, name)
        assert np.all(np.isfinite(value))
        npt.assert_array_equal(value, np.zeros(48))


def test_estimator_unknown_mode():
    with pytest.raises(ValueError, match="mode"):
        InteractionMatrixEstimator(
            mode="median", desired_features=S_STAR, desired_depths=Z_STAR)


@pytest.mark.parametrize("s_star, Z_star", [
    (S_STAR, Z_STAR[:3]), (S_STAR[:6], Z_STAR), (S_STAR[:7], Z_STAR[:3])])
def test_estimator_mismatched_desired_sizes(s_star, Z_star):
    with pytest.raises(ValueError):
        InteractionMatrixEstimator(mode="current", desired_features=s_star,
                                   desired_depths=Z_star)


@pytest.mark.parametrize("mode, feedthrough", [
    ("current", True), ("mean", True), ("desired", False)])
def test_estimator_feedthrough(mode, feedthrough):
    # desired: L(s*, Z*) is a constant of the system, not a function of its inputs.
    estimator = InteractionMatrixEstimator(
        mode=mode, desired_features=S_STAR, desired_depths=Z_STAR)
    for i in range(estimator.num_input_ports()):
        for o in range(estimator.num_output_ports()):
            assert estimator.HasDirectFeedthrough(i, o) == feedthrough


def test_estimator_desired_mode_same_in_every_context():
    estimator = InteractionMatrixEstimator(
        mode="desired", desired_features=S_STAR, desired_depths=Z_STAR)
    first = [eval_output(estimator, _estimator_context(estimator, S_CUR, Z_CUR), name).copy()
             for name in ("interaction_matrix_pinv", "condition_number", "rank")]
    other = _estimator_context(estimator, [np.nan] * 8, [-1.0] * 4)
    for name, value in zip(("interaction_matrix_pinv", "condition_number", "rank"), first):
        npt.assert_array_equal(eval_output(estimator, other, name), value)
    npt.assert_array_equal(first[2], [6.0])


def test_estimator_unknown_mode_names_the_argument():
    with pytest.raises(ValueError, match=r"^mode: unknown 'median'"):
        InteractionMatrixEstimator(
            mode="median", desired_features=S_STAR, desired_depths=Z_STAR)
