"""Tests of drake_vs.estimation.pnp on exact synthetic images: the recovered X_CO
is the pose the images were made from."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.estimation import EstimationStatus, estimate_pose_pnp
from drake_vs.scenes.arm import TARGET_POINTS_O
from test_estimation_geometry import (
    box_points,
    look_at,
    planar_points,
    project,
    rotation_error_deg,
)

SETS = {
    "square": lambda rng: TARGET_POINTS_O,
    "planar8": lambda rng: planar_points(rng, 8)[0],
    "box8": lambda rng: box_points(rng, 8),
}


@pytest.mark.parametrize("name", sorted(SETS))
def test_exact_points_recover_the_pose(name):
    rng = np.random.default_rng(10)
    for _ in range(10):
        p_OP = SETS[name](rng)
        X_CO = look_at(rng, max_tilt_deg=60.0)
        s, _ = project(X_CO, p_OP)
        result = estimate_pose_pnp(p_OP, s)
        assert result.status == EstimationStatus.OK
        assert result.method == ("epnp" if name == "box8" else "ippe")
        assert rotation_error_deg(result.X_CO[:3, :3], X_CO[:3, :3]) < 1e-6
        npt.assert_allclose(result.X_CO[:3, 3], X_CO[:3, 3], atol=1e-6)
        npt.assert_array_equal(result.X_CO[3], [0, 0, 0, 1])
        assert result.rms < 1e-9


@pytest.mark.parametrize("method", ["epnp", "iterative"])
def test_other_solvers_on_a_non_planar_model(method):
    rng = np.random.default_rng(11)
    for _ in range(5):
        p_OP = box_points(rng, 8)
        X_CO = look_at(rng)
        result = estimate_pose_pnp(p_OP, project(X_CO, p_OP)[0], method=method)
        assert result.status == EstimationStatus.OK and result.method == method
        npt.assert_allclose(result.X_CO, X_CO, atol=1e-6)


def test_planar_model_in_a_general_plane_uses_ippe():
    """The plane need not be z = 0 in O: the model is moved to its own plane."""
    rng = np.random.default_rng(12)
    p_OP = planar_points(rng, 6)[0] + [0.3, -0.2, 0.1]
    X_CO = look_at(rng)
    X_CO[:3, 3] -= X_CO[:3, :3] @ [0.3, -0.2, 0.1]
    result = estimate_pose_pnp(p_OP, project(X_CO, p_OP)[0], method="ippe")
    assert result.status == EstimationStatus.OK
    npt.assert_allclose(result.X_CO, X_CO, atol=1e-6)


def test_ippe_refuses_a_non_planar_model():
    rng = np.random.default_rng(13)
    p_OP = box_points(rng, 6)
    s, _ = project(look_at(rng), p_OP)
    result = estimate_pose_pnp(p_OP, s, method="ippe")
    assert result.status == EstimationStatus.DEGENERATE
    npt.assert_array_equal(result.X_CO, np.eye(4))


def test_planar_ambiguity_picks_the_smaller_error():
    """A grazing view of the square: both IPPE poses are tried, the true one has
    zero reprojection error and wins."""
    X_CO = np.eye(4)
    c, s_ = np.cos(np.radians(70.0)), np.sin(np.radians(70.0))
    X_CO[:3, :3] = [[1, 0, 0], [0, c, -s_], [0, s_, c]]
    X_CO[:3, 3] = [0.02, 0.0, 0.9]
    s, Z = project(X_CO, TARGET_POINTS_O)
    assert np.all(Z > 0)
    result = estimate_pose_pnp(TARGET_POINTS_O, s)
    assert result.status == EstimationStatus.OK
    npt.assert_allclose(result.X_CO, X_CO, atol=1e-6)
