"""The measurement and scene faults of the rendered eye-in-hand arm loop
(diagrams/arm_ibvs.py): image noise, disks missed by the detector, a static
occluder over part of one disk, and measurements that arrive late. The wiring is
``drake_vs.loops.faults``."""

import dataclasses

from drake_vs.checks import check_integer, check_range

__all__ = ["ArmFaults", "MAX_FEATURE_NOISE_PX", "MAX_LATENCY_FRAMES"]

# The shipped arm scenes see the disks ~100 px apart at 320×240 (0.2 m at
# 0.55 m, f ≈ 290 px): σ = 20 px already moves each point by a fifth of that;
# beyond, the image points no longer say where the target is.
MAX_FEATURE_NOISE_PX = 20.0
# A law at gain λ and period T that sees measurements d frames old is a delayed
# discrete loop; with λT = 0.1 (the arm's 3 / 30 Hz) d ≤ 3 keeps it well inside
# its stability bound, and a camera pipeline late by more is a design error, not
# a fault to ride through.
MAX_LATENCY_FRAMES = 3


@dataclasses.dataclass
class ArmFaults:
    """Faults injected between the rendered camera and the law.

    ``feature_noise_px``: σ [px] of zero-mean Gaussian noise added to the
    detected image points, one draw per period (``noise_seed``), at most
    MAX_FEATURE_NOISE_PX. ``dropout_probability`` in [0, 1): at each frame each
    disk is missed with this probability (drawn from ``noise_seed`` too, on a
    stream of its own): the detector reports it not visible (features and depth
    0, visibility 0), the law commands zero for that sample (FEATURES_LOST) and
    the run goes on. ``occluded_disk`` (−1: none) and ``occluded_fraction`` in
    [0, 1): a static dark box between the camera's goal pose and the plate hides
    that fraction of that disk's area as seen at the goal (the disk's outer side,
    away from the plate's centre), so the detected centroid moves toward its
    visible part; the box stays where the plate starts (a moving plate leaves
    it), and the goal is taught without it. ``latency_frames`` in
    [0, MAX_LATENCY_FRAMES]: the law sees the measurements (features, depths,
    visibility) of that many periods earlier (the first frame stands for the ones
    before the start).
    """

    feature_noise_px: float = 0.0
    noise_seed: int = 0
    dropout_probability: float = 0.0
    occluded_disk: int = -1
    occluded_fraction: float = 0.0
    latency_frames: int = 0

    def Validate(self, prefix, num_points):
        """Checks every field; a one-line ValueError naming ``prefix.field``."""
        check_range(f"{prefix}.feature_noise_px", self.feature_noise_px, at_least=0.0,
                    at_most=MAX_FEATURE_NOISE_PX, unit=" px",
                    why="larger noise hides where the disks are")
        check_integer(f"{prefix}.noise_seed", self.noise_seed, minimum=0,
                      maximum=2**63 - 1)
        check_range(f"{prefix}.dropout_probability", self.dropout_probability,
                    at_least=0.0, below=1.0, why="1 would never see the target")
        check_integer(f"{prefix}.occluded_disk", self.occluded_disk, minimum=-1,
                      maximum=num_points - 1)
        check_range(f"{prefix}.occluded_fraction", self.occluded_fraction,
                    at_least=0.0, below=1.0,
                    why="a disk hidden whole is a lost feature, not a biased one")
        if (self.occluded_disk >= 0) != (self.occluded_fraction > 0.0):
            raise ValueError(
                f"{prefix}.occluded_fraction: {self.occluded_fraction:g} with "
                f"occluded_disk = {self.occluded_disk}: give both (a disk and a "
                f"fraction > 0) or neither")
        check_integer(f"{prefix}.latency_frames", self.latency_frames, minimum=0,
                      maximum=MAX_LATENCY_FRAMES)

    @property
    def changes_measurements(self):
        """Whether a system sits between the detector and the law."""
        return (self.feature_noise_px > 0.0 or self.dropout_probability > 0.0
                or self.latency_frames > 0)

    @property
    def occludes(self):
        return self.occluded_disk >= 0 and self.occluded_fraction > 0.0
