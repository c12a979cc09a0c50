"""A moving target on the free camera (34.8): the steady error of each tracking law
against the closed form e_ss = b/λ of the scalar model ė = −λe + b (34.32),
b = −L ᶜV_O V_O with L at the steady relative pose; a sinusoid, which the integral
term does not cancel; a point hidden for a second; a target that leaves the
image; the trace's target pose against the trajectory source."""

import numpy as np
import pytest

from drake_vs.cli import main
from drake_vs.control.status import ServoStatus
from drake_vs.control.tracking import known_error_rate
from drake_vs.diagrams import free_camera
from drake_vs.features.points import point_interaction_matrix
from drake_vs.reporting.browser import find_chromium, meshcat_scene_report
from drake_vs.spatial import homogeneous, rotation_from_theta_u
from drake_vs.systems import TargetTrajectorySource
from fixtures_paths import DIAGRAMS

CONSTANT = (DIAGRAMS / "free_camera_tracking_constant_velocity.yaml").read_text()
SINUSOID = (DIAGRAMS / "free_camera_tracking_sinusoid.yaml").read_text()
OCCLUDED = (DIAGRAMS / "free_camera_tracking_occluded.yaml").read_text()
LEAVES = (DIAGRAMS / "free_camera_target_leaves_image.yaml").read_text()
V_O = np.array([0.02, 0.0, 0.0, 0.0, 0.0, 0.0])  # The constant-velocity target's.


def _run(text, gain=None, tracking=None, duration=None):
    if gain is not None:
        text = text.replace("gain: 1.0", f"gain: {gain}")
    if tracking is not None:
        text = text.replace("tracking: !NoCompensation {}", f"tracking: {tracking}")
        text = text.replace("tracking: !Kalman {measurement_noise_px: 0.5, "
                            "acceleration_noise: 0.5}", f"tracking: {tracking}")
    if duration is not None:
        text = text.replace("duration: 20.0", f"duration: {duration}")
    scenario = free_camera.load_scenario(data=text)
    return scenario, free_camera.simulate(scenario)


def _last(trace, prefix, n):
    return np.array([trace[f"{prefix}{i}"][-1] for i in range(n)])


def _steady_b(trace):
    """b = −L ᶜV_O V_O at the last sample's relative pose (L from its features and
    depths): the target's error rate there."""
    X_CO = homogeneous(
        rotation_from_theta_u([trace[f"X_CO_tu{c}"][-1] for c in "xyz"]),
        [trace[f"X_CO_{c}"][-1] for c in "xyz"])
    L = point_interaction_matrix(_last(trace, "s", 8), _last(trace, "Z", 4))
    return known_error_rate(L, X_CO, V_O)


def _final_error(result, scenario):
    s_star = free_camera.build(scenario).goal.s_star
    return _last(result.trace, "s", 8) - s_star


def test_without_compensation_the_error_settles_at_b_over_lambda():
    errors = {}
    for gain in (0.5, 1.0, 2.0):
        scenario, result = _run(CONSTANT, gain=gain, duration=30.0)
        assert result.summary["status"] == "tracking"
        assert result.summary["steps"] == 751  # t = 0 … 30 s every 0.04 s.
        e, b = _final_error(result, scenario), _steady_b(result.trace)
        assert np.linalg.norm(e - b / gain) < 0.05 * np.linalg.norm(b / gain), (gain, e, b)
        errors[gain] = np.linalg.norm(e)
    assert errors[1.0] / errors[0.5] == pytest.approx(0.5, rel=0.05)
    assert errors[2.0] / errors[1.0] == pytest.approx(0.5, rel=0.05)


# µ per sample at which the sampled loop's e and Σe modes are critically damped
# (λ² = 4µ/Δt): the integral settles fastest without overshoot.
@pytest.mark.parametrize("tracking", ["!Integral {gain: 0.01}", "!FiniteDifference {}",
                                      "!Kalman {}", "!KnownTwist {}"])
def test_every_tracking_law_cancels_a_constant_velocity(tracking):
    _, none = _run(CONSTANT, duration=30.0)
    b_over_lambda = np.linalg.norm(_steady_b(none.trace)) / 1.0
    _, result = _run(CONSTANT, tracking=tracking, duration=30.0)
    assert result.summary["status"] == "tracking"
    assert result.summary["steady_error_max"] < 0.01 * b_over_lambda, result.summary


@pytest.mark.parametrize("frequency_hz", [0.2, 1.0])
def test_the_integral_does_not_cancel_a_sinusoid_and_the_feed_forwards_reduce_it(
        frequency_hz):
    text = SINUSOID.replace("frequency_hz: 0.5", f"frequency_hz: {frequency_hz}")
    rms = {}
    for tracking in ("!NoCompensation {}", "!Integral {gain: 0.01}",
                     "!FiniteDifference {}", "!Kalman {}", "!KnownTwist {}"):
        _, result = _run(text, tracking=tracking)
        assert result.summary["status"] == "tracking"
        rms[tracking.split()[0]] = result.summary["steady_pixel_error_rms"]
    # The integral's error transfer s/(s² + λs + µ/Δt) against 1/(s + λ) at
    # ω = 2π f: 1.1 (0.2 Hz) and 1.0 (1 Hz) times the uncompensated error.
    assert rms["!Integral"] > 0.8 * rms["!NoCompensation"], rms
    for law in ("!FiniteDifference", "!Kalman", "!KnownTwist"):
        assert rms[law] < 0.3 * rms["!NoCompensation"], rms
    assert rms["!KnownTwist"] <= min(rms["!FiniteDifference"], rms["!Kalman"]), rms


def test_a_point_hidden_for_a_second_is_lost_then_tracked_again():
    scenario, result = _run(OCCLUDED)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "tracking"
    hidden = (trace["t"] >= 8.0 - 1e-9) & (trace["t"] < 9.0 - 1e-9)
    assert summary["lost_samples"] == np.count_nonzero(hidden) == 25
    np.testing.assert_array_equal(trace["status"][hidden], ServoStatus.FEATURES_LOST)
    twist = np.column_stack([trace[c] for c in ("vx", "vy", "vz", "wx", "wy", "wz")])
    np.testing.assert_array_equal(twist[hidden], 0.0)
    # The target went on moving: at 2 cm/s for 1 s its image moved 2/75 = 0.027
    # along x (15 px); the loop takes it back by the end.
    pixel = trace["pixel_error_rms"]
    assert pixel[np.flatnonzero(hidden)[-1]] > 10.0
    _, unoccluded = _run(OCCLUDED.replace("duration: 1.0, points", "duration: 0.0, points"))
    assert summary["steady_pixel_error_rms"] < 0.01
    assert unoccluded.summary["steady_pixel_error_rms"] < 0.01


def test_a_target_that_leaves_the_image_ends_features_lost_with_a_zero_twist():
    _, result = _run(LEAVES)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "features_lost"
    assert "not visible" in summary["message"]
    lost = trace["status"] == ServoStatus.FEATURES_LOST
    assert 0.5 / 0.04 < np.count_nonzero(lost) <= 0.5 / 0.04 + 1
    twist = np.column_stack([trace[c] for c in ("vx", "vy", "vz", "wx", "wy", "wz")])
    assert np.all(np.isfinite(twist))
    np.testing.assert_array_equal(twist[lost], 0.0)
    assert summary["final_time"] < 10.0


def test_a_waypoint_path_is_followed_and_the_known_twist_keeps_it_centred():
    # Out and back through three timed poses (a turn of 10° about the optical
    # axis on the way), at rest from t = 6 s.
    waypoints = ("!Waypoints {times: [0, 3, 6], poses: [{}, {translation: [0.05, 0.02, "
                 "0]}, {translation: [0, 0.04, 0], rotation: !Rpy {deg: [0, 0, 10]}}]}")
    text = CONSTANT.replace("!ConstantVelocity {twist: [0.02, 0, 0, 0, 0, 0]}",
                            waypoints)
    peak = {}
    for tracking in ("!NoCompensation {}", "!KnownTwist {}"):
        _, result = _run(text, tracking=tracking)
        assert result.summary["status"] == "tracking"
        peak[tracking] = result.trace["pixel_error_rms"].max()
        # At rest from 6 s, the error dies out either way by 18–20 s (e^(−12)).
        assert result.summary["steady_pixel_error_rms"] < 1e-3
    assert peak["!NoCompensation {}"] > 2.0
    assert peak["!KnownTwist {}"] < 0.2 * peak["!NoCompensation {}"], peak


def test_the_trace_records_the_targets_pose():
    scenario, result = _run(SINUSOID.replace("steady_window: 4.0", "steady_window: 1.0"),
                            duration=3.0)
    setup = free_camera.resolve(scenario)
    source = TargetTrajectorySource(scenario.target.MakeMotion(),
                                    setup.X_WC_initial.multiply(setup.X_CO_initial))
    trace = result.trace
    for row in (0, 10, len(trace) - 1):
        X_WO = source.CalcPoseAt(trace["t"][row])
        np.testing.assert_allclose([trace[f"X_WO_{c}"][row] for c in "xyz"],
                                   X_WO.translation(), atol=1e-12)
    assert np.ptp(trace["X_WO_x"]) > 0.03  # It moved ±2 cm.
    assert np.all(trace["error_rate_norm"][1:] > 0.0)  # The Kalman's ∂ê/∂t.


def test_the_meshcat_recording_moves_the_target(tmp_path):
    if find_chromium() is None:
        pytest.skip("headless Chromium not found: `apt-get install -y chromium` "
                    "(Debian) to run this test; .ci/run installs it")
    scenario = tmp_path / "sinusoid.yaml"
    scenario.write_text(SINUSOID.replace("duration: 20.0", "duration: 2.0")
                        .replace("steady_window: 4.0", "steady_window: 1.0"))
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 0
    report = meshcat_scene_report(tmp_path / "out" / "meshcat.html", timeout_s=300)
    assert "/target/point0" in report["nodes"]
    roots = {clip["root"]: clip for clip in report["animation"]}
    tracks = {k["name"]: k for k in roots["target"]["tracks"]}
    x = np.reshape(tracks[".position"]["values"], (-1, 3))[:, 0]
    # ±2 cm at 0.5 Hz from the start (sin 0 = 0): 0.02 at t = 0.5 s, −0.02 at 1.5 s.
    assert np.ptp(x) == pytest.approx(0.04, abs=0.002)
