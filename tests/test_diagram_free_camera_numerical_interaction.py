"""L̂ learned from motion in the free-camera loop (34.2.9): probing is the run's
first phase, recorded in the trace, after which B A⁺ equals the analytic L at the
probing pose; Broyden's update converges the ViSP tutorial start from a coarse
guess, where the same kind of L̂ held fixed does not."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_vs.diagrams.free_camera import build, load_scenario, simulate
from drake_vs.loops import scheme_configs as sc
from fixtures_paths import DIAGRAMS
from fixtures_reference_math import L_points

TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]
POSE = ["X_CO_x", "X_CO_y", "X_CO_z", "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]
PROBING_PERIODS = 24  # ± along the 6 axes, each there and back.


def _tutorial(**scheme):
    scenario = load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")
    return dataclasses.replace(scenario, scheme=sc.IbvsPoints(**scheme))


@pytest.fixture(scope="module")
def batch():
    scenario = _tutorial(interaction="batch")
    built = build(scenario)
    return built, simulate(scenario, built=built)


def test_probing_is_the_first_phase_and_returns_to_the_start(batch):
    _, result = batch
    trace = result.trace
    np.testing.assert_array_equal(trace["probing"][:PROBING_PERIODS], 1.0)
    assert np.all(trace["probing"][PROBING_PERIODS:] == 0.0)
    # Each probe is δ = 1 mm or 1 mrad over one period along one axis, there
    # and back: the twist columns say so, and the camera is back where it began.
    probe = np.abs(trace[TWIST][:PROBING_PERIODS])
    np.testing.assert_allclose(probe.max(axis=1), 1e-3 / 0.04, rtol=1e-12)
    assert np.all(np.count_nonzero(probe, axis=1) == 1)
    np.testing.assert_allclose(trace[POSE][PROBING_PERIODS], trace[POSE][0], atol=1e-12)


def test_batch_estimate_equals_the_analytic_L_at_the_probing_pose(batch):
    built, result = batch
    trace = result.trace
    # L̂ right after the update that ends probing, read from the estimator.
    simulator = Simulator(built.diagram)
    simulator.AdvanceTo(PROBING_PERIODS * 0.04 + 1e-9)
    estimator = built.diagram.GetSubsystemByName("numerical_interaction")
    context = estimator.GetMyContextFromRoot(simulator.get_context())
    L_hat = estimator.GetOutputPort("interaction_matrix").Eval(context).reshape(8, 6)
    # The chapter's (34.12) at the start pose, where every probe began: ± probes
    # of δ = 1e-3 give central differences, O(δ²).
    L0 = L_points(trace[[f"s{i}" for i in range(8)]][0], trace[[f"Z{i}" for i in range(4)]][0])
    assert np.linalg.norm(L_hat - L0) / np.linalg.norm(L0) < 1e-5
    # The run's own trace: row k diagnoses the L̂ the law used at t_k, the
    # estimate once probed from row P + 1 on (row P still had L̂ = 0).
    assert trace["interaction_error"][PROBING_PERIODS] == 1.0
    assert trace["interaction_error"][PROBING_PERIODS + 1] < 1e-5
    # Held fixed from there, the L̂ of the start pose does not bring the camera
    # to the goal (it stalls at ‖e‖ ≈ 8e-3): an L̂ learned once is only local.
    assert result.summary["status"] == "max_steps"
    assert 1e-3 < result.summary["final_error"] < 2e-2


def test_broyden_converges_from_a_coarse_guess_and_traces_its_error():
    scenario = load_scenario(filename=DIAGRAMS / "free_camera_broyden.yaml")
    assert scenario.scheme.interaction == "broyden"
    assert scenario.scheme.numerical.initial == "initial_pose"
    assert scenario.scheme.numerical.depth_scale == 2.0
    result = simulate(scenario)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "converged", summary
    assert np.all(trace["probing"] == 0.0)  # Started from the guess: no probing.
    error = trace["interaction_error"]
    # The guess, L with doubled depths, is ~35 % off; Broyden corrects L̂ only
    # along the motions made, so the error stays of that order while the loop
    # still converges.
    assert 0.2 < error[0] < 0.5
    assert np.all(np.isfinite(error)) and np.all(error > 0.0)


def test_broyden_after_probing_converges():
    result = simulate(load_scenario(filename=DIAGRAMS / "free_camera_broyden_probing.yaml"))
    trace, summary = result.trace, result.summary
    assert summary["status"] == "converged"
    assert trace["interaction_error"][PROBING_PERIODS + 1] < 1e-5
    assert summary["steps"] > PROBING_PERIODS


@pytest.mark.parametrize("fields, name", [
    (dict(interaction="batch", numerical=sc.NumericalInteraction(initial="desired_pose")),
     "scheme.numerical.initial"),
    (dict(interaction="broyden", numerical=sc.NumericalInteraction(alpha=0.0)),
     "scheme.numerical.alpha"),
    (dict(interaction="broyden", numerical=sc.NumericalInteraction(num_probes=5)),
     "scheme.numerical.num_probes"),
    (dict(interaction="broyden", numerical=sc.NumericalInteraction(amplitude=0.0)),
     "scheme.numerical.amplitude"),
    (dict(interaction="batch", numerical=sc.NumericalInteraction(pattern="random")),
     "scheme.numerical.pattern"),
])
def test_bad_numerical_settings_are_refused_by_name(fields, name):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        build(_tutorial(**fields))
