"""Bad data gives a status and finite placeholders, never an exception; arrays of
the wrong shape are programming errors (ValueError)."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.estimation import (
    EstimationStatus,
    decompose_homography,
    estimate_essential,
    estimate_homography,
    estimate_pose_pnp,
    triangulate_stereo,
)
from drake_vs.scenes.arm import TARGET_POINTS_O
from test_estimation_geometry import box_points, look_at, project

RNG = np.random.default_rng(50)
X_CDO, X_CO = look_at(RNG), look_at(RNG)
S = project(X_CO, TARGET_POINTS_O)[0]
S_STAR = project(X_CDO, TARGET_POINTS_O)[0]
BOX = box_points(RNG, 8)
BOX_S, BOX_S_STAR = project(X_CO, BOX)[0], project(X_CDO, BOX)[0]
STEREO_X_LR = np.array([[1.0, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
LINE_O = np.column_stack([np.linspace(-0.1, 0.1, 5), np.zeros(5), np.zeros(5)])


def _finite(result):
    for value in result:
        if isinstance(value, np.ndarray):
            assert np.all(np.isfinite(value)), result
        elif isinstance(value, float):
            assert np.isfinite(value), result


def _with_nan(a):
    a = np.array(a, dtype=float)
    a[1, 0] = np.nan
    return a


CASES = {
    "pnp_three_points": (lambda: estimate_pose_pnp(TARGET_POINTS_O[:3], S[:3]),
                         EstimationStatus.TOO_FEW_POINTS),
    "pnp_collinear": (lambda: estimate_pose_pnp(LINE_O, project(X_CO, LINE_O)[0]),
                      EstimationStatus.DEGENERATE),
    "pnp_edge_on": (lambda: estimate_pose_pnp(
        TARGET_POINTS_O, np.column_stack([S[:, 0], 0.1 + 0.5 * S[:, 0]])),
        EstimationStatus.DEGENERATE),
    "pnp_nan": (lambda: estimate_pose_pnp(TARGET_POINTS_O, _with_nan(S)),
                EstimationStatus.NON_FINITE),
    "pnp_iterative_five": (lambda: estimate_pose_pnp(BOX[:5], BOX_S[:5],
                                                     method="iterative"),
                           EstimationStatus.TOO_FEW_POINTS),
    "homography_three_points": (lambda: estimate_homography(S[:3], S_STAR[:3]),
                                EstimationStatus.TOO_FEW_POINTS),
    "homography_collinear_triple": (lambda: estimate_homography(
        S, np.vstack([S_STAR[:3], [2 * S_STAR[1] - S_STAR[0]]])),
        EstimationStatus.DEGENERATE),
    "homography_all_collinear": (lambda: estimate_homography(
        np.column_stack([np.arange(6.0), np.arange(6.0)]) * 0.01,
        np.column_stack([np.arange(6.0), 2 * np.arange(6.0)]) * 0.01),
        EstimationStatus.DEGENERATE),
    "homography_nan": (lambda: estimate_homography(S, _with_nan(S_STAR)),
                       EstimationStatus.NON_FINITE),
    "decompose_singular": (lambda: decompose_homography(np.ones((3, 3)), s_star=S_STAR),
                           EstimationStatus.DEGENERATE),
    "decompose_nan": (lambda: decompose_homography(_with_nan(np.eye(3))),
                      EstimationStatus.NON_FINITE),
    "essential_four_points": (lambda: estimate_essential(BOX_S[:4], BOX_S_STAR[:4]),
                              EstimationStatus.TOO_FEW_POINTS),
    "essential_nan": (lambda: estimate_essential(_with_nan(BOX_S), BOX_S_STAR),
                      EstimationStatus.NON_FINITE),
    "stereo_nan": (lambda: triangulate_stereo(_with_nan(S), S - [0.1, 0.0], STEREO_X_LR),
                   EstimationStatus.NON_FINITE),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_data_gives_a_status(name):
    call, expected = CASES[name]
    result = call()
    assert result.status == expected
    _finite(result)


def test_placeholders_are_identity_and_zeros():
    result = estimate_pose_pnp(TARGET_POINTS_O[:3], S[:3])
    npt.assert_array_equal(result.X_CO, np.eye(4))
    assert result.rms == 0.0 and result.method == ""
    npt.assert_array_equal(estimate_homography(S[:3], S_STAR[:3]).H, np.eye(3))
    result = decompose_homography(np.zeros((3, 3)), s_star=S_STAR)
    npt.assert_array_equal(result.R_CdC, np.eye(3))
    npt.assert_array_equal(result.rho_Z, np.ones(4))
    assert result.candidates == ()


@pytest.mark.parametrize("call", [
    lambda: estimate_pose_pnp(TARGET_POINTS_O, S[:3]),
    lambda: estimate_pose_pnp(TARGET_POINTS_O[:, :2], S),
    lambda: estimate_pose_pnp(TARGET_POINTS_O, S, method="p3p"),
    lambda: estimate_homography(S.ravel(), S_STAR.ravel()),
    lambda: estimate_homography(S, S_STAR[:3]),
    lambda: decompose_homography(np.eye(4)),
    lambda: decompose_homography(np.eye(3), n_star_hint=[0.0, 1.0]),
    lambda: estimate_essential(BOX_S, BOX_S_STAR[:, :1]),
    lambda: triangulate_stereo(S, S, np.eye(3)),
])
def test_wrong_shapes_raise(call):
    with pytest.raises(ValueError):
        call()
