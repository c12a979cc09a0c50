"""The kinematic eye-in-hand IBVS loop on the Viper 850 (diagrams/arm_ibvs.py):
rendered wrist camera → detector → L̂ → controller → joint-space mapper → q.
From a start turned ~35° about the optical axis and a few cm off, the loop reaches
the taught image, and the arm's camera pose (X_CO from q) reaches X_CO_desired."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform

from conftest import DIAGRAMS
from drake_vs.diagrams import arm_ibvs
from drake_vs.features.points import project_points
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.spatial import rotation_from_theta_u, theta_u_from_rotation

SCENARIO = DIAGRAMS / "arm_ibvs.yaml"


def _final_X_CO(trace):
    X = np.eye(4)
    X[:3, 3] = [trace[f"X_CO_{c}"][-1] for c in "xyz"]
    X[:3, :3] = rotation_from_theta_u(np.array([trace[f"X_CO_tu{c}"][-1] for c in "xyz"]))
    return X


def test_scenario_start_sees_all_disks_turned_about_the_optical_axis():
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    r = arm_ibvs.validate(scenario)
    diagram, info = arm_ibvs.build(scenario)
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
    camera = info["camera"]
    pixel_error = (s - s_model).reshape(-1, 2) * [camera.focal_x, camera.focal_y]
    assert np.abs(pixel_error).max() < 0.5
    # Teach by showing: s* is what the model projects at X_CO_desired, to < 0.5 px,
    # and Z* the disk faces' depth there (~0.5 mm in front of the plate).
    s_desired, Z_desired = project_points(r.X_CdO.GetAsMatrix4(), TARGET_POINTS_O)
    pixel_error = (info["s_star"] - s_desired).reshape(-1, 2) * [camera.focal_x,
                                                                 camera.focal_y]
    assert np.abs(pixel_error).max() < 0.5
    np.testing.assert_allclose(info["Z_star"], Z_desired, atol=3e-3)


def _assert_reaches_the_goal(scenario, trace, summary):
    """The issue's bar: < 0.3 px RMS in the image, < 1 mm / 0.1° for the camera
    pose from the arm's q (not from the detector)."""
    assert summary["status"] in ("converged", "max_steps"), summary
    assert summary["final_pixel_error_rms"] < 0.3, summary
    assert summary["final_pose_error_mm"] < 1.0, summary
    assert summary["final_pose_error_deg"] < 0.1, summary
    # Independently of the summary: the last q through the plant's kinematics.
    X_CO = RigidTransform(_final_X_CO(trace))
    dp, dtheta = arm_ibvs.pose_error(X_CO, arm_ibvs.validate(scenario).X_CdO)
    assert dp < 1e-3 and math.degrees(dtheta) < 0.1


@pytest.mark.parametrize("interaction, depth", [
    ("current", "measured"), ("desired", "measured"), ("mean", "measured"),
    ("current", "desired"), ("mean", "desired")])
def test_loop_converges_to_the_desired_camera_pose(interaction, depth):
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics = "kinematic"
    scenario.interaction, scenario.depth = interaction, depth
    trace, summary = arm_ibvs.simulate(scenario)
    assert summary["steps"] <= scenario.max_steps
    _assert_reaches_the_goal(scenario, trace, summary)
    # The error falls monotonically at first (exponential decrease, λ T ≈ 0.1).
    e = trace["e_norm"]
    assert e[30] < 0.25 * e[0]
    # The depths stayed sane (no retreat) and every disk stayed in view.
    Z = trace[[f"Z{i}" for i in range(4)]]
    assert Z.min() > 0.5 and Z.max() < 0.75
    # The trace carries the joints and the pixel error, consistent with the rest.
    assert trace["pixel_error_rms"][0] > 20 * trace["pixel_error_rms"][-1]
    np.testing.assert_allclose(
        [trace[f"q{i}"][0] for i in range(1, 7)], scenario.q_initial, atol=1e-12)


@pytest.mark.parametrize("interaction", ["current", "desired", "mean"])
def test_dynamic_arm_converges_like_the_kinematic_one(interaction):
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics, scenario.interaction = "dynamic", interaction
    trace, summary = arm_ibvs.simulate(scenario)
    _assert_reaches_the_goal(scenario, trace, summary)
    assert summary["status"] == "converged"


@pytest.mark.parametrize("interaction, error", [
    ("current", 0.05), ("desired", -0.05), ("mean", 0.05)])
def test_miscalibrated_intrinsics_with_taught_features_still_reach_the_pose(
        interaction, error):
    # 34.7: s* taught through the same wrong intrinsics — the error vanishes where
    # the image matches, wherever the calibration is off.
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics, scenario.interaction = "kinematic", interaction
    scenario.intrinsics_error = error
    trace, summary = arm_ibvs.simulate(scenario)
    _assert_reaches_the_goal(scenario, trace, summary)


def test_miscalibrated_intrinsics_with_model_features_end_off_the_pose():
    # The contrast that makes the test above mean something: s* projected through
    # the model, 5 % wrong intrinsics — the image converges, the pose does not.
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics = "kinematic"
    scenario.intrinsics_error, scenario.desired_features = 0.05, "model"
    trace, summary = arm_ibvs.simulate(scenario)
    assert summary["final_error"] < 1e-3
    assert summary["final_pose_error_mm"] > 5.0, summary


def test_validate_rejects_bad_fields():
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    for field, value in (("diagram", "free_camera"), ("interaction", "nope"),
                         ("gain", 0.0), ("q_initial", [0.0] * 5),
                         ("image_size", [320]), ("dynamics", "floating"),
                         ("depth", "sonar"), ("desired_features", "guess"),
                         ("intrinsics_error", 0.7), ("time_step", -1e-3),
                         ("position_limit_time_constant", 0.01)):
        bad = arm_ibvs.load_scenario(filename=SCENARIO)
        setattr(bad, field, value)
        with pytest.raises(ValueError, match=field):
            arm_ibvs.validate(bad)
    arm_ibvs.validate(scenario)
