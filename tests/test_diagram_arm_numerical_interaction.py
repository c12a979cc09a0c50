"""An L̂ learned from motion on the rendered arm (34.2.9, the end of 34.9): with
the intrinsics 20 % wrong and no depth, the joint-space Ĵ_s learned by probing and
Broyden's update brings the camera to the taught pose within 1 mm and 0.1°."""

import dataclasses

import numpy as np
import pytest

from drake_vs.diagrams import arm_ibvs
from drake_vs.loops import scheme_configs as sc
from fixtures_paths import DIAGRAMS

PROBING_PERIODS = 24  # ± along each of the 6 joints, each there and back.


def test_joint_space_broyden_converges_without_calibration():
    scenario = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_broyden_joint.yaml")
    assert scenario.joint_law == "estimated" and scenario.intrinsics_error == 0.2
    assert scenario.scheme.interaction == "broyden"
    result = arm_ibvs.simulate(scenario)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "converged", summary
    assert summary["final_pose_error_mm"] < 1.0
    assert summary["final_pose_error_deg"] < 0.1
    # Probing first, joint by joint: q moves ±0.01 rad and comes back.
    np.testing.assert_array_equal(trace["probing"][:PROBING_PERIODS], 1.0)
    q = trace[[f"q{i}" for i in range(1, 7)]]
    np.testing.assert_allclose(q[PROBING_PERIODS], q[0], atol=1e-12)
    np.testing.assert_allclose(np.abs(q[1] - q[0]).max(), 1e-2, rtol=1e-9)
    assert np.all(trace["margins_valid"] == 0.0)  # Ĵ_s has no image L_e to compare.


@pytest.mark.parametrize("fields, word", [
    (dict(joint_law="estimated"), "joint_law"),  # An analytic L̂: nothing to learn.
    (dict(joint_law="estimated", scheme=sc.IbvsPoints(
        interaction="broyden", numerical=sc.NumericalInteraction(initial="desired_pose"))),
     "joint_law"),  # Ĵ_s has no analytic start.
    (dict(joint_law="direct", scheme=sc.IbvsPoints(interaction="broyden")), "joint_law"),
])
def test_joint_space_estimation_refusals(fields, word):
    scenario = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml")
    with pytest.raises(ValueError, match=rf"^{word}: "):
        arm_ibvs.resolve(dataclasses.replace(scenario, **fields))
