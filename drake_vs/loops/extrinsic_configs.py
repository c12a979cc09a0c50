"""How a joint-space law knows where its camera is (34.9): the true pose from the
model, or one calibrated from a few arm poses (rendered, detected, PnP, then
OpenCV's hand–eye solvers), either with a deliberate error on top (a coarse
guess). ``camera_mount:`` on the eye-in-hand arm (ᴺX_C on the flange),
``extrinsics:`` on the eye-to-hand arm (ᶜX_0 of the fixed camera)."""

import dataclasses

from pydrake.common.schema import Transform

from drake_vs.checks import check_choice, check_integer, check_range, check_transform

__all__ = ["EXTRINSIC_SOURCES", "Extrinsics", "MAX_CALIBRATION_POSES"]

EXTRINSIC_SOURCES = ("model", "calibrated")
# Calibration renders and detects one image a pose (~15 ms at 320×240 here) and
# OpenCV's solvers are linear in the poses: 200 is seconds, and beyond ~40 the
# estimate stops improving at the detector's noise.
MAX_CALIBRATION_POSES = 200


@dataclasses.dataclass
class Extrinsics:
    """The camera pose the law uses.

    ``source``: "model" (the true pose, from the model) or "calibrated" (from
    ``calibration_poses`` ≥ 3 arm poses, each joint turned by up to
    ``calibration_spread_deg`` from the goal's q with seed ``seed``; a pose whose
    markers are not all seen is skipped). ``error`` is then applied on top, in
    the camera frame: the law's pose is the calibrated or true one with the
    camera moved by ``error`` (a Transform: 10° and 5 cm make a coarse guess).
    """

    source: str = "model"
    error: Transform = dataclasses.field(default_factory=Transform)
    calibration_poses: int = 12
    calibration_spread_deg: float = 10.0
    seed: int = 0

    def Validate(self, prefix):
        check_choice(f"{prefix}.source", self.source, EXTRINSIC_SOURCES)
        check_transform(f"{prefix}.error", self.error)
        check_integer(f"{prefix}.calibration_poses", self.calibration_poses, minimum=3,
                      maximum=MAX_CALIBRATION_POSES)
        check_range(f"{prefix}.calibration_spread_deg", self.calibration_spread_deg,
                    above=0.0, at_most=45.0, unit="°",
                    why="enough rotation for a unique solution, the markers in view")
        check_integer(f"{prefix}.seed", self.seed, minimum=0, maximum=2**63 - 1)

    @property
    def is_exact(self):
        """The true pose with no error: the law uses the model itself."""
        return self.source == "model" and (
            self.error.GetDeterministicValue().IsExactlyIdentity())
