"""Fig. 34.6 (34.2.4): IBVS with L̂ = L_e reaching a local minimum, e ≠ 0 with
v_c = 0, and the ``local_minimum`` status that reports it. The minimum is checked
without the project's interaction matrices: L by finite differences of the
projection, ‖e‖² around the final pose by moving the camera. The batched engine
stops there too."""

import numpy as np
import pytest

from drake_vs.batch import simulate_summaries, simulate_traces
from drake_vs.diagrams.free_camera import load_scenario, resolve, simulate
from drake_vs.features.points import project_points
from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u, se3_exp
from fixtures_paths import DIAGRAMS

SCENARIO = DIAGRAMS / "free_camera_fig34_6_local_minimum.yaml"
POSE = ["X_CO_x", "X_CO_y", "X_CO_z", "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]
TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]


def _scenario(mode="current"):
    scenario = load_scenario(filename=SCENARIO)
    scenario.scheme.interaction = mode
    return scenario


@pytest.fixture(scope="module")
def reached():
    """The run with its local-minimum stop, and the final pose of the same run
    with the stop off, left to settle for 1500 samples (its points, s*)."""
    scenario = _scenario()
    result = simulate(scenario)
    scenario.local_minimum.max_descent_ratio = 0.0
    settled = simulate(scenario)
    assert settled.summary["status"] == "max_steps"
    setup = resolve(scenario)
    row = settled.trace[POSE][-1]
    X_CO = homogeneous(rotation_from_theta_u(row[3:]), row[:3])
    s_star, _ = project_points(setup.X_CdO.GetAsMatrix4(), setup.p_OP)
    return result, X_CO, setup.p_OP, s_star


def _error(X_CO, p_OP, s_star, twist=np.zeros(6), h=1.0):
    """e after the camera moves by the twist for h seconds (as FreeFlyingCamera)."""
    s, _ = project_points(inverse_pose(se3_exp(twist, h)) @ X_CO, p_OP)
    return s - s_star


def test_ibvs_with_the_current_interaction_stops_at_a_local_minimum(reached):
    result, X_CO, p_OP, s_star = reached
    summary, trace = result.summary, result.trace
    assert summary["status"] == "local_minimum", summary
    assert summary["message"].startswith("‖e‖ = 0.0682 stalled from t = ")
    # Where the loop left with the stop off settles: the stop fired at the minimum.
    settled = np.linalg.norm(_error(X_CO, p_OP, s_star))
    assert summary["final_error"] == pytest.approx(settled, rel=1e-4)
    # Far from the goal and not moving: ‖e‖ is 0.068 (the start's 0.18), the
    # twist below 10⁻³ of λ‖e‖, and ‖e‖ settled over the stop's 50-sample window.
    assert 0.05 < summary["final_error"] < 0.5 * summary["initial_error"]
    v = np.linalg.norm(trace[TWIST][-1])
    assert v < 1e-3 * 0.5 * summary["final_error"]
    e = trace["e_norm"]
    assert abs(e[-1] - e[-51]) < 1e-3 * e[-1]


def test_the_final_pose_is_a_true_minimum_of_the_error(reached):
    _, X_CO, p_OP, s_star = reached
    e = _error(X_CO, p_OP, s_star)
    # L by central differences of the projection along each camera twist: the
    # gradient of ½‖e‖² over the camera's motion, Lᵀe, vanishes.
    h = 1e-6
    L = np.column_stack([
        (_error(X_CO, p_OP, s_star, d, h) - _error(X_CO, p_OP, s_star, -d, h)) / (2 * h)
        for d in np.eye(6)])
    assert np.linalg.norm(L.T @ e) < 1e-7 * np.linalg.norm(L) * np.linalg.norm(e)
    # And it is a minimum, not a saddle: every small motion makes ‖e‖ larger.
    rng = np.random.default_rng(0)
    directions = np.vstack([np.eye(6), -np.eye(6), rng.normal(size=(200, 6))])
    for d in directions:
        d = 1e-3 * d / np.linalg.norm(d)
        assert np.linalg.norm(_error(X_CO, p_OP, s_star, d)) > np.linalg.norm(e)


@pytest.mark.parametrize("mode", ["desired", "mean"])
def test_the_other_interaction_choices_converge_from_the_same_start(mode):
    # The minimum belongs to L̂ = L_e (ker L̂ᵀ changes with L̂): from the same start
    # L_e* and the mean reach the goal, and the local-minimum test does not fire on
    # their slow final convergence.
    summary = simulate(_scenario(mode)).summary
    assert summary["status"] == "converged", summary


def test_the_batched_engine_stops_at_the_same_minimum(reached):
    result, _, _, _ = reached
    [batched] = simulate_traces([_scenario()])
    assert batched.summary["status"] == "local_minimum"
    assert len(batched.trace) == len(result.trace)
    np.testing.assert_allclose(batched.trace["e_norm"], result.trace["e_norm"],
                               rtol=0.0, atol=1e-9)
    [row] = simulate_summaries([_scenario()])
    assert row["status"] == "local_minimum" and row["steps"] == len(result.trace)
    assert row["e_norm_final"] == pytest.approx(result.summary["final_error"], rel=1e-9)
