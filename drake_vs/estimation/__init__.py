"""Estimation of 3-D parameters (34.6), layer 2: pose from a model (PnP), the
homography between the current and the desired image and its decomposition into
ᶜ*R_c, ᶜ*t_c/d*, n* and the depth ratios ρ_Z = Z/Z* of 2.5-D servoing (34.4.1),
the essential matrix, and stereo triangulation.

Everything works in normalised image coordinates (x = X/Z, y = Y/Z). Rotations
and translations between the two views are those of the current camera C in the
desired camera frame C*: R_CdC = ᶜ*R_c (the θu of the PBVS and 2.5-D features)
and ᶜ*t_c. Estimators return a NamedTuple with an ``EstimationStatus`` and never
raise for bad data; wrong array shapes raise ValueError.
"""

from drake_vs.estimation.epipolar import (
    EssentialResult,
    best_rotation,
    estimate_essential,
)
from drake_vs.estimation.homography import (
    HomographyCandidate,
    HomographyDecomposition,
    HomographyResult,
    decompose_homography,
    estimate_homography,
    normalize_homography,
)
from drake_vs.estimation.hand_eye import (
    EyeToHandCalibration,
    calibrate_eye_in_hand,
    calibrate_eye_to_hand,
)
from drake_vs.estimation.pnp import PNP_METHODS, PnpResult, estimate_pose_pnp
from drake_vs.estimation.square_pnp import (
    SquarePnpResult,
    SquarePoseCandidate,
    SquarePoseChoice,
    choose_square_marker_pose,
    estimate_square_marker_poses,
    square_marker_corners,
)
from drake_vs.estimation.status import EstimationStatus
from drake_vs.estimation.stereo import StereoResult, triangulate_stereo

__all__ = [
    "EssentialResult",
    "EstimationStatus",
    "EyeToHandCalibration",
    "HomographyCandidate",
    "HomographyDecomposition",
    "HomographyResult",
    "PNP_METHODS",
    "PnpResult",
    "SquarePnpResult",
    "SquarePoseCandidate",
    "SquarePoseChoice",
    "StereoResult",
    "best_rotation",
    "calibrate_eye_in_hand",
    "calibrate_eye_to_hand",
    "choose_square_marker_pose",
    "decompose_homography",
    "estimate_essential",
    "estimate_homography",
    "estimate_pose_pnp",
    "estimate_square_marker_poses",
    "normalize_homography",
    "square_marker_corners",
    "triangulate_stereo",
]
