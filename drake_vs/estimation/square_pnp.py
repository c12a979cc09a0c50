"""Pose of a square fiducial marker from its four corners (34.6), both planar
solutions, and the choice between them.

A plane seen nearly face-on gives two poses that explain its image almost
equally well (the two-fold ambiguity of Fig. 34.11: the plane tilted one way or
the mirror way about the line of sight). ``cv2.solvePnPGeneric`` with
``SOLVEPNP_IPPE_SQUARE`` (Collins and Bartoli's IPPE for a square) returns both;
``estimate_square_marker_poses`` keeps both with their reprojection errors, and
``choose_square_marker_pose`` picks one: the lower error where the other's is
clearly higher, else the one nearer the previous pose (continuity), else the
lower error with an AMBIGUOUS status, so a pose-based loop can tell that its
pose may jump between frames (the flip tag users report).

Works in normalised image coordinates (x = X/Z, y = Y/Z), like
``drake_vs.estimation.pnp``.
"""

import typing

import cv2
import numpy as np

from drake_vs.checks import check_positive, check_range
from drake_vs.estimation.pnp import reprojection
from drake_vs.estimation.status import RANK_TOL, EstimationStatus, as_points, spread
from drake_vs.spatial import homogeneous, theta_u_from_rotation

# The other solution's reprojection error must exceed the best's by this factor
# for the lower error to decide on its own; below it, the two are the ambiguous
# pair (tests/test_estimation_square_pnp.py measures both regimes).
CLEAR_RATIO = 3.0
_K = np.eye(3)


def square_marker_corners(marker_size):
    """(4, 3) corners of a square marker of side ``marker_size`` in its frame O
    (the marker in z = 0, +Y_O up as printed): top-left, top-right,
    bottom-right, bottom-left, OpenCV's order for detection and for
    ``SOLVEPNP_IPPE_SQUARE``."""
    h = 0.5 * check_positive("marker_size", marker_size)
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


class SquarePoseCandidate(typing.NamedTuple):
    """One planar solution: X_CO (4, 4) and its rms reprojection error
    (normalised units; × f for pixels)."""

    X_CO: np.ndarray
    rms: float


class SquarePnpResult(typing.NamedTuple):
    """The result of ``estimate_square_marker_poses``.

    Attributes:
        candidates: the solutions with every corner in front of the camera,
            lowest rms first (two for a marker seen off its edge); empty unless
            status is OK.
        status: an EstimationStatus.
    """

    candidates: typing.Tuple[SquarePoseCandidate, ...]
    status: EstimationStatus


def estimate_square_marker_poses(s, marker_size):
    """Both IPPE poses X_CO of a square marker from its corners' images.

    Args:
        s: (4, 2) normalised image coordinates of the corners, in the order of
            ``square_marker_corners``.
        marker_size: the marker's side, in metres.

    Returns:
        A SquarePnpResult; status NON_FINITE for NaN/inf corners, DEGENERATE for
        collinear corners (a marker seen edge-on), NOT_CONVERGED when no solution
        puts every corner in front of the camera.

    Raises:
        ValueError: for ``s`` not (4, 2) or a marker_size that is not > 0.
    """
    p_OP = square_marker_corners(marker_size)
    s = as_points("s", s, 2, 4)
    if not np.all(np.isfinite(s)):
        return SquarePnpResult((), EstimationStatus.NON_FINITE)
    if spread(s)[1] < RANK_TOL:
        return SquarePnpResult((), EstimationStatus.DEGENERATE)
    try:
        count, rvecs, tvecs, _ = cv2.solvePnPGeneric(
            p_OP, s, _K, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)
    except cv2.error:
        return SquarePnpResult((), EstimationStatus.DEGENERATE)
    candidates = []
    for rvec, tvec in zip(rvecs[:count], tvecs[:count]):
        X_CO = homogeneous(cv2.Rodrigues(rvec)[0], np.ravel(tvec))
        if not np.all(np.isfinite(X_CO)):
            continue
        rms, Z = reprojection(X_CO, p_OP, s)
        if np.all(Z > 0.0):
            candidates.append(SquarePoseCandidate(X_CO, rms))
    if not candidates:
        return SquarePnpResult((), EstimationStatus.NOT_CONVERGED)
    candidates.sort(key=lambda c: c.rms)
    return SquarePnpResult(tuple(candidates), EstimationStatus.OK)


class SquarePoseChoice(typing.NamedTuple):
    """The result of ``choose_square_marker_pose``.

    Attributes:
        X_CO: (4, 4) the chosen pose; identity unless status is OK or AMBIGUOUS.
        rms: its reprojection error (normalised units); 0 if none.
        rule: "error" (the lower error, clearly), "continuity" (nearer the
            previous pose), "ambiguous" (the lower error, not clearly, and no
            previous pose), or "" if there was nothing to choose from.
        status: OK, AMBIGUOUS (rule "ambiguous"), or the estimate's failure.
    """

    X_CO: np.ndarray
    rms: float
    rule: str
    status: EstimationStatus


def _rotation_angle(R_A, R_B):
    return float(np.linalg.norm(theta_u_from_rotation(R_A.T @ R_B)))


def choose_square_marker_pose(result, X_CO_previous=None, *, clear_ratio=CLEAR_RATIO):
    """Picks one pose from a SquarePnpResult.

    The lower reprojection error wins where the other solution's is at least
    ``clear_ratio`` times higher; otherwise the solution whose rotation is nearer
    ``X_CO_previous`` (a (4, 4) pose, the last frame's choice) wins, and with no
    previous pose the lower error is returned with status AMBIGUOUS.

    Raises:
        ValueError: for a clear_ratio that is not ≥ 1, or an X_CO_previous that
            is not a finite (4, 4) array.
    """
    clear_ratio = check_range("clear_ratio", clear_ratio, at_least=1.0)
    if X_CO_previous is not None:
        X_CO_previous = np.asarray(X_CO_previous, dtype=float)
        if X_CO_previous.shape != (4, 4) or not np.all(np.isfinite(X_CO_previous)):
            raise ValueError(f"X_CO_previous: must be a finite (4, 4) pose, got "
                             f"shape {X_CO_previous.shape}")
    if result.status != EstimationStatus.OK or not result.candidates:
        status = (result.status if result.status != EstimationStatus.OK
                  else EstimationStatus.NOT_CONVERGED)
        return SquarePoseChoice(np.eye(4), 0.0, "", status)
    best = result.candidates[0]
    if len(result.candidates) == 1:
        return SquarePoseChoice(best.X_CO, best.rms, "error", EstimationStatus.OK)
    other = result.candidates[1]
    if other.rms >= clear_ratio * best.rms and other.rms > 0.0:
        return SquarePoseChoice(best.X_CO, best.rms, "error", EstimationStatus.OK)
    if X_CO_previous is None:
        return SquarePoseChoice(best.X_CO, best.rms, "ambiguous",
                                EstimationStatus.AMBIGUOUS)
    nearest = min(result.candidates,
                  key=lambda c: _rotation_angle(X_CO_previous[:3, :3], c.X_CO[:3, :3]))
    return SquarePoseChoice(nearest.X_CO, nearest.rms, "continuity", EstimationStatus.OK)
