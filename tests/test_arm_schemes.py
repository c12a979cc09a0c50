"""Other schemes on the rendered arm, from images alone (34.3, 34.6, 34.7): PBVS
with the pose estimated by PnP from the detected disks."""

import pytest

from conftest import DIAGRAMS
from drake_vs.diagrams import arm_ibvs

SCENARIO = DIAGRAMS / "arm_ibvs.yaml"


def _run(**fields):
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics, scenario.max_steps = "kinematic", 200
    for name, value in fields.items():
        setattr(scenario, name, value)
    return arm_ibvs.simulate(scenario)


@pytest.mark.parametrize("scheme", ["pbvs_cto", "pbvs_cstar_tc"])
def test_pbvs_from_images_reaches_the_pose_up_to_the_centroid_bias(scheme):
    trace, summary = _run(scheme=scheme, desired_features="model")
    assert summary["status"] in ("converged", "max_steps")
    # The estimated pose reaches X_CO_desired to the noise floor of PnP on a
    # 320×240 rendering: near the goal the estimate toggles as edge pixels of the
    # disks flip (a 3-step cycle of ‖e‖ between 2e-4 and 1.7e-3, from 0.72).
    assert summary["final_error"] < 3e-3
    # The true pose is off by what the disks' perspective centroid bias (~0.3 px,
    # drake_vs.vision.disks) does to PnP: millimetres, not centimetres.
    assert summary["final_pose_error_mm"] < 3.0
    assert summary["final_pose_error_deg"] < 0.2
    assert trace["pixel_error_rms"][-1] < 0.5


def test_miscalibration_biases_pbvs_but_not_taught_features():
    # 34.3 / 34.7: 5 % wrong intrinsics — PBVS toward the model's desired pose
    # ends biased; PBVS toward the pose estimated from the taught image (the same
    # bias at both ends) and IBVS with taught s* do not.
    _, biased = _run(scheme="pbvs_cto", desired_features="model", intrinsics_error=0.05)
    _, taught_pbvs = _run(scheme="pbvs_cto", desired_features="taught",
                          intrinsics_error=0.05)
    _, taught_ibvs = _run(scheme="ibvs_points", intrinsics_error=0.05)
    assert biased["final_error"] < 3e-3
    assert biased["final_pose_error_mm"] > 10.0
    for summary in (taught_pbvs, taught_ibvs):
        assert summary["status"] == "converged"
        assert summary["final_pose_error_mm"] < 0.1
        assert summary["final_pose_error_deg"] < 0.05


@pytest.mark.parametrize("intrinsics_error", [0.0, 0.05])
def test_hybrid_25d_from_the_homography_reaches_the_pose(intrinsics_error):
    # 34.4.1 with ᶜ*R_c and ρ_Z from the homography of the detected disks (34.6):
    # no pose estimation, no model but the plate's normal — and, the desired image
    # being taught, no bias from 5 % wrong intrinsics either.
    trace, summary = _run(scheme="hybrid_25d", intrinsics_error=intrinsics_error)
    assert summary["status"] == "converged"
    assert summary["final_pixel_error_rms"] < 0.3
    assert summary["final_pose_error_mm"] < 0.1
    assert summary["final_pose_error_deg"] < 0.05
    assert trace["status"][0] == 0  # The homography was valid from the start.
