"""A moving plate on the rendered, dynamic arm (34.8): the camera sees it move, the
detector measures it with its own noise, and the tracking laws order as the
chapter says they should; a disk hidden by a box for a second; the truth the
trace records (the plate's pose from its source, X_CO from both poses)."""

import numpy as np
import pytest

from drake_vs.cli import main
from drake_vs.control.status import ServoStatus
from drake_vs.control.tracking import known_error_rate
from drake_vs.diagrams import arm_ibvs
from drake_vs.features.points import point_interaction_matrix
from drake_vs.reporting.browser import find_chromium, meshcat_scene_report
from drake_vs.spatial import homogeneous, rotation_from_theta_u
from fixtures_paths import DIAGRAMS

CONSTANT = (DIAGRAMS / "arm_tracking_constant_velocity.yaml").read_text()
SINUSOID = (DIAGRAMS / "arm_tracking_sinusoid.yaml").read_text()
OCCLUDED = (DIAGRAMS / "arm_tracking_occluded.yaml").read_text()
KALMAN = "tracking: !Kalman {measurement_noise_px: 0.5, acceleration_noise: 0.5}"
TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]


def _run(text, tracking=None):
    if tracking is not None:
        text = text.replace(KALMAN, f"tracking: {tracking}").replace(
            "tracking: !FiniteDifference {}", f"tracking: {tracking}")
    return arm_ibvs.simulate(arm_ibvs.load_scenario(data=text))


@pytest.fixture(scope="module")
def constant_runs():
    return {law: _run(CONSTANT, law) for law in (
        "!NoCompensation {}", "!Integral {gain: 0.075}", "!Kalman {}")}


def test_uncompensated_error_is_b_over_lambda_at_the_steady_pose(constant_runs):
    result = constant_runs["!NoCompensation {}"]
    trace = result.trace
    assert result.summary["status"] == "tracking"
    assert result.summary["steps"] == 241  # 8 s at 30 Hz, both ends.
    X_CO = homogeneous(rotation_from_theta_u([trace[f"X_CO_tu{c}"][-1] for c in "xyz"]),
                       [trace[f"X_CO_{c}"][-1] for c in "xyz"])
    s = np.array([trace[f"s{i}"][-1] for i in range(8)])
    Z = np.array([trace[f"Z{i}"][-1] for i in range(4)])
    b = known_error_rate(point_interaction_matrix(s, Z), X_CO, [0.02, 0, 0, 0, 0, 0])
    # ‖e‖ of the last samples against ‖b‖/λ (λ = 3): the detector's noise and the
    # dynamic arm's lag are the difference.
    e_norm = trace["e_norm"][-30:].mean()
    assert e_norm == pytest.approx(np.linalg.norm(b) / 3.0, rel=0.05)


def test_the_integral_and_the_kalman_cancel_the_constant_velocity(constant_runs):
    none = constant_runs["!NoCompensation {}"].summary["steady_pixel_error_rms"]
    for law in ("!Integral {gain: 0.075}", "!Kalman {}"):
        summary = constant_runs[law].summary
        assert summary["status"] == "tracking"
        assert summary["steady_pixel_error_rms"] < 0.02 * none, (law, summary)


def test_the_finite_difference_follows_a_sinusoid_better_than_no_compensation():
    rms = {law: _run(SINUSOID, law).summary["steady_pixel_error_rms"]
           for law in ("!NoCompensation {}", "!FiniteDifference {}")}
    assert rms["!FiniteDifference {}"] < 0.5 * rms["!NoCompensation {}"], rms


def test_a_disk_hidden_by_a_box_for_a_second_is_lost_then_tracked_again():
    result = _run(OCCLUDED)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "tracking"
    t = trace["t"]
    lost = trace["status"] == ServoStatus.FEATURES_LOST
    # The box stands in front of the red disk over [3, 4) s: 30 frames at 30 Hz.
    assert summary["lost_samples"] == 30
    np.testing.assert_array_equal(lost, (t >= 3.0 - 1e-9) & (t < 4.0 - 1e-9))
    np.testing.assert_array_equal(np.column_stack([trace[c] for c in TWIST])[lost], 0.0)
    assert summary["steady_pixel_error_rms"] < 0.1


def test_the_trace_holds_the_moving_plates_pose(constant_runs):
    trace = constant_runs["!Kalman {}"].trace
    scenario = arm_ibvs.load_scenario(data=CONSTANT)
    setup = arm_ibvs.resolve(scenario)
    # The plate's O is turned 180° about the vertical: +x_O is −x_W.
    np.testing.assert_allclose(
        trace["X_WO_x"], setup.X_WO.translation()[0] - 0.02 * trace["t"], atol=1e-12)
    np.testing.assert_allclose(trace["X_WO_y"], setup.X_WO.translation()[1], atol=1e-12)
    summary = constant_runs["!Kalman {}"].summary
    # The camera holds X_CO_desired on the moving plate (the trace's true X_CO).
    assert summary["final_pose_error_mm"] < 0.5


def test_the_meshcat_recording_moves_the_rendered_plate(tmp_path):
    if find_chromium() is None:
        pytest.skip("headless Chromium not found: `apt-get install -y chromium` "
                    "(Debian) to run this test; .ci/run installs it")
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(CONSTANT.replace("dynamics: dynamic", "dynamics: kinematic")
                        .replace("duration: 8.0", "duration: 2.0")
                        .replace("steady_window: 2.0", "steady_window: 1.0"))
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 0
    report = meshcat_scene_report(tmp_path / "out" / "meshcat.html", timeout_s=300)
    assert "/drake/visualizer/target_plate/plate" in report["nodes"]
    roots = {clip["root"]: clip for clip in report["animation"]}
    tracks = {k["name"]: k for k in roots["plate"]["tracks"]}
    p = np.reshape(tracks[".position"]["values"], (-1, 3))
    # 2 cm/s along −x_W for 2 s.
    np.testing.assert_allclose(p[-1] - p[0], [-0.04, 0.0, 0.0], atol=2e-3)
