"""Triangulation with a calibrated stereo pair (34.2.5, 34.6).

Midpoint method: each point is the midpoint of the shortest segment between the
left ray λ_L b_L and the right ray p_LR + λ_R R_LR b_R (b = (x, y, 1), both
expressed in the left camera frame L). With b's third coordinate 1, λ_L and λ_R
are the depths Z_L and Z_R of the two ray points in their own cameras. It is
exact for exact images, needs no iteration, and its 2×2 normal equations show
directly when the rays are parallel: their determinant is ‖b_L‖²‖b_R‖² sin²γ,
with γ the angle between the rays. (The midpoint is not the maximum-likelihood
point under image noise; for a short baseline its depth error is the usual
Z² σ / (f b).)
"""

import typing

import numpy as np

from drake_vs.estimation.status import (
    EstimationStatus,
    as_matrix,
    as_points,
    homogeneous_rays,
)

# Rays closer than this angle (rad) are parallel: the point is at infinity, or
# the baseline is along the ray.
DEFAULT_MIN_RAY_ANGLE = 1e-6


class StereoResult(typing.NamedTuple):
    """The result of ``triangulate_stereo``.

    Attributes:
        p_LP: (n, 3) points in the left camera frame L; zeros where a point's
            status is PARALLEL or NON_FINITE.
        Z_L: (n,) depth of each point in the left camera.
        Z_R: (n,) depth of each point in the right camera.
        point_status: (n,) EstimationStatus of each point: OK, BEHIND (a depth
            ≤ 0; the point is still returned), PARALLEL,
            NON_FINITE.
        status: OK if every point is OK; NON_FINITE if X_LR is not finite;
            otherwise the status of the first point that is not OK.
    """

    p_LP: np.ndarray
    Z_L: np.ndarray
    Z_R: np.ndarray
    point_status: np.ndarray
    status: EstimationStatus


def triangulate_stereo(s_left, s_right, X_LR, *, min_ray_angle=DEFAULT_MIN_RAY_ANGLE):
    """Triangulates matched normalised points of a stereo pair.

    Args:
        s_left: (n, 2) normalised points in the left image.
        s_right: (n, 2) the same points in the right image.
        X_LR: (4, 4) pose of the right camera frame R in the left camera frame L.
        min_ray_angle: rays closer than this (rad) are PARALLEL.

    Returns:
        A StereoResult.
    """
    s_left = as_points("s_left", s_left, 2)
    s_right = as_points("s_right", s_right, 2, s_left.shape[0])
    X_LR = as_matrix("X_LR", X_LR, (4, 4))
    n = s_left.shape[0]
    p_LP = np.zeros((n, 3))
    Z_L = np.zeros(n)
    Z_R = np.zeros(n)
    point_status = np.full(n, int(EstimationStatus.NON_FINITE))
    if not np.all(np.isfinite(X_LR)):
        return StereoResult(p_LP, Z_L, Z_R, point_status, EstimationStatus.NON_FINITE)
    R_LR, p_LR = X_LR[:3, :3], X_LR[:3, 3]
    finite = np.all(np.isfinite(s_left), axis=1) & np.all(np.isfinite(s_right), axis=1)
    b_L = homogeneous_rays(np.where(finite[:, None], s_left, 0.0))
    b_R = homogeneous_rays(np.where(finite[:, None], s_right, 0.0)) @ R_LR.T
    # Normal equations of min ‖λ_L b_L − λ_R b_R − p_LR‖² over (λ_L, λ_R).
    a = np.sum(b_L * b_L, axis=1)
    b = np.sum(b_L * b_R, axis=1)
    c = np.sum(b_R * b_R, axis=1)
    d = b_L @ p_LR
    e = b_R @ p_LR
    det = a * c - b * b
    parallel = det <= (np.sin(min_ray_angle) ** 2) * a * c
    safe = np.where(parallel, 1.0, det)
    lam_L = (c * d - b * e) / safe
    lam_R = (b * d - a * e) / safe
    midpoint = 0.5 * (lam_L[:, None] * b_L + p_LR + lam_R[:, None] * b_R)
    ok = finite & ~parallel
    p_LP[ok] = midpoint[ok]
    Z_L[ok] = midpoint[ok, 2]
    Z_R[ok] = ((midpoint[ok] - p_LR) @ R_LR)[:, 2]
    behind = ok & ((Z_L <= 0.0) | (Z_R <= 0.0))
    point_status[finite & parallel] = int(EstimationStatus.PARALLEL)
    point_status[ok] = int(EstimationStatus.OK)
    point_status[behind] = int(EstimationStatus.BEHIND)
    bad = np.flatnonzero(point_status != EstimationStatus.OK)
    status = (EstimationStatus.OK if bad.size == 0
              else EstimationStatus(point_status[bad[0]]))
    return StereoResult(p_LP, Z_L, Z_R, point_status, status)
