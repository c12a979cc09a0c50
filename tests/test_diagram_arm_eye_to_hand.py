"""The eye-to-hand arm (34.9, Fig. 34.15b, 34.36–34.40): a fixed rendered camera
servoes the markers on the flange to their taught image, with the camera's
extrinsic true, calibrated (calibrateRobotWorldHandEye on rendered poses),
coarse or wrong, or with ᶜX_N by PnP; the joint-space margins along the run."""

import json

import numpy as np
import pytest

from drake_vs.cli import main
from drake_vs.control.status import ServoStatus
from drake_vs.diagrams import arm_eye_to_hand
from drake_vs.reporting.browser import find_chromium, meshcat_scene_report
from fixtures_paths import DIAGRAMS

BASE = (DIAGRAMS / "arm_eye_to_hand.yaml").read_text()
CALIBRATED = ("extrinsics: {source: calibrated, calibration_poses: 12, "
              "calibration_spread_deg: 10.0}")
TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]
Q = [f"q{i}" for i in range(1, 7)]


def _text(**replacements):
    text = BASE
    for old, new in replacements.items():
        assert old in text, old
        text = text.replace(old, new)
    return text


def _extrinsics(value):
    return _text(**{CALIBRATED: f"extrinsics: {value}"})


def _run(text):
    return arm_eye_to_hand.simulate(arm_eye_to_hand.load_scenario(data=text))


CASES = {
    "calibrated": BASE,
    "model": _extrinsics("{source: model}"),
    "coarse_x": _extrinsics("{source: model, error: {translation: [0.05, 0, 0], "
                            "rotation: !Rpy {deg: [0, 0, 10]}}}"),
    "coarse_y": _extrinsics("{source: model, error: {translation: [0, 0.05, 0], "
                            "rotation: !Rpy {deg: [10, 0, 0]}}}"),
    "pnp": _text(**{"jacobian: extrinsic": "jacobian: pnp"}),
}


@pytest.mark.parametrize("case", CASES)
def test_converges_to_the_taught_image_and_the_goal_pose(case):
    result = _run(CASES[case])
    summary, trace = result.summary, result.trace
    assert summary["status"] == "converged", summary
    assert summary["final_pixel_error_rms"] < 0.3
    assert summary["final_pose_error_mm"] < 1.0
    assert summary["final_pose_error_deg"] < 0.1
    eig, sym = trace["joint_margin_eig"], trace["joint_margin_sym"]
    assert np.all(sym <= eig + 1e-12)  # The symmetric margin is only sufficient.
    if case == "model":
        np.testing.assert_allclose([sym.min(), eig.min()], [1.0, 1.0], atol=1e-9)
    if case.startswith("coarse"):
        # Ĵ_s⁺ J_s = G_hat⁺ G is similar to the inverse twist transform of the
        # camera's error: eigenvalues 1 and e^(±i 10°), whatever its translation.
        np.testing.assert_allclose(eig, np.cos(np.radians(10.0)), atol=1e-6)
        assert summary["extrinsic_error_deg"] == pytest.approx(10.0, abs=1e-9)
    if case == "calibrated":
        assert summary["extrinsic_error_mm"] < 20.0
        assert summary["extrinsic_error_deg"] < 1.0


def test_a_model_goal_converges_to_within_the_detectors_bias():
    # s* projected from the marker model: the detector measures the disks'
    # image centroids, which under perspective are not the projected centres,
    # so ‖e‖ stops near 1e-4 (0.06 px) and the pose is off by that bias.
    result = _run(_text(**{"jacobian: extrinsic": "jacobian: extrinsic\n"
                           "desired_features: model",
                           "stop_error: 1.0e-5": "stop_error: 1.0e-4"}))
    summary = result.summary
    assert summary["status"] == "converged"
    assert summary["final_pixel_error_rms"] < 0.1
    assert summary["final_pose_error_mm"] < 1.0 and summary["final_pose_error_deg"] < 0.2


def test_the_first_step_moves_the_image_toward_its_goal_at_rate_lambda():
    # The sign of 34.36/34.37 end to end: with the true extrinsic, ė = −λe, so
    # over the first period e shrinks by (1 − λΔt) to first order (a wrong sign
    # would grow it).
    result = _run(CASES["model"])
    trace = result.trace
    scenario = arm_eye_to_hand.load_scenario(data=CASES["model"])
    s = np.column_stack([trace[f"s{i}"] for i in range(8)])
    e0, e1 = (s[:2] - s[-1])  # The last sample is at the goal.
    ratio = np.linalg.norm(e1) / np.linalg.norm(e0)
    assert ratio == pytest.approx(1.0 - scenario.gain * scenario.period, abs=0.01)


def test_an_extrinsic_wrong_by_100_degrees_fails_with_a_status_and_its_margins():
    result = _run(_extrinsics("{source: model, error: {rotation: !Rpy {deg: [0, 0, "
                              "100]}}}"))
    summary, trace = result.summary, result.trace
    assert summary["status"] in ("features_lost", "diverged", "joint_limit"), summary
    assert trace["joint_margin_eig"][0] == pytest.approx(np.cos(np.radians(100.0)),
                                                         abs=1e-6)
    assert trace["joint_margin_sym"][0] < 0.0
    assert np.all(np.isfinite(np.column_stack([trace[c] for c in TWIST + Q])))


# Helper-found configuration where the upper arm hides the yellow disk from the
# default camera (tests/test_scene_eye_to_hand.py).
SELF_OCCLUDED_Q = [0.18, -0.47, -0.34, 2.65, -2.07, -5.08]


def test_markers_hidden_by_the_arm_itself_are_lost_and_nothing_is_commanded():
    scenario = arm_eye_to_hand.load_scenario(data=CASES["model"])
    built = arm_eye_to_hand.build(scenario)

    def start_where_the_arm_hides_a_marker(simulator):
        integrator = built.diagram.GetSubsystemByName("velocity_integrator")
        integrator.set_integral_value(integrator.GetMyMutableContextFromRoot(
            simulator.get_mutable_context()), SELF_OCCLUDED_Q)

    result = arm_eye_to_hand.simulate(scenario, built=built,
                                      simulator_hook=start_where_the_arm_hides_a_marker)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "features_lost"
    assert "[3]" in summary["message"]
    assert trace["status"][0] == ServoStatus.FEATURES_LOST
    np.testing.assert_array_equal(np.column_stack([trace[c] for c in TWIST])[0], 0.0)
    np.testing.assert_allclose(trace[Q][0], SELF_OCCLUDED_Q)


@pytest.mark.parametrize("text, words", [
    (_text(**{"X_CM_desired: {translation: [0, 0, 0.6]":
              "X_CM_desired: {translation: [0.5, 0, 0.6]"}), ("X_CM_desired", "image")),
    (_text(**{"X_CM_desired: {translation: [0, 0, 0.6]":
              "X_CM_desired: {translation: [0, 0, 2.5]"}), ("X_CM_desired",)),
    (_extrinsics("{source: model, error: {translation: [.nan, 0, 0]}}"),
     ("extrinsics.error",)),
    (_text(**{"jacobian: extrinsic": "jacobian: hand"}), ("jacobian",)),
    (BASE + "tracking: !Integral {gain: 0.01}\n", ("tracking",)),
])
def test_bad_input_is_refused_naming_the_field(text, words):
    with pytest.raises(ValueError) as info:
        arm_eye_to_hand.resolve(arm_eye_to_hand.load_scenario(data=text))
    for word in words:
        assert word in str(info.value), (word, str(info.value))


def test_the_recording_shows_the_fixed_camera_and_the_markers_path(tmp_path):
    if find_chromium() is None:
        pytest.skip("headless Chromium not found: `apt-get install -y chromium` "
                    "(Debian) to run this test; .ci/run installs it")
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(CASES["model"].replace("max_steps: 400", "max_steps: 30"))
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["status"] == "max_steps"
    report = meshcat_scene_report(tmp_path / "out" / "meshcat.html", timeout_s=300)
    nodes = report["nodes"]
    assert nodes["/camera/frustum"]["objects"] == ["LineSegments"]
    assert nodes["/markers/trajectory"]["objects"] == ["Line"]
    assert "/drake/visualizer/tool_markers/markers" in nodes
    roots = {clip["root"]: clip for clip in report["animation"]}
    tracks = {k["name"]: k for k in roots["markers"]["tracks"]}
    p = np.reshape(tracks[".position"]["values"], (-1, 3))
    assert np.linalg.norm(p[-1] - p[0]) > 0.01  # The markers moved.


def test_near_a_singular_J_the_twist_route_saturates_and_the_direct_law_does_not():
    text = (DIAGRAMS / "arm_eye_to_hand_near_singular.yaml").read_text()
    runs = {law: _run(text.replace("joint_law: direct", f"joint_law: {law}"))
            for law in ("twist", "direct")}
    for result in runs.values():
        assert result.summary["status"] == "converged"
    assert runs["twist"].trace["command_scale"].min() < 0.5
    np.testing.assert_array_equal(runs["direct"].trace["command_scale"], 1.0)
    dq = {law: np.linalg.norm(np.diff(result.trace[Q], axis=0), axis=1)
          for law, result in runs.items()}
    assert dq["twist"].sum() > 10 * dq["direct"].sum()
