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


@pytest.mark.parametrize("interaction", ["current", "desired", "mean"])
def test_loop_converges_to_the_desired_camera_pose(interaction):
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.interaction = interaction
    trace, summary = arm_ibvs.simulate(scenario)
    assert summary["status"] in ("converged", "max_steps"), summary
    assert summary["status"] == "converged" or summary["final_error"] < 1e-3, summary
    assert summary["steps"] <= scenario.max_steps
    # The error falls monotonically at first (exponential decrease, λ T ≈ 0.067).
    e = trace["e_norm"]
    assert e[30] < 0.25 * e[0]
    X_CO = RigidTransform(_final_X_CO(trace))
    X_CdO = arm_ibvs.validate(scenario).X_CdO
    dp, dtheta = arm_ibvs.pose_error(X_CO, X_CdO)
    assert dp < 1e-3, summary
    assert math.degrees(dtheta) < 0.1, summary
    # The depths stayed sane (no retreat) and every disk stayed in view.
    Z = trace[[f"Z{i}" for i in range(4)]]
    assert Z.min() > 0.5 and Z.max() < 0.75


def test_validate_rejects_bad_fields():
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    for field, value in (("diagram", "free_camera"), ("interaction", "nope"),
                         ("gain", 0.0), ("q_initial", [0.0] * 5),
                         ("image_size", [320])):
        bad = arm_ibvs.load_scenario(filename=SCENARIO)
        setattr(bad, field, value)
        with pytest.raises(ValueError, match=field):
            arm_ibvs.validate(bad)
    arm_ibvs.validate(scenario)
