"""Faults in the rendered arm loop (diagrams/arm_ibvs.py, kinematic, 320×240):
disks leaving the view, a goal beyond a joint limit, a goal beyond the arm's reach
(the elbow singularity). None may raise, give NaN, or exceed a limit."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import DiagramBuilder

from drake_vs.control.status import ServoStatus
from drake_vs.diagrams import arm_ibvs
from drake_vs.loops import scheme_configs as sc
from drake_vs.scenes.arm import (
    VIPER850_POSITION_LOWER,
    VIPER850_POSITION_UPPER,
    VIPER850_Q_READY,
)
from drake_vs.scenes.arm_station import POSITION_LIMIT_MARGIN, AddArmStation
from drake_vs.scenes.camera_ik import solve_camera_ik
from fixtures_paths import DIAGRAMS

SCENARIO = DIAGRAMS / "arm_ibvs.yaml"
Q = [f"q{i}" for i in range(1, 7)]
V = ["vx", "vy", "vz", "wx", "wy", "wz"]


def _scenario(**fields):
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics = "kinematic"
    for name, value in fields.items():
        setattr(scenario, name, value)
    return scenario


def _pose(name, translation, rpy_deg):
    return arm_ibvs.load_scenario(data=(
        f"{{{name}: {{translation: {[float(v) for v in translation]}, "
        f"rotation: !Rpy {{deg: {list(rpy_deg)}}}}}}}"))


def _within_limits(q):
    lower = np.array(VIPER850_POSITION_LOWER)
    upper = np.array(VIPER850_POSITION_UPPER)
    return np.all(q >= lower - 1e-12) and np.all(q <= upper + 1e-12)


def test_disks_leaving_the_view_stop_the_arm():
    # L̂ = L(s*) from a 120° turn about the optical axis toward a close goal: the
    # image points swing outward and leave the image (34.2.3's caveat for L̂*).
    q = np.array(VIPER850_Q_READY)
    q[5] += math.radians(120)
    scenario = _scenario(
        scheme=sc.IbvsPoints(interaction="desired"), q_initial=list(q), max_steps=40,
        X_CO_desired=_pose("X_CO_desired", [0, 0, 0.35], [180, 0, 0]).X_CO_desired)
    result = arm_ibvs.simulate(scenario, stop_when_lost=False)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "features_lost"
    lost = np.flatnonzero(trace["status"] == ServoStatus.FEATURES_LOST)
    assert 0 < lost[0] < 30
    assert np.all(trace["status"][lost[0]:] == ServoStatus.FEATURES_LOST)
    # Before: the arm moved; from the loss on: zero command, the arm stays put.
    assert np.abs(trace[V][lost[0] - 1]).max() > 1e-3
    assert np.all(trace[V][lost[0]:] == 0.0)
    q_trace = trace[Q]
    assert np.abs(q_trace[lost[0]:] - q_trace[lost[0]]).max() < 1e-12
    assert np.all(np.isfinite(trace.data))


def test_goal_beyond_a_joint_limit_ends_the_run_with_joint_limit():
    # The same start with q6 one turn lower (−325°) and a goal 10° further round
    # the optical axis: reaching it would take q6 to −370°, past the −360° limit.
    scenario = _scenario(max_steps=150)
    q = np.array(scenario.q_initial)
    q[5] -= 2 * math.pi
    scenario.q_initial = list(q)
    scenario.X_CO_desired = _pose("X_CO_desired", [0, 0, 0.55], [180, 0, 10]).X_CO_desired
    taught = arm_ibvs.teach(scenario)
    assert math.degrees(taught.q_desired[5]) < -365  # The goal is past the limit.
    built = arm_ibvs.build(scenario, taught=taught)
    assert built.setup.taught is taught
    result = arm_ibvs.simulate(scenario, built=built)
    trace, summary = result.trace, result.summary
    np.testing.assert_array_equal(summary["q_desired"], taught.q_desired)
    q_trace = trace[Q]
    assert all(_within_limits(row) for row in q_trace)
    # The arm went to the limit, less the command's margin, and stopped there
    # rather than stopping early; the run says so once ‖e‖ has stalled for the
    # JointLimitStop window, long before max_steps.
    lower = VIPER850_POSITION_LOWER[5] + POSITION_LIMIT_MARGIN
    assert abs(q_trace[-1, 5] - lower) < math.radians(0.05)
    assert q_trace[:, 5].min() >= lower - 1e-12
    assert summary["status"] == "joint_limit", summary
    assert summary["message"].startswith("q6 held at its limit")
    assert summary["steps"] < 100
    e = trace["e_norm"]
    window = scenario.joint_limit.window_steps
    assert e[-1] > (1 - scenario.joint_limit.min_decrease) * e[-1 - window]
    assert trace["limited_joint"][-1] == 6 and trace["command_scale"][-1] < 1
    assert np.all(np.isfinite(trace.data))


def _far_plate_scenario(**fields):
    """The plate 0.85 m out, seen obliquely from a reachable start; the goal right
    above it at 0.45 m is beyond reach, so the loop stretches the arm into its
    elbow singularity (q3 → 90°, forearm in line with the upper arm)."""
    X_WO = RigidTransform(RollPitchYaw(0, 0, math.pi), [0.85, 0, 0.005])
    eye, target = np.array([0.55, 0.0, 0.60]), X_WO.translation()
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross([0.0, 1.0, 0.0], z)
    X_WC = RigidTransform(RotationMatrix(np.column_stack([x, np.cross(z, x), z])), eye)
    station = AddArmStation(DiagramBuilder(), X_WO=X_WO, q_initial=VIPER850_Q_READY)
    q_initial = solve_camera_ik(station.plant, station.arm, station.camera_frame,
                                station.plate_frame, X_WC.inverse() @ X_WO,
                                VIPER850_Q_READY)
    return _scenario(
        q_initial=list(q_initial), desired_features="model", max_steps=120,
        X_WO=_pose("X_WO", target, [0, 0, 180]).X_WO,
        X_CO_desired=_pose("X_CO_desired", [0, 0, 0.45], [180, 0, 0]).X_CO_desired,
        **fields)


@pytest.mark.parametrize("damped", [False, True])
def test_unreachable_goal_through_the_elbow_singularity_stays_bounded(damped):
    scenario = _far_plate_scenario(
        damping=0.05 if damped else 0.0, singular_threshold=0.05 if damped else 0.0)
    built = arm_ibvs.build(scenario)
    assert built.setup.taught.q_desired is None  # Unreachable: IK does not converge.
    result = arm_ibvs.simulate(scenario, built=built)
    trace, summary = result.trace, result.summary
    assert summary["q_desired"] is None
    assert summary["status"] == "max_steps"
    assert np.all(np.isfinite(trace.data))
    q_trace = trace[Q]
    qdot = np.diff(q_trace, axis=0) / scenario.period
    limits = np.array([5.7, 5.2, 6.5, 6.5, 6.5, 10.5])  # models/viper850.urdf
    assert np.all(np.abs(qdot) <= limits * (1 + 1e-9))
    q3 = np.degrees(q_trace[:, 2])
    if damped:
        # Damping keeps the arm off the singularity, and slow near it.
        assert q3.min() > 95
        assert np.abs(qdot[-30:]).max() < 0.1
    else:
        # Undamped it runs into the singularity at the joint's velocity limit,
        # and no further: the uniform scaling bounds q̇ there.
        assert q3.min() < 92
        assert np.abs(qdot[:, 2]).max() == pytest.approx(limits[2], rel=1e-6)
