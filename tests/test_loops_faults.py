"""The fault injection of the rendered eye-in-hand arm (drake_vs.loops.faults,
ArmFaults) on short kinematic 320×240 runs of diagrams/arm_ibvs.py: the wiring,
and each fault's effect against a truth of the test's own (the plant's camera
pose from q, the roots of the delayed loop's characteristic polynomial; the
occluder's in test_loops_fault_occluder.py). Every summary's final pose error is
checked against the arm's own kinematics (fixtures_faults, fixtures_arm)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_vs.control.status import ServoStatus
from drake_vs.diagrams import arm_ibvs
from drake_vs.systems.feature_dropout import dropout_mask
from fixtures_faults import (
    GAIN_PERIOD,
    Q,
    S,
    V,
    check_summary_pose_error,
    columns,
    fault_run,
    fault_scenario,
    projected,
)
from fixtures_paths import DIAGRAMS


# ---- the config and the wiring ---------------------------------------------------

@pytest.mark.parametrize("fields, field", [
    ({"feature_noise_px": 25.0}, "faults.feature_noise_px"),
    ({"feature_noise_px": math.nan}, "faults.feature_noise_px"),
    ({"noise_seed": -1}, "faults.noise_seed"),
    ({"dropout_probability": 1.0}, "faults.dropout_probability"),
    ({"occluded_disk": 4, "occluded_fraction": 0.2}, "faults.occluded_disk"),
    ({"occluded_disk": 1, "occluded_fraction": 1.0}, "faults.occluded_fraction"),
    ({"occluded_disk": 1}, "faults.occluded_fraction"),  # A disk without a fraction.
    ({"occluded_fraction": 0.3}, "faults.occluded_fraction"),  # And the reverse.
    ({"latency_frames": 4}, "faults.latency_frames"),
    ({"latency_frames": 1.0}, "faults.latency_frames"),
])
def test_a_bad_fault_is_refused_in_one_line_naming_it(fields, field):
    with pytest.raises(ValueError, match=f"^{field}: ") as error:
        arm_ibvs.resolve(fault_scenario(**fields))
    assert "\n" not in str(error.value)


def _system_names(built):
    return {system.get_name() for system in built.diagram.GetSystems()}


FAULT_SYSTEMS = {"feature_dropout", "feature_noise", "features_delay", "depths_delay",
                 "visibility_delay", "fault_occluder_pose"}


@pytest.mark.parametrize("fields, added", [
    ({}, set()),
    ({"feature_noise_px": 1.0}, {"feature_noise"}),
    ({"dropout_probability": 0.1}, {"feature_dropout"}),
    ({"latency_frames": 2}, {"features_delay", "depths_delay", "visibility_delay"}),
    ({"occluded_disk": 2, "occluded_fraction": 0.3}, {"fault_occluder_pose"}),
])
def test_each_fault_adds_its_systems_and_no_other(fields, added):
    built = arm_ibvs.build(fault_scenario(**fields))
    assert _system_names(built) & FAULT_SYSTEMS == added
    measured = bool(added - {"fault_occluder_pose"})
    assert built.diagram.HasOutputPort("true_image_points") == measured


# ---- image noise ------------------------------------------------------------------

def test_noise_has_the_sigma_asked_for_on_every_point():
    sigma_px = 2.0
    scenario = fault_scenario(feature_noise_px=sigma_px, noise_seed=5)
    built = arm_ibvs.build(scenario)
    simulator = Simulator(built.diagram)
    diagram, context = simulator.get_system(), simulator.get_context()
    simulator.Initialize()
    noise = []
    for k in range(60):
        if k > 0:
            simulator.AdvanceTo(k * scenario.period)
        noise.append(diagram.GetOutputPort("image_points").Eval(context)
                     - diagram.GetOutputPort("true_image_points").Eval(context))
        simulator.AdvancePendingEvents()
    noise_px = built.camera.focal_x * np.array(noise)
    # 480 draws: the sample σ within 4 standard errors (σ/√(2N)), the mean within 4 σ/√N.
    assert np.std(noise_px) == pytest.approx(sigma_px, rel=4 / math.sqrt(2 * noise_px.size))
    assert abs(np.mean(noise_px)) < 4 * sigma_px / math.sqrt(noise_px.size)
    assert np.all(np.abs(noise_px[1:] - noise_px[:-1]).max(axis=1) > 0)  # Redrawn.


def test_a_noisy_run_ends_with_its_true_pose_error():
    scenario, result = fault_run(feature_noise_px=1.0)
    assert result.summary["status"] in ("max_steps", "converged")
    assert result.summary["steps"] == len(result.trace)
    check_summary_pose_error(scenario, result)
    # Noise-free pixel error beside the measured one (the detector's before noise).
    true_rms = result.trace["true_pixel_error_rms"]
    assert np.all(np.isfinite(true_rms)) and np.any(
        true_rms != result.trace["pixel_error_rms"])


# ---- missed disks -----------------------------------------------------------------

def test_a_run_with_dropouts_converges_and_its_trace_shows_the_lost_samples():
    p, seed = 0.1, 0
    scenario, result = fault_run(dropout_probability=p, noise_seed=seed)
    trace = result.trace
    assert result.summary["status"] == "converged"
    lost = trace["status"] == ServoStatus.FEATURES_LOST
    # The lost samples are the frames in which some disk was drawn missed (all
    # disks are seen from the start to the goal without dropouts).
    expected = np.array([dropout_mask(seed, k, 4, p).any() for k in range(len(trace))])
    np.testing.assert_array_equal(lost, expected)
    assert lost.sum() >= 5
    # The law commands a zero twist at each one.
    np.testing.assert_array_equal(columns(trace, V)[lost], 0.0)
    assert result.summary["lost_samples"] == lost.sum()
    check_summary_pose_error(scenario, result)
    _, nominal = fault_run()
    assert len(trace) > len(nominal.trace)  # Its lost samples cost it time.


# ---- latency ----------------------------------------------------------------------

def test_one_frame_of_latency_lags_the_features_by_one_sample():
    scenario, late = fault_run(latency_frames=1)
    _, nominal = fault_run()
    s_late, s_now = columns(late.trace, S), columns(nominal.trace, S)
    # The same q for the first two samples (the law sees the same first frame
    # twice), so the same images: bit-equal detections, one sample late.
    focal_px = arm_ibvs.resolve(scenario).camera.focal_x
    assert np.abs(s_now[1] - s_now[0]).max() * focal_px > 3.0  # The arm moves.
    np.testing.assert_array_equal(s_late[0], s_now[0])
    np.testing.assert_array_equal(s_late[1], s_now[0])
    np.testing.assert_array_equal(s_late[2], s_now[1])
    # Over the whole motion: the image of the previous sample's pose (within the
    # detector's sub-pixel bias), not of the current one.
    q = columns(late.trace, Q)
    previous = [np.abs(s_late[k] - projected(q[k - 1], scenario)).max() for k in range(1, 40)]
    current = [np.abs(s_late[k] - projected(q[k], scenario)).max() for k in range(1, 40)]
    assert max(previous) < 1.5e-3  # ~0.4 px at f ≈ 290 px.
    assert np.mean(current) > 5 * np.mean(previous)
    assert late.summary["status"] == "converged"  # At gain 3 / 30 Hz.
    check_summary_pose_error(scenario, late)


def _decay_rate(trace):
    """‖e‖'s rate per sample, fitted (log-linear) where it is far from the start
    and above the detector's floor."""
    e = np.asarray(trace["e_norm"])
    keep = (e > 0.005) & (e < 0.2)
    return math.exp(np.polyfit(np.flatnonzero(keep), np.log(e[keep]), 1)[0])


@pytest.mark.parametrize("frames", [0, 1, 3])
def test_the_error_decays_as_the_delayed_loop_predicts(frames):
    # e_{k+1} = e_k − λT e_{k−d} near the goal (IBVS with the current L̂): the
    # rate is the largest root of z^{d+1} − z^d + λT (0.9, 0.887, 0.816).
    polynomial = np.zeros(frames + 2)
    polynomial[:2] = 1.0, -1.0
    polynomial[-1] += GAIN_PERIOD
    predicted = np.abs(np.roots(polynomial)).max()
    scenario, result = fault_run(**({"latency_frames": frames} if frames else {}))
    assert result.summary["status"] == "converged"
    assert _decay_rate(result.trace) == pytest.approx(predicted, abs=0.005)
    check_summary_pose_error(scenario, result)


# ---- the shipped example ----------------------------------------------------------

def test_the_shipped_fault_example_runs_to_a_status_with_its_true_pose_error():
    scenario = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_faults_example.yaml")
    faults = scenario.faults
    assert faults.changes_measurements and faults.occludes
    result = arm_ibvs.simulate(scenario)
    # A run that rides through missed disks ends on its own terms even where its
    # last sample missed one: features lost for a frame are not features lost.
    assert result.summary["status"] in ("converged", "max_steps")
    assert result.summary["status"] == "max_steps" or (
        result.trace["status"][-1] == ServoStatus.CONVERGED)
    assert result.summary["lost_samples"] > 0
    check_summary_pose_error(scenario, result)
