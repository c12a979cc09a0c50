"""Other schemes on the rendered arm, from images alone (34.3, 34.6, 34.7): PBVS
with the pose estimated by PnP from the detected disks, and 2.5-D servoing from
the homography; and the shipped arm YAMLs of those schemes, run as they are."""

import math

import numpy as np
import pytest

from drake_vs.diagrams import arm_ibvs
from drake_vs.loops import scheme_configs as sc
from fixtures_arm import camera_pose_from_q, pose_distance
from fixtures_paths import DIAGRAMS

SCENARIO = DIAGRAMS / "arm_ibvs.yaml"
Q = [f"q{i}" for i in range(1, 7)]


def _run(**fields):
    """The demo on the kinematic arm for 200 steps, with ``fields`` changed;
    returns (trace, summary)."""
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics, scenario.max_steps = "kinematic", 200
    for name, value in fields.items():
        setattr(scenario, name, value)
    result = arm_ibvs.simulate(scenario)
    assert result.summary["scheme"] == scenario.scheme.name
    return result.trace, result.summary


def _pose_error_from_q(scenario, trace):
    """(mm, deg) of the final camera pose, from the last q through the test's own
    plant, against the YAML's X_CO_desired."""
    X_CO = camera_pose_from_q(trace[Q][-1], scenario.X_WO.GetDeterministicValue())
    dp, dtheta = pose_distance(
        X_CO, scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4())
    return 1e3 * dp, math.degrees(dtheta)


@pytest.mark.parametrize("scheme", [sc.PbvsCto(), sc.PbvsCstarTc()], ids=lambda s: s.name)
def test_pbvs_from_images_reaches_the_pose_up_to_the_centroid_bias(scheme):
    trace, summary = _run(scheme=scheme, desired_features="model")
    assert summary["status"] in ("converged", "max_steps")
    assert summary["interaction"] is None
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
    _, biased = _run(scheme=sc.PbvsCto(), desired_features="model",
                     intrinsics_error=0.05)
    _, taught_pbvs = _run(scheme=sc.PbvsCto(), desired_features="taught",
                          intrinsics_error=0.05)
    _, taught_ibvs = _run(scheme=sc.IbvsPoints(interaction="current"),
                          intrinsics_error=0.05)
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
    trace, summary = _run(scheme=sc.Hybrid25dHomography(),
                          intrinsics_error=intrinsics_error)
    assert summary["status"] == "converged"
    assert summary["final_pixel_error_rms"] < 0.3
    assert summary["final_pose_error_mm"] < 0.1
    assert summary["final_pose_error_deg"] < 0.05
    assert trace["status"][0] == 0  # The homography was valid from the start.


# The shipped arm YAMLs of these schemes, as they are (the dynamic arm), against
# what they gave before the scheme configs (measured: arm_pbvs_cto 300 steps,
# ‖e‖ 5.4e-4, 1.44 mm / 0.051°, PnP's toggling keeping it from converging;
# arm_hybrid_25d converged in 169 steps, 0.0035 mm / 0.0020°), and since the
# motors' reflected inertia (0.05 kg·m² a joint) slowed the dynamic arm: 300
# steps, ‖e‖ 6.3e-4, 1.44 mm / 0.052°; converged in 189 steps, 0.0043 mm /
# 0.0017°.
SHIPPED = {
    "arm_pbvs_cto.yaml": dict(
        scheme="pbvs_cto", status="max_steps", steps=(300, 300), final_error=3e-3,
        pose_mm=3.0, pose_deg=0.2),
    "arm_hybrid_25d.yaml": dict(
        scheme="hybrid_25d_homography", status="converged", steps=(187, 191),
        final_error=1e-6, pose_mm=0.1, pose_deg=0.05),
}


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_arm_yaml_runs_as_before(name):
    expected = SHIPPED[name]
    scenario = arm_ibvs.load_scenario(filename=DIAGRAMS / name)
    assert scenario.dynamics == "dynamic" and scenario.max_steps == 300
    result = arm_ibvs.simulate(scenario)
    trace, summary = result.trace, result.summary
    assert summary["scheme"] == expected["scheme"], summary
    assert summary["interaction"] is None and summary["dynamics"] == "dynamic"
    assert summary["status"] == expected["status"], summary
    low, high = expected["steps"]
    assert low <= summary["steps"] <= high, summary
    assert summary["steps"] == len(trace)
    assert summary["final_error"] < expected["final_error"], summary
    assert summary["final_pose_error_mm"] < expected["pose_mm"], summary
    assert summary["final_pose_error_deg"] < expected["pose_deg"], summary
    # The same pose error from the last q through the test's own kinematics.
    mm, deg = _pose_error_from_q(scenario, trace)
    assert mm == pytest.approx(summary["final_pose_error_mm"], abs=1e-6)
    assert deg == pytest.approx(summary["final_pose_error_deg"], abs=1e-6)
    # Every disk stayed in view at a sane depth, and the run stayed finite.
    assert np.all(np.isfinite(trace.data))
    Z = trace[trace.columns_with_prefix("Z")]
    assert (summary["min_depth"], summary["max_depth"]) == (Z.min(), Z.max())
    assert 0.5 < Z.min() and Z.max() < 0.75


def test_the_lqg_law_runs_on_the_rendered_arm_and_converges():
    # arm_lqg.yaml: the demo with law: !Lqg (34.5.1) on the dynamic arm.
    scenario = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_lqg.yaml")
    assert type(scenario.law).__name__ == "Lqg" and scenario.dynamics == "dynamic"
    summary = arm_ibvs.simulate(scenario).summary
    assert summary["status"] == "converged", summary
    assert summary["final_pose_error_mm"] < 1.0 and summary["final_pose_error_deg"] < 0.1
    assert summary["gain_solves"] >= 1
