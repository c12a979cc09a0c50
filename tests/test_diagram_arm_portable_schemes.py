"""A scheme written once runs on the arm from a YAML alone (polar IBVS of the
detected disks), and the arm follows a scheme either through the camera twist
(34.35) or through the direct joint-space law (34.38)."""

import json

import numpy as np
import pytest

from drake_vs.cli import main
from drake_vs.diagrams import arm_ibvs
from drake_vs.loops import scheme_configs
from fixtures_paths import DIAGRAMS

JOINTS = [f"q{i}" for i in range(1, 7)]


def test_polar_ibvs_runs_on_the_arm_from_its_yaml(tmp_path):
    assert main(["run", str(DIAGRAMS / "arm_ibvs_polar.yaml"), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["scheme"] == "ibvs_polar" and summary["status"] == "converged"
    # Measured: 152 steps, 0.0032 mm / 0.0046° (the camera pose from q).
    assert summary["final_pose_error_mm"] < 0.1
    assert summary["final_pose_error_deg"] < 0.05


@pytest.fixture(scope="module")
def demo_kinematic():
    scenario = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml")
    scenario.dynamics = "kinematic"
    return scenario


def test_direct_joint_law_equals_the_twist_law_on_a_six_dof_arm(demo_kinematic):
    # With J (6×6) invertible and L̂ (8×6) of full column rank, (L̂ J)⁺ = J⁻¹ L̂⁺:
    # q̇ = −λ Ĵ_s⁺ e (34.38) is J⁻¹ of the twist law's −λ L̂⁺ e (34.35).
    twist = arm_ibvs.simulate(demo_kinematic)
    demo_kinematic.joint_law = "direct"
    try:
        direct = arm_ibvs.simulate(demo_kinematic)
    finally:
        demo_kinematic.joint_law = "twist"
    assert direct.summary["joint_law"] == "direct"
    assert direct.summary["status"] == twist.summary["status"] == "converged"
    assert direct.summary["steps"] == twist.summary["steps"]
    np.testing.assert_allclose(direct.trace[JOINTS], twist.trace[JOINTS], atol=1e-9)
    assert np.abs(np.diff(direct.trace[JOINTS], axis=0)).max() > 1e-3  # It moved.


def test_direct_joint_law_needs_an_interaction_matrix(demo_kinematic):
    demo_kinematic.joint_law = "direct"
    demo_kinematic.scheme = scheme_configs.Partitioned()
    try:
        with pytest.raises(ValueError, match=r"^joint_law: 'direct' needs L̂"):
            arm_ibvs.resolve(demo_kinematic)
    finally:
        demo_kinematic.joint_law = "twist"
        demo_kinematic.scheme = scheme_configs.IbvsPoints()
