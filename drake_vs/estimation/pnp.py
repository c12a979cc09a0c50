"""Pose from a known 3-D model (34.6): perspective-n-point with OpenCV.

Works in normalised image coordinates (x = X/Z, y = Y/Z), i.e. with an identity
camera matrix; apply the intrinsics before calling. ``estimate_pose_pnp`` returns
X_CO, the pose of the object frame O in the camera frame C (the chapter's ᶜM_o),
which is what the PBVS features of ``drake_vs.features.pose`` take.

Planar targets (all model points in one plane, in any frame) use IPPE (Collins and
Bartoli), which returns both poses of the planar two-fold ambiguity (the two
camera poses of Fig. 34.11 that give almost the same image); other sets use EPnP.
Every candidate is then refined by Levenberg–Marquardt on the reprojection error
(``cv2.solvePnPRefineLM``) and the one with the smallest error that puts every
point in front of the camera wins.

Noise (tests/test_estimation_noise.py, 200 trials: the 4-point ±0.1 m square,
the camera 0.5–1 m away, tilted up to 40°, rolled freely; Gaussian noise of σ on
each image coordinate at f = 580 px). Median / 95th percentile errors of X_CO::

    σ        rotation        translation ᶜt_o
    0.5 px   0.59° / 1.73°   1.5 mm / 5.0 mm
    1.0 px   1.20° / 3.41°   3.0 mm / 10 mm

Errors grow linearly with σ. The rotation is the weak part: four points ~100 px
apart pin down the tilt of the plane poorly, and a rotation error δθ moves
ᶜ*t_c = −ᶜ*R_c ᶜt_c* by about δθ times the distance (15 mm median at 1 px).
"""

import typing

import cv2
import numpy as np

from drake_vs.estimation.status import (
    EstimationStatus,
    RANK_TOL,
    as_points,
    spread,
)
from drake_vs.spatial import homogeneous, inverse_pose

PNP_METHODS = ("auto", "ippe", "epnp", "iterative")
# Below this relative thickness (3rd singular value of the centred model) a model
# is planar enough for IPPE; "auto" also tries EPnP above PLANAR_EXACT.
PLANAR_TOL = 1e-3
PLANAR_EXACT = 1e-9
_K = np.eye(3)


class PnpResult(typing.NamedTuple):
    """The result of ``estimate_pose_pnp``.

    Attributes:
        X_CO: (4, 4) pose of the object frame O in the camera frame C; identity
            unless status is OK.
        rms: root-mean-square reprojection error, in normalised image units
            (multiply by f to get pixels); 0 unless status is OK.
        status: an EstimationStatus.
        method: the OpenCV solver that produced X_CO ("ippe", "epnp",
            "iterative"), or "" if none did.
    """

    X_CO: np.ndarray
    rms: float
    status: EstimationStatus
    method: str


def _failed(status):
    return PnpResult(np.eye(4), 0.0, status, "")


def _plane_frame(p_OP):
    """Returns X_OL, a frame L whose xy-plane is the best plane through p_OP."""
    centroid = p_OP.mean(axis=0)
    _, _, Vt = np.linalg.svd(p_OP - centroid)
    R_OL = Vt.T.copy()
    if np.linalg.det(R_OL) < 0.0:
        R_OL[:, 2] = -R_OL[:, 2]
    return homogeneous(R_OL, centroid)


def _candidates(solver, p_OP, s):
    """Runs one OpenCV solver; returns the list of (solver name, X_CO) it gives."""
    if solver == "ippe":
        X_OL = _plane_frame(p_OP)
        p_LP = (p_OP - X_OL[:3, 3]) @ X_OL[:3, :3]
        p_LP[:, 2] = 0.0
        flag, points, X_after = cv2.SOLVEPNP_IPPE, p_LP, inverse_pose(X_OL)
    else:
        flag = cv2.SOLVEPNP_EPNP if solver == "epnp" else cv2.SOLVEPNP_ITERATIVE
        points, X_after = p_OP, np.eye(4)
    count, rvecs, tvecs, _ = cv2.solvePnPGeneric(points, s, _K, None, flags=flag)
    out = []
    for rvec, tvec in zip(rvecs[:count], tvecs[:count]):
        X = homogeneous(cv2.Rodrigues(rvec)[0], np.ravel(tvec)) @ X_after
        out.append((solver, X))
    return out


def _refine(p_OP, s, X_CO):
    """Levenberg–Marquardt on the reprojection error, starting at X_CO."""
    rvec = cv2.Rodrigues(X_CO[:3, :3])[0]
    tvec = X_CO[:3, 3].reshape(3, 1).copy()
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 50, 1e-12)
    rvec, tvec = cv2.solvePnPRefineLM(p_OP, s, _K, None, rvec, tvec, criteria)
    return homogeneous(cv2.Rodrigues(rvec)[0], np.ravel(tvec))


def reprojection(X_CO, p_OP, s):
    """Returns (rms reprojection error, depths Z of the points in C)."""
    p_CP = p_OP @ X_CO[:3, :3].T + X_CO[:3, 3]
    Z = p_CP[:, 2]
    safe = np.where(np.abs(Z) > 0.0, Z, 1.0)
    residual = p_CP[:, :2] / safe[:, None] - s
    return float(np.sqrt(np.mean(np.sum(residual ** 2, axis=1)))), Z


def estimate_pose_pnp(p_OP, s, *, method="auto"):
    """Estimates X_CO from n model points and their normalised images.

    Args:
        p_OP: (n, 3) model points, in the object frame O.
        s: (n, 2) their normalised image coordinates (x, y), in the same order.
        method: "auto" (IPPE if the model is planar, EPnP otherwise, both when it
            is nearly planar; the best after refinement), "ippe" (planar models
            only), "epnp", or "iterative" (OpenCV's DLT/homography start; n ≥ 6
            for a non-planar model).

    Returns:
        A PnpResult. status is TOO_FEW_POINTS for n < 4 (n < 6 for "iterative" on
        a non-planar model), NON_FINITE for NaN/inf input, DEGENERATE if the model
        points are collinear, the image points collinear (a plane seen edge-on)
        or "ippe" is asked for a non-planar model, NOT_CONVERGED if no candidate
        puts every point in front of the camera.

    Raises:
        ValueError: for arrays of the wrong shape or an unknown method.
    """
    if method not in PNP_METHODS:
        raise ValueError(f"unknown PnP method {method!r}; expected one of {PNP_METHODS}")
    p_OP = as_points("p_OP", p_OP, 3)
    s = as_points("s", s, 2, p_OP.shape[0])
    n = p_OP.shape[0]
    if not (np.all(np.isfinite(p_OP)) and np.all(np.isfinite(s))):
        return _failed(EstimationStatus.NON_FINITE)
    if n < 4:
        return _failed(EstimationStatus.TOO_FEW_POINTS)
    model = spread(p_OP)
    if model[1] < RANK_TOL or spread(s)[1] < RANK_TOL:
        return _failed(EstimationStatus.DEGENERATE)
    thickness = model[2]
    if method == "auto":
        solvers = (["ippe"] if thickness < PLANAR_TOL else []) + (
            ["epnp"] if thickness > PLANAR_EXACT else [])
    elif method == "ippe" and thickness >= PLANAR_TOL:
        return _failed(EstimationStatus.DEGENERATE)
    elif method == "iterative" and thickness >= PLANAR_TOL and n < 6:
        return _failed(EstimationStatus.TOO_FEW_POINTS)
    else:
        solvers = [method]

    best = None
    for solver in solvers:
        try:
            candidates = _candidates(solver, p_OP, s)
        except cv2.error:
            continue
        for name, X_CO in candidates:
            try:
                X_CO = _refine(p_OP, s, X_CO)
            except cv2.error:
                pass
            if not np.all(np.isfinite(X_CO)):
                continue
            rms, Z = reprojection(X_CO, p_OP, s)
            if np.all(Z > 0.0) and (best is None or rms < best.rms):
                best = PnpResult(X_CO, rms, EstimationStatus.OK, name)
    return best if best is not None else _failed(EstimationStatus.NOT_CONVERGED)
