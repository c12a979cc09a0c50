"""Essential matrix between the current and the desired image (34.6).

Convention: with x the current and x* the desired normalised homogeneous points,

    xᵀ E x* = 0,   E = [ᶜt_c*]× ᶜR_c*  ∝  R_CdCᵀ [ᶜ*t_c]×,

so E maps desired points to epipolar lines of the current image, as H of
``drake_vs.estimation.homography`` maps desired points to current ones. The pose
is returned the same way as the homography's: R_CdC = ᶜ*R_c and the unit
direction of ᶜ*t_c (the translation's scale is not observable).

Degeneracy (the chapter: "near the convergence of the visual servo, when the
current and desired images are similar, the epipolar geometry becomes
degenerate"). The translation direction is only defined by the parallax the
translation causes, so before solving the best pure rotation that maps the
desired rays onto the current ones is fitted (Kabsch on unit rays); if the
median angle left between the rays, the parallax, is below ``min_parallax`` the
views are related by a rotation alone, as both at convergence (s ≈ s*, R = I) and
for a pure rotation, and the status is DEGENERATE; the fitted rotation is then
returned (it is still well determined), with zero translation and E = 0.
If the scene is planar (a homography explains the matches to within
``planar_tolerance``), two essential matrices explain them exactly, the two poses
of the homography's decomposition: the status is AMBIGUOUS and the homography is
the better tool.
"""

import itertools
import math
import typing

import cv2
import numpy as np

from drake_vs.estimation.homography import estimate_homography
from drake_vs.estimation.status import (
    EstimationStatus,
    as_points,
    homogeneous_rays,
)
from drake_vs.spatial import skew

# 3e-3 rad is ~1.7 px at f = 580 px: a few times the noise of a sub-pixel detector.
DEFAULT_MIN_PARALLAX = 3e-3
DEFAULT_PLANAR_TOLERANCE = 1e-6
# 5-subsets solved (all of them up to n = 8), and poses checked for cheirality.
_MAX_SUBSETS = 56
_POSES_TRIED = 10


class EssentialResult(typing.NamedTuple):
    """The result of ``estimate_essential``.

    Attributes:
        E: (3, 3) essential matrix with xᵀ E x* = 0, singular values (1, 1, 0);
            zeros unless status is OK or AMBIGUOUS.
        R_CdC: (3, 3) ᶜ*R_c; for DEGENERATE, the best pure rotation; identity for
            other failures.
        p_CdC_direction: (3,) unit ᶜ*t_c direction; zeros unless OK or AMBIGUOUS.
        parallax: median angle (rad) between current rays and rotated desired
            rays under the best pure rotation; 0 when not computed.
        inliers: how many points recoverPose puts in front of both cameras.
        status: an EstimationStatus.
        candidates: for n = 5 and AMBIGUOUS, every (R_CdC, p_CdC_direction)
            that puts all five points in front of both cameras, the returned
            one first; empty otherwise (the planar case lists none: the
            homography's decomposition gives its two poses).
    """

    E: np.ndarray
    R_CdC: np.ndarray
    p_CdC_direction: np.ndarray
    parallax: float
    inliers: int
    status: EstimationStatus
    candidates: tuple = ()


def best_rotation(s, s_star):
    """Returns (R_CCd, angles): the rotation minimising Σ‖bᵢ − R b*ᵢ‖² over unit
    rays b of s and b* of s_star, and the angle (rad) left for each point."""
    b = homogeneous_rays(s)
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    b_star = homogeneous_rays(s_star)
    b_star /= np.linalg.norm(b_star, axis=1, keepdims=True)
    U, _, Vt = np.linalg.svd(b.T @ b_star)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    cos = np.clip(np.sum(b * (b_star @ R.T), axis=1), -1.0, 1.0)
    sin = np.linalg.norm(np.cross(b, b_star @ R.T), axis=1)
    return R, np.arctan2(sin, cos)


def _sampson(E, x, x_star):
    """Sum of the squared Sampson distances of the matches to E."""
    Ex = x_star @ E.T
    Etx = x @ E
    num = np.sum(x * Ex, axis=1) ** 2
    den = Ex[:, 0] ** 2 + Ex[:, 1] ** 2 + Etx[:, 0] ** 2 + Etx[:, 1] ** 2
    return float(np.sum(num / np.maximum(den, 1e-300)))


def _five_point_roots(s, s_star):
    """Returns the essential matrices of the five-point solver on 5-subsets of
    the matches: all of them, or _MAX_SUBSETS fixed pseudo-random ones."""
    n = s.shape[0]
    if math.comb(n, 5) <= _MAX_SUBSETS:
        subsets = itertools.combinations(range(n), 5)
    else:
        rng = np.random.default_rng(0)  # Fixed: the same subsets every call.
        subsets = (rng.choice(n, 5, replace=False) for _ in range(_MAX_SUBSETS))
    roots = []
    for subset in subsets:
        subset = list(subset)
        try:
            Es, _ = cv2.findEssentialMat(s_star[subset], s[subset], np.eye(3),
                                         method=cv2.LMEDS)
        except cv2.error:
            continue
        if Es is not None and Es.shape[0] >= 3 and np.all(np.isfinite(Es)):
            roots.extend(Es[: 3 * (Es.shape[0] // 3)].reshape(-1, 3, 3))
    return roots


def estimate_essential(s, s_star, *, min_parallax=DEFAULT_MIN_PARALLAX,
                       planar_tolerance=DEFAULT_PLANAR_TOLERANCE):
    """Estimates E (xᵀ E x* = 0) and the current camera's pose in the desired
    frame up to the translation's scale, from n ≥ 5 matches.

    Nistér's five-point solver (``cv2.findEssentialMat`` on five matches, identity
    camera matrix) on every 5-subset (or on 56 fixed ones for n > 8). Of all the
    roots, the ten with the smallest Sampson error over all points are given to
    ``cv2.recoverPose``; the one that puts most points in front of both cameras
    wins, ties broken by the Sampson error. (OpenCV's own LMEDS over all points
    is not used: for n < 10 exact points a wrong root that fits five of them has
    a zero median error too, and it picked a wrong pose about half the time for
    n = 6.) There is no outlier rejection and no least-squares polish.

    Args:
        s: (n, 2) current normalised image points.
        s_star: (n, 2) desired normalised image points, in the same order.
        min_parallax: median rotation-compensated parallax (rad) below which the
            views are taken to differ by a rotation only (DEGENERATE).
        planar_tolerance: homography transfer RMS (normalised units) below which
            the scene is planar (AMBIGUOUS). Raise it to ~σ for noisy points.

    Returns:
        An EssentialResult; status TOO_FEW_POINTS (n < 5), NON_FINITE,
        DEGENERATE (no parallax, see the module docstring), AMBIGUOUS (planar
        scene, or n = 5 and several roots pass the cheirality test),
        NOT_CONVERGED (OpenCV gives no E, or fewer than half of the points end
        up in front of both cameras).
    """
    s = as_points("s", s, 2)
    s_star = as_points("s_star", s_star, 2, s.shape[0])
    failed = EssentialResult(np.zeros((3, 3)), np.eye(3), np.zeros(3), 0.0, 0,
                             EstimationStatus.NOT_CONVERGED)
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(s_star))):
        return failed._replace(status=EstimationStatus.NON_FINITE)
    n = s.shape[0]
    if n < 5:
        return failed._replace(status=EstimationStatus.TOO_FEW_POINTS)
    R_CCd, angles = best_rotation(s, s_star)
    parallax = float(np.median(angles))
    if parallax < min_parallax:
        return failed._replace(R_CdC=R_CCd.T, parallax=parallax,
                               status=EstimationStatus.DEGENERATE)
    homography = estimate_homography(s, s_star)
    planar = (homography.status == EstimationStatus.OK
              and homography.rms < planar_tolerance)
    x, x_star = homogeneous_rays(s), homogeneous_rays(s_star)
    roots = _five_point_roots(s, s_star)
    if not roots:
        return failed._replace(parallax=parallax)
    roots.sort(key=lambda E: _sampson(E, x, x_star))
    solutions = []
    for E in roots[:_POSES_TRIED]:
        try:
            inliers, R_CCd, t, _ = cv2.recoverPose(E, s_star, s, np.eye(3))
        except cv2.error:
            continue
        solutions.append((-int(inliers), _sampson(E, x, x_star), R_CCd, np.ravel(t)))
    if not solutions:
        return failed._replace(parallax=parallax)
    solutions.sort(key=lambda solution: solution[:2])
    inliers, _, R_CCd, t = solutions[0]
    inliers = -inliers
    # Five points fit every root of the five-point solver exactly: only the
    # cheirality test tells them apart, and it may leave several.
    minimal_tie = n == 5 and sum(-sol[0] == n for sol in solutions) > 1
    if 2 * inliers < n or not np.isfinite(np.linalg.norm(t)):
        return failed._replace(parallax=parallax, inliers=inliers)
    t = t / np.linalg.norm(t)
    ambiguous = planar or minimal_tie
    status = EstimationStatus.AMBIGUOUS if ambiguous else EstimationStatus.OK
    candidates = tuple(
        (R.T, -R.T @ (u / np.linalg.norm(u))) for neg, _, R, u in solutions
        if -neg == n) if minimal_tie else ()
    return EssentialResult(skew(t) @ R_CCd, R_CCd.T, -R_CCd.T @ t, parallax,
                           inliers, status, candidates)
