"""The eye-in-hand arm loop (diagrams/arm_ibvs.py) through a distorting lens:
the wrist camera's images pass a LensDistortionStage and the detector removes the
distortion with the same (calibrated) coefficients; the loop still reaches the
taught goal pose."""

import math

import numpy as np

from drake_vs.diagrams import arm_ibvs
from drake_vs.loops import scheme_configs as sc
from drake_vs.vision.distortion import LensDistortion
from fixtures_arm import camera_pose_from_q, pose_distance
from fixtures_paths import DIAGRAMS

SCENARIO = DIAGRAMS / "arm_ibvs.yaml"
Q = [f"q{i}" for i in range(1, 7)]
# A barrel lens: the start's disks, ~0.35 of the normalised radius out, are moved
# ~1 px by it at 320×240 (f ≈ 290 px), the image corners ~20 px.
LENS = LensDistortion(k1=-0.2, k2=0.02, p1=5e-4, p2=-5e-4, k3=0.0)


def _final_pose(lens):
    scenario = arm_ibvs.load_scenario(filename=SCENARIO)
    scenario.dynamics = "kinematic"
    scenario.scheme = sc.IbvsPoints(interaction="current")
    scenario.lens_distortion = lens
    built = arm_ibvs.build(scenario)
    assert built.diagram.HasSubsystemNamed("lens") == (not lens.is_identity())
    result = arm_ibvs.simulate(scenario, built=built)
    summary = result.summary
    assert summary["status"] == "converged", summary
    assert summary["final_pixel_error_rms"] < 0.3, summary
    # Through a plant of the test's own, not the loop's pose reader.
    X_CO = camera_pose_from_q(result.trace[Q][-1], scenario.X_WO.GetDeterministicValue())
    return X_CO, scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4(), summary


def test_arm_loop_through_a_distorting_lens_reaches_the_pose():
    # s* is taught through the same lens and both undistorted by the detector,
    # so the loop ends where the lens-free loop does: the lens's remaining
    # bias (its bending of each disk, ~0.03 px here) is the same at s and s*.
    X_CO, X_CdO, summary = _final_pose(LENS)
    dp, dtheta = pose_distance(X_CO, X_CdO)
    assert dp < 1e-3, summary
    X_CO_ideal, _, _ = _final_pose(LensDistortion())  # All zero: no stage.
    dp_ideal, dtheta_ideal = pose_distance(X_CO, X_CO_ideal)
    assert dp_ideal < 1e-4 and math.degrees(dtheta_ideal) < 0.01, (
        dp_ideal, math.degrees(dtheta_ideal))


def test_lens_distortion_field_is_validated_against_the_image():
    scenario = arm_ibvs.load_scenario(
        data=SCENARIO.read_text() + "lens_distortion: {k1: -0.2, p2: 0.001}\n")
    assert scenario.lens_distortion == LensDistortion(k1=-0.2, p2=0.001)
    arm_ibvs.resolve(scenario)
    scenario.fov_y_deg = 70.0  # k1 = −0.2 alone folds over before these corners.
    try:
        arm_ibvs.resolve(scenario)
    except ValueError as error:
        assert str(error).startswith("lens_distortion.k1:"), error
    else:
        raise AssertionError("a lens that folds over was accepted")
    assert np.all(LensDistortion().coefficients() == 0)
