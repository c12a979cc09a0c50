"""Homography between the current and the desired image, and its decomposition
(34.6, the partial pose that 2.5-D servoing of 34.4.1 needs).

Conventions. A point P of a plane is seen at x (current camera C) and x* (desired
camera C*), in normalised homogeneous coordinates. The chapter's homography maps
the desired image to the current one, x ∝ H x*, and

    H = ᶜR_c* + ᶜt_c* n*ᵀ / d*                                         (34.29)

with n* the plane's unit normal in C*, oriented away from the camera so that
n*ᵀ p* = d* > 0 for the plane's points p*. Scaled this way (its middle singular
value is 1 and det H > 0) it gives the depth ratios directly: Z x = Z* H x*, so

    ρ_Z = Z / Z* = e₃ᵀ H x*,

for any point of the plane whose desired image is x*.

The decomposition returns the pose of the *current* camera in the *desired* frame,
as ``drake_vs.features.pose`` uses it: R_CdC = ᶜ*R_c (its θu is the 2.5-D and PBVS
rotation feature) and p_CdC_over_d = ᶜ*t_c / d*, the current camera's position in
C* over the desired plane distance. In these terms H = R_CdCᵀ (I − ᶜ*t_c n*ᵀ / d*).

Noise (tests/test_estimation_noise.py, 200 trials: the 4-point ±0.1 m square, the
desired camera 0.6 m in front of it, the current one 0.5–1 m away, tilted up to
40°, rolled freely; noise of σ on each current image coordinate at f = 580 px,
the desired image exact; n* chosen with the true normal as hint). Median / 95th
percentile errors of ᶜ*R_c and of ᶜ*t_c = d*·(ᶜ*t_c/d*)::

    σ        rotation        translation
    0.5 px   1.34° / 3.17°   16 mm / 46 mm
    1.0 px   2.70° / 6.37°   32 mm / 93 mm

About twice PnP's rotation error on the same images: with four points H's eight
parameters fit the eight noisy coordinates exactly, where PnP fits six (and
knows the model). cv2.findHomography gives the same errors.
"""

import typing

import cv2
import numpy as np

from drake_vs.estimation.status import (
    EstimationStatus,
    RANK_TOL,
    as_matrix,
    as_points,
    homogeneous_rays,
)
from drake_vs.spatial import theta_u_from_rotation

# Below this ‖t‖/d* the views differ by a pure rotation and n* is unobservable.
PURE_ROTATION_TOL = 1e-9
_GAUSS_NEWTON_STEPS = 5


class HomographyResult(typing.NamedTuple):
    """The result of ``estimate_homography``.

    Attributes:
        H: (3, 3), x ∝ H x*, scaled as R + t n*ᵀ/d* (middle singular value 1,
            det H > 0); identity unless status is OK.
        rms: root-mean-square transfer error ‖x − π(H x*)‖ in the current image,
            in normalised units; 0 unless status is OK.
        status: an EstimationStatus.
    """

    H: np.ndarray
    rms: float
    status: EstimationStatus


class HomographyCandidate(typing.NamedTuple):
    """One physical solution (R_CdC, p_CdC_over_d, n_star) of H's decomposition."""

    R_CdC: np.ndarray
    p_CdC_over_d: np.ndarray
    n_star: np.ndarray


class HomographyDecomposition(typing.NamedTuple):
    """The result of ``decompose_homography``.

    Attributes:
        R_CdC: (3, 3) ᶜ*R_c, the current camera's rotation in the desired frame.
        p_CdC_over_d: (3,) ᶜ*t_c / d*, the current camera's position in C* over d*.
        n_star: (3,) the plane's unit normal in C*, pointing away from the camera.
        theta_u: (3,) θu of R_CdC.
        rho_Z: (n,) Z/Z* of each point of ``s_star`` (empty without it).
        rho_Z_reference: Z/Z* of the reference point.
        s_reference: (2,) the current image of the reference point, π(H x*_ref).
        candidates: every solution that passed the visibility tests.
        status: OK; AMBIGUOUS when two candidates remain (the fields hold
            candidates[0]); DEGENERATE if H is singular or no solution is
            physical; NON_FINITE. Placeholders (identity, zeros, ρ = 1) unless OK
            or AMBIGUOUS.
    """

    R_CdC: np.ndarray
    p_CdC_over_d: np.ndarray
    n_star: np.ndarray
    theta_u: np.ndarray
    rho_Z: np.ndarray
    rho_Z_reference: float
    s_reference: np.ndarray
    candidates: tuple
    status: EstimationStatus


def normalize_homography(H):
    """Returns H scaled so that its middle singular value is 1 and det H > 0, or
    None if H is singular (its smallest singular value ≈ 0)."""
    sv = np.linalg.svd(H, compute_uv=False)
    if not np.all(np.isfinite(sv)) or sv[2] <= RANK_TOL * sv[0]:
        return None
    H = H / sv[1]
    return -H if np.linalg.det(H) < 0.0 else H


def _hartley(s):
    """Returns T (3×3) moving s to zero mean and mean distance √2."""
    mean = s.mean(axis=0)
    scale = np.sqrt(2.0) / max(np.mean(np.linalg.norm(s - mean, axis=1)), 1e-300)
    return np.array([[scale, 0.0, -scale * mean[0]],
                     [0.0, scale, -scale * mean[1]],
                     [0.0, 0.0, 1.0]])


def _transfer(H, s_star):
    y = homogeneous_rays(s_star) @ H.T
    return y[:, :2] / y[:, 2:], y


def _gauss_newton(H, s, s_star):
    """A few Gauss–Newton steps on the transfer error (the DLT's algebraic error
    is not the image error); the minimum-norm step leaves H's scale alone."""
    X = homogeneous_rays(s_star)
    for _ in range(_GAUSS_NEWTON_STEPS):
        proj, y = _transfer(H, s_star)
        w = 1.0 / y[:, 2]
        J = np.zeros((2 * len(s), 9))
        J[0::2, 0:3] = X * w[:, None]
        J[0::2, 6:9] = -X * (proj[:, 0] * w)[:, None]
        J[1::2, 3:6] = X * w[:, None]
        J[1::2, 6:9] = -X * (proj[:, 1] * w)[:, None]
        step = np.linalg.lstsq(J, (s - proj).ravel(), rcond=None)[0]
        H = H + step.reshape(3, 3)
    return H


def _collinear_triple(s):
    """True if 3 of 4 Hartley-normalised points are (almost) collinear."""
    p = homogeneous_rays(s) @ _hartley(s).T
    for skip in range(4):
        q = np.delete(p, skip, axis=0)
        if abs(np.linalg.det(q)) < 1e-6:
            return True
    return False


def estimate_homography(s, s_star):
    """Estimates H with x ∝ H x* from n ≥ 4 matches of a planar scene.

    Normalised DLT (Hartley), then Gauss–Newton on the transfer error in the
    current image, then the scaling of ``normalize_homography``.

    Args:
        s: (n, 2) current normalised image points.
        s_star: (n, 2) desired normalised image points, in the same order.

    Returns:
        A HomographyResult; status TOO_FEW_POINTS (n < 4), NON_FINITE,
        DEGENERATE (three of four points collinear, the DLT without a unique
        solution, H singular, or the points not all in front of both cameras:
        e₃ᵀ H x* of mixed signs).
    """
    s = as_points("s", s, 2)
    s_star = as_points("s_star", s_star, 2, s.shape[0])
    failed = HomographyResult(np.eye(3), 0.0, EstimationStatus.DEGENERATE)
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(s_star))):
        return failed._replace(status=EstimationStatus.NON_FINITE)
    n = s.shape[0]
    if n < 4:
        return failed._replace(status=EstimationStatus.TOO_FEW_POINTS)
    if n == 4 and (_collinear_triple(s) or _collinear_triple(s_star)):
        return failed
    T, T_star = _hartley(s), _hartley(s_star)
    a = homogeneous_rays(s) @ T.T
    b = homogeneous_rays(s_star) @ T_star.T
    A = np.zeros((2 * n, 9))
    A[0::2, 3:6] = -a[:, 2:] * b
    A[0::2, 6:9] = a[:, 1:2] * b
    A[1::2, 0:3] = a[:, 2:] * b
    A[1::2, 6:9] = -a[:, 0:1] * b
    _, sv, Vt = np.linalg.svd(A)
    if sv[7] <= RANK_TOL * sv[0]:
        return failed
    H = np.linalg.solve(T, Vt[-1].reshape(3, 3) @ T_star)
    H = normalize_homography(H)
    if H is None:
        return failed
    H = normalize_homography(_gauss_newton(H, s, s_star))
    if H is None:
        return failed
    proj, y = _transfer(H, s_star)
    if not np.all(y[:, 2] > 0.0):
        return failed
    rms = float(np.sqrt(np.mean(np.sum((proj - s) ** 2, axis=1))))
    return HomographyResult(H, rms, EstimationStatus.OK)


def decompose_homography(H, *, n_star_hint=None, s=None, s_star=None,
                         reference_s_star=None):
    """Decomposes x ∝ H x* into the current camera's pose in the desired frame.

    Uses ``cv2.decomposeHomographyMat`` (Malis and Vargas' analytic method) with an
    identity camera matrix. Of its up to four solutions, those with a plane that
    is not in front of both cameras are dropped: n*ᵀ x*ᵢ > 0 for every desired
    point and (ᶜR_c* n*)ᵀ xᵢ > 0 for every current point (xᵢ = π(H x*ᵢ) if ``s``
    is not given); without points, n*_z > 0. This leaves one or two. Of two,
    the one whose n* is closest to ``n_star_hint`` is chosen; without a hint the
    status is AMBIGUOUS. For a pure rotation (‖t‖/d* ≈ 0) n* is unobservable and
    is returned as the hint, or (0, 0, 1).

    Args:
        H: (3, 3) homography with x ∝ H x*, at any scale and sign.
        n_star_hint: (3,) expected plane normal in C* (e.g. at the desired pose).
        s: (n, 2) current points, used by the visibility test (with s_star
            only; default π(H x*ᵢ)).
        s_star: (n, 2) desired points: visibility test, and ρ_Z of each.
        reference_s_star: (2,) desired image of the reference point for
            rho_Z_reference and s_reference; default the centroid of s_star, or
            (0, 0) without s_star.

    Returns:
        A HomographyDecomposition.
    """
    H = as_matrix("H", H, (3, 3))
    s_star = None if s_star is None else as_points("s_star", s_star, 2)
    if s is not None:
        s = as_points("s", s, 2, None if s_star is None else s_star.shape[0])
    hint = None if n_star_hint is None else as_matrix("n_star_hint", n_star_hint, (3,))
    if reference_s_star is None:
        reference_s_star = np.zeros(2) if s_star is None else s_star.mean(axis=0)
    reference = as_matrix("reference_s_star", reference_s_star, (2,))
    n = 0 if s_star is None else s_star.shape[0]
    failed = HomographyDecomposition(
        np.eye(3), np.zeros(3), np.array([0.0, 0.0, 1.0]), np.zeros(3), np.ones(n),
        1.0, np.zeros(2), (), EstimationStatus.DEGENERATE)
    inputs = [H, reference] + [a for a in (s, s_star, hint) if a is not None]
    if not all(np.all(np.isfinite(a)) for a in inputs):
        return failed._replace(status=EstimationStatus.NON_FINITE)
    H = normalize_homography(H)
    if H is None or (hint is not None and np.linalg.norm(hint) == 0.0):
        return failed
    rho = np.empty(0) if s_star is None else _transfer(H, s_star)[1][:, 2]
    if np.any(rho <= 0.0):
        return failed
    if s is None and s_star is not None:
        s = _transfer(H, s_star)[0]
    try:
        _, Rs, ts, normals = cv2.decomposeHomographyMat(H, np.eye(3))
    except cv2.error:
        return failed

    candidates = []
    for R_CCd, t, n_star in zip(Rs, ts, normals):
        t, n_star = np.ravel(t), np.ravel(n_star)
        if np.linalg.norm(t) < PURE_ROTATION_TOL:
            n_star = np.array([0.0, 0.0, 1.0]) if hint is None else hint
            candidates = [HomographyCandidate(
                R_CCd.T, np.zeros(3), n_star / np.linalg.norm(n_star))]
            break
        if s_star is None:
            visible = n_star[2] > 0.0
        else:
            visible = (np.all(homogeneous_rays(s_star) @ n_star > 0.0)
                       and np.all(homogeneous_rays(s) @ (R_CCd @ n_star) > 0.0))
        if visible:
            candidates.append(HomographyCandidate(R_CCd.T, -R_CCd.T @ t, n_star))
    if not candidates:
        return failed
    status = EstimationStatus.OK
    if len(candidates) > 1:
        if hint is None:
            status = EstimationStatus.AMBIGUOUS
        else:
            candidates.sort(key=lambda c: -float(c.n_star @ hint))
    chosen = candidates[0]
    ref_proj, ref_y = _transfer(H, reference[None, :])
    return HomographyDecomposition(
        chosen.R_CdC, chosen.p_CdC_over_d, chosen.n_star,
        theta_u_from_rotation(chosen.R_CdC), rho, float(ref_y[0, 2]), ref_proj[0],
        tuple(candidates), status)
