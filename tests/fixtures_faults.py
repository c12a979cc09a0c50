"""The short kinematic arm_ibvs runs that the fault tests share, and their
independent checks: the summary's final pose error against the arm's own
kinematics (fixtures_arm), the disks projected from q."""

import functools
import math

import numpy as np
import pytest

from drake_vs.diagrams import arm_ibvs
from drake_vs.loops import ArmFaults
from drake_vs.scenes.arm import TARGET_POINTS_O
from fixtures_arm import camera_pose_from_q, pose_distance
from fixtures_paths import DIAGRAMS

S = [f"s{i}" for i in range(8)]
Q = [f"q{i}" for i in range(1, 7)]
V = ["vx", "vy", "vz", "wx", "wy", "wz"]
GAIN_PERIOD = 3.0 / 30.0  # λT of arm_ibvs.yaml.


def fault_scenario(max_steps=150, stop_error=1e-3, **faults):
    scenario = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml")
    scenario.dynamics = "kinematic"
    scenario.max_steps = max_steps
    scenario.stop_error = stop_error
    scenario.faults = ArmFaults(**faults)
    return scenario


@functools.lru_cache(maxsize=None)
def fault_run(**faults):
    scenario = fault_scenario(**faults)
    return scenario, arm_ibvs.simulate(scenario)


def columns(trace, names):
    return np.column_stack([trace[name] for name in names])


def check_summary_pose_error(scenario, result):
    """The summary's final pose error is the plant's camera pose at the final q
    against X_CO_desired."""
    q_final = columns(result.trace, Q)[-1]
    X_CO = camera_pose_from_q(q_final, scenario.X_WO.GetDeterministicValue())
    distance, angle = pose_distance(
        X_CO, scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4())
    assert result.summary["final_pose_error_mm"] == pytest.approx(1e3 * distance,
                                                                  abs=1e-6)
    assert result.summary["final_pose_error_deg"] == pytest.approx(math.degrees(angle),
                                                                   abs=1e-6)
    assert np.all(np.isfinite(columns(result.trace, V)))


def projected(q, scenario):
    """The disks' centres projected (normalised) from the camera pose at q."""
    X = camera_pose_from_q(q, scenario.X_WO.GetDeterministicValue())
    p = TARGET_POINTS_O @ X[:3, :3].T + X[:3, 3]
    return (p[:, :2] / p[:, 2:]).ravel()
