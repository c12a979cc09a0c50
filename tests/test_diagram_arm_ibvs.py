"""The kinematic eye-in-hand IBVS loop on the Viper 850 (diagrams/arm_ibvs.py):
rendered wrist camera → detector → L̂ → controller → joint-space mapper → q.
From a start turned ~35° about the optical axis and a few cm off, the loop reaches
the taught image, and the arm's camera pose (X_CO from q) reaches X_CO_desired."""

import math
import re

import numpy as np
import pytest

from drake_vs.diagrams import arm_ibvs
from drake_vs.features.points import project_points
from drake_vs.loops import scheme_configs as sc
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.spatial import rotation_from_theta_u, theta_u_from_rotation
from fixtures_arm import camera_pose_from_q, pose_distance
from fixtures_paths import DIAGRAMS

SCENARIO = DIAGRAMS / "arm_ibvs.yaml"
Q = [f"q{i}" for i in range(1, 7)]


def _trace_X_CO(trace, row):
    """The X_CO the trace recorded at ``row`` (from the loop's own pose reader)."""
    X = np.eye(4)
    X[:3, 3] = [trace[f"X_CO_{c}"][row] for c in "xyz"]
    X[:3, :3] = rotation_from_theta_u(np.array([trace[f"X_CO_tu{c}"][row] for c in "xyz"]))
    return X


def _simulate(scenario):
    result = arm_ibvs.simulate(scenario)
    return result.trace, result.summary


def test_scenario_start_sees_all_disks_turned_about_the_optical_axis():
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    r = arm_ibvs.resolve(scenario)
    built = arm_ibvs.build(scenario)
    diagram = built.diagram
    context = diagram.CreateDefaultContext()
    assert np.all(diagram.GetOutputPort("visibility").Eval(context) == 1)
    X_CO = diagram.GetOutputPort("X_CO").Eval(context)
    # The start differs from the goal mostly by a 30–45° turn about the optical axis.
    dR = X_CO.rotation().multiply(r.X_CdO.rotation().inverse()).matrix()
    tu = theta_u_from_rotation(dR)
    assert 30 <= math.degrees(abs(tu[2])) <= 45
    assert 0.02 < np.linalg.norm(X_CO.translation() - r.X_CdO.translation()) < 0.2
    # The camera on link6 renders what the plant's X_CO projects (mounting check).
    s_model, _ = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    s = diagram.GetOutputPort("features").Eval(context)
    camera = built.camera
    pixel_error = (s - s_model).reshape(-1, 2) * [camera.focal_x, camera.focal_y]
    assert np.abs(pixel_error).max() < 0.5
    # Teach by showing: s* is what the model projects at X_CO_desired, to < 0.5 px,
    # and Z* the disk faces' depth there (~0.5 mm in front of the plate).
    s_desired, Z_desired = project_points(r.X_CdO.GetAsMatrix4(), TARGET_POINTS_O)
    pixel_error = (built.goal.s_star - s_desired).reshape(-1, 2) * [camera.focal_x,
                                                                    camera.focal_y]
    assert np.abs(pixel_error).max() < 0.5
    np.testing.assert_allclose(built.goal.Z_star, Z_desired, atol=3e-3)
    # The plant's X_CO at the start is the independent kinematics' at q_initial,
    # and the arm taught at q_desired sees the plate at X_CO_desired.
    np.testing.assert_allclose(X_CO.GetAsMatrix4(),
                               camera_pose_from_q(r.q_initial, r.X_WO), atol=1e-12)
    q_desired = built.setup.taught.q_desired
    dp, dtheta = pose_distance(camera_pose_from_q(q_desired, r.X_WO),
                               r.X_CdO.GetAsMatrix4())
    assert dp < 1e-9 and dtheta < 1e-9
    np.testing.assert_allclose(built.goal.Z_initial,
                               diagram.GetOutputPort("depths").Eval(context), atol=1e-12)
    assert built.X_CdO.IsExactlyEqualTo(r.X_CdO)


def _assert_reaches_the_goal(scenario, trace, summary):
    """The issue's bar: < 0.3 px RMS in the image, < 1 mm / 0.1° for the camera
    pose from the arm's q (not from the detector)."""
    assert summary["status"] in ("converged", "max_steps"), summary
    assert summary["final_pixel_error_rms"] < 0.3, summary
    assert summary["final_pose_error_mm"] < 1.0, summary
    assert summary["final_pose_error_deg"] < 0.1, summary
    # Independently of the summary: the last q through a plant of the test's own,
    # against X_CO_desired as the YAML gives it.
    q_final = trace[Q][-1]
    np.testing.assert_array_equal(summary["q_final"], q_final)
    X_CO = camera_pose_from_q(q_final, scenario.X_WO.GetDeterministicValue())
    X_CdO = scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4()
    dp, dtheta = pose_distance(X_CO, X_CdO)
    assert dp < 1e-3 and math.degrees(dtheta) < 0.1
    # The summary and the trace's pose agree with it.
    assert summary["final_pose_error_mm"] == pytest.approx(1e3 * dp, abs=1e-6)
    assert summary["final_pose_error_deg"] == pytest.approx(math.degrees(dtheta),
                                                            abs=1e-6)
    np.testing.assert_allclose(_trace_X_CO(trace, -1), X_CO, atol=1e-9)


@pytest.mark.parametrize("interaction, depth", [
    ("current", "measured"), ("desired", "measured"), ("mean", "measured"),
    ("current", "desired"), ("mean", "desired")])
def test_loop_converges_to_the_desired_camera_pose(interaction, depth):
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics = "kinematic"
    scenario.scheme = sc.IbvsPoints(interaction=interaction, depth=depth)
    trace, summary = _simulate(scenario)
    assert summary["steps"] <= scenario.max_steps
    assert (summary["scheme"], summary["interaction"]) == ("ibvs_points", interaction)
    assert summary["dynamics"] == "kinematic"
    _assert_reaches_the_goal(scenario, trace, summary)
    # The error falls monotonically at first (exponential decrease, λ T ≈ 0.1).
    e = trace["e_norm"]
    assert e[30] < 0.25 * e[0]
    # The depths stayed sane (no retreat) and every disk stayed in view.
    Z = trace[[f"Z{i}" for i in range(4)]]
    assert Z.min() > 0.5 and Z.max() < 0.75
    assert (summary["min_depth"], summary["max_depth"]) == (Z.min(), Z.max())
    # The trace carries the joints and the pixel error, consistent with the rest.
    assert trace["pixel_error_rms"][0] > 20 * trace["pixel_error_rms"][-1]
    np.testing.assert_allclose(
        [trace[f"q{i}"][0] for i in range(1, 7)], scenario.q_initial, atol=1e-12)


@pytest.mark.parametrize("interaction", ["current", "desired", "mean"])
def test_dynamic_arm_converges_like_the_kinematic_one(interaction):
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    assert scenario.dynamics == "dynamic"  # As shipped: the demo.
    scenario.scheme = sc.IbvsPoints(interaction=interaction)
    trace, summary = _simulate(scenario)
    _assert_reaches_the_goal(scenario, trace, summary)
    assert summary["status"] == "converged"
    assert (summary["dynamics"], summary["interaction"]) == ("dynamic", interaction)


@pytest.mark.parametrize("interaction, error", [
    ("current", 0.05), ("desired", -0.05), ("mean", 0.05)])
def test_miscalibrated_intrinsics_with_taught_features_still_reach_the_pose(
        interaction, error):
    # 34.7: s* taught through the same wrong intrinsics — the error vanishes where
    # the image matches, wherever the calibration is off.
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics = "kinematic"
    scenario.scheme = sc.IbvsPoints(interaction=interaction)
    scenario.intrinsics_error = error
    trace, summary = _simulate(scenario)
    assert summary["intrinsics_error"] == error
    _assert_reaches_the_goal(scenario, trace, summary)


def test_miscalibrated_intrinsics_with_model_features_end_off_the_pose():
    # The contrast that makes the test above mean something: s* projected through
    # the model, 5 % wrong intrinsics — the image converges, the pose does not.
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics = "kinematic"
    scenario.intrinsics_error, scenario.desired_features = 0.05, "model"
    trace, summary = _simulate(scenario)
    assert summary["final_error"] < 1e-3
    assert summary["final_pose_error_mm"] > 5.0, summary
    # The same through the test's own kinematics.
    dp, _ = pose_distance(
        camera_pose_from_q(trace[Q][-1], scenario.X_WO.GetDeterministicValue()),
        scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4())
    assert dp > 5e-3


def test_resolve_rejects_bad_fields():
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    for field, value, named in (
            ("diagram", "free_camera", "diagram"),
            ("scheme", sc.IbvsPoints(interaction="nope"), "scheme.interaction"),
            ("gain", 0.0, "gain"), ("q_initial", [0.0] * 5, "q_initial"),
            ("image_size", [320], "image_size"), ("dynamics", "floating", "dynamics"),
            ("scheme", sc.IbvsPoints(depth="sonar"), "scheme.depth"),
            ("scheme", sc.Partitioned(gain_wz=0.0), "scheme.gain_wz"),
            ("desired_features", "guess", "desired_features"),
            ("intrinsics_error", 0.7, "intrinsics_error"),
            ("time_step", -1e-3, "time_step"),
            ("position_limit_time_constant", 0.01, "position_limit_time_constant")):
        bad = arm_ibvs.load_scenario(filename=SCENARIO)
        setattr(bad, field, value)
        with pytest.raises(ValueError, match=re.escape(named)):
            arm_ibvs.resolve(bad)
    setup = arm_ibvs.resolve(scenario)
    np.testing.assert_array_equal(setup.q_initial, scenario.q_initial)
    assert setup.X_WO.IsExactlyEqualTo(scenario.X_WO.GetDeterministicValue())
    assert setup.camera_config.width == 320 and setup.camera.width == 320


@pytest.mark.parametrize("old, new, named", [
    ("scheme: !IbvsPoints {interaction: current}", "interaction: current", "interaction"),
    ("scheme: !IbvsPoints {interaction: current}",
     "scheme: !IbvsPoints {}\ndepth: desired", "depth"),
    ("scheme: !IbvsPoints {interaction: current}", "scheme: ibvs_points", "scheme"),
    ("scheme: !IbvsPoints {interaction: current}", "scheme: hybrid_25d", "scheme"),
    ("scheme: !IbvsPoints {interaction: current}", "scheme: !Foo {}", "scheme"),
])
def test_old_style_scheme_yaml_is_refused(old, new, named):
    text = SCENARIO.read_text()
    assert old in text
    with pytest.raises(ValueError, match=rf"\b{named}\b") as info:
        arm_ibvs.load_scenario(data=text.replace(old, new))
    assert "scheme" in str(info.value)
