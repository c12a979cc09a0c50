"""Spherical projection and the unified camera model (34.2.8), with their L.

**Sphere.** A point X = (X, Y, Z) in the camera frame projects onto the unit sphere
at x_s = X/R, R = ‖X‖ (34.2.8). With Ẋ = −v − ω × X for the camera twist
v_c = (v, ω) (camera frame, linear first), ẋ_s = (I − x_s x_sᵀ) Ẋ / R, so

    L_xs = [ (x_s x_sᵀ − I₃)/R , [x_s]× ]                          (3×6)

which is the chapter's matrix (34.2.8, printed after the figure). The three rows
are redundant: x_sᵀ L_xs = 0 (the norm stays 1), so each point's block has rank 2.
R = Z √(1 + x² + y²) in terms of the perspective (x, y, Z), so the sphere adds no
unknown. Pure rotations move every x_s rigidly: inner products x_si · x_sj (the
shape on the sphere) do not change.

**Unified model** (Geyer and Daniilidis, fig. 34.8), mirror parameter ξ ∈ [0, 1]
(ξ = 0 is the pinhole; ξ = 1 a parabolic mirror):

    x = X/(Z + ξR),  y = Y/(Z + ξR)  (normalised coordinates).

The point is visible where Z + ξR > 0 (z_s + ξ > 0). Lifting back onto the sphere:
x_s = (ηx, ηy, η − ξ) with η = (ξ + √(1 + (1 − ξ²)(x² + y²)))/(1 + x² + y²).
Derivative (chain rule, derived here, checked by finite differences): with
d = Z + ξR = R(z_s + ξ) and ∂d/∂X = e₃ᵀ + ξ x_sᵀ,

    J = ∂(x, y)/∂X = ([I₂ 0] − (x, y)ᵀ (e₃ + ξ x_s)ᵀ) / d,
    L_x(ξ) = [ −J , R J [x_s]× ]                                    (2×6)

which is (34.12) at ξ = 0.

``spherical_features_from_points`` gives the sphere features of measured
perspective points (s, Z); ``spherical_features`` those of a target at a pose.
"""

import numpy as np

from drake_vs.features.feature_set import FeatureSet, check_invalid_policy, mark_lost
from drake_vs.features.points import desired_points, measured_points
from drake_vs.spatial import skew


def _points_in_camera(X_CO, p_OP):
    X_CO = np.asarray(X_CO, dtype=float)
    p_OP = np.asarray(p_OP, dtype=float)
    if X_CO.shape[-2:] != (4, 4):
        raise ValueError(f"X_CO must have shape (..., 4, 4), got {X_CO.shape}")
    if p_OP.ndim != 2 or p_OP.shape[1] != 3:
        raise ValueError(f"p_OP must have shape (N, 3), got {p_OP.shape}")
    return p_OP @ np.swapaxes(X_CO[..., :3, :3], -1, -2) + X_CO[..., None, :3, 3]


def _blocks(s, k, name):
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] % k != 0:
        raise ValueError(f"{name} must have shape (..., {k}N), got {s.shape}")
    return s.reshape(s.shape[:-1] + (-1, k))


def _positive(value, shape, what):
    value = np.asarray(value, dtype=float)
    try:
        value = np.broadcast_to(value, shape)
    except ValueError:
        raise ValueError(f"{what} of shape {value.shape} does not match "
                         f"{shape[-1]} points") from None
    if not np.all(np.isfinite(value) & (value > 0.0)):
        raise ValueError(f"every {what} must be finite and > 0")
    return value


def _check_xi(xi):
    xi = float(xi)
    if not 0.0 <= xi <= 1.0:
        raise ValueError(f"mirror parameter xi must be in [0, 1], got {xi}")
    return xi


def project_to_sphere(X_CO, p_OP):
    """Projects target points onto the unit sphere of the spherical camera.

    Returns:
        s: (..., 3N) the unit vectors (x_s1, y_s1, z_s1, …). A point at the
        centre (R = 0) gets s = 0; test R.
        R: (..., N) distance of each point from the centre.
    """
    p = _points_in_camera(X_CO, p_OP)
    R = np.linalg.norm(p, axis=-1)
    xs = np.where(R[..., None] > 0.0, p / np.where(R > 0.0, R, 1.0)[..., None], 0.0)
    return xs.reshape(xs.shape[:-2] + (-1,)), R


def sphere_from_perspective(s, Z):
    """Maps perspective points (x, y) at depth Z > 0 to (x_s, R) on the sphere:
    x_s = (x, y, 1)/√(1 + x² + y²), R = Z √(1 + x² + y²)."""
    xy = _blocks(s, 2, "s")
    Z = _positive(Z, xy.shape[:-1], "depth Z")
    n = np.sqrt(1.0 + np.sum(xy * xy, axis=-1))
    xs = np.concatenate([xy, np.ones(xy.shape[:-1] + (1,))], axis=-1) / n[..., None]
    return xs.reshape(xs.shape[:-2] + (-1,)), Z * n


def sphere_interaction_matrix(s, R):
    """Returns L_xs of the spherical projection, shape (..., 3N, 6).

    Args:
        s: (..., 3N) points on the unit sphere.
        R: (..., N) distances (or a scalar), > 0.
    """
    xs = _blocks(s, 3, "s")
    R = _positive(R, xs.shape[:-1], "distance R")
    L = np.zeros(xs.shape[:-1] + (3, 6))
    L[..., :3] = (xs[..., :, None] * xs[..., None, :] - np.eye(3)) / R[..., None, None]
    L[..., 3:] = skew(xs)
    return L.reshape(xs.shape[:-2] + (-1, 6))


def _sphere_feature_set(xs, R, xs_star, seen, invalid, message):
    """The one FeatureSet of the sphere points: xs (..., 3N) at distances R (stand-in
    1 where not ``seen``), xs_star or None (s* = s), lost where not all seen."""
    L = sphere_interaction_matrix(xs, R)
    s, s_star = np.broadcast_arrays(xs, xs if xs_star is None else xs_star)
    return mark_lost(FeatureSet(s=s.copy(), s_star=s_star.copy(), L=L),
                     np.all(seen, axis=-1), invalid, message)


def spherical_features_from_points(s, Z, s_star, Z_star, *, invalid="raise"):
    """FeatureSet of measured perspective points, lifted onto the sphere (34.2.8).

    Each point (x, y) at depth Z goes to x_s = (x, y, 1)/√(1 + x² + y²) at
    R = Z √(1 + x² + y²) (``sphere_from_perspective``).

    Args:
        s: (..., 2N) normalised image points (x_1, y_1, …) of the current view.
        Z: (..., N) their depths.
        s_star, Z_star: the same for the desired view, every Z* > 0; both None
            give s_star = s.
        invalid: a current view with a point not measured (Z ≤ 0, or not finite):
            "raise" a ValueError, or "nan" (s NaN, L 0: FEATURES_LOST downstream).

    Returns:
        FeatureSet with s, s_star (..., 3N) and L (..., 3N, 6).
    """
    check_invalid_policy(invalid)
    s, Z, seen = measured_points(s, Z)
    xs, R = sphere_from_perspective(s, Z)
    xs_star = None
    if s_star is not None or Z_star is not None:
        xs_star = sphere_from_perspective(*desired_points(
            s_star, Z_star, Z.shape[-1],
            "spherical features: a target point is behind the desired camera"))[0]
    return _sphere_feature_set(xs, R, xs_star, seen, invalid, "spherical features: "
                               "a target point is on or behind the camera plane "
                               "(Z ≤ 0)")


def spherical_features(X_CO, p_OP, X_CdO=None, *, invalid="raise"):
    """FeatureSet of the sphere points at X_CO (s* at X_CdO, or s if None).

    ``invalid`` ("raise" or "nan") handles a current pose with a target point at
    the projection centre (R = 0), as in ``polar_features``. The sphere sees points
    behind the image plane too (Z ≤ 0, R > 0), which perspective measurements
    (s, Z) cannot carry: so this projects onto the sphere (``project_to_sphere``),
    not through ``spherical_features_from_points``; both end in the same code.
    """
    check_invalid_policy(invalid)
    s, R = project_to_sphere(X_CO, p_OP)
    s_star = None if X_CdO is None else project_to_sphere(X_CdO, p_OP)[0]
    return _sphere_feature_set(s, np.where(R > 0.0, R, 1.0), s_star, R > 0.0, invalid,
                               "spherical_features: a target point is at the camera "
                               "centre")


def project_unified(X_CO, p_OP, xi):
    """Projects target points with the unified model, mirror parameter ξ ∈ [0, 1].

    Returns:
        s: (..., 2N) normalised coordinates x = X/(Z + ξR), y = Y/(Z + ξR);
        0 where the point is not visible.
        R: (..., N) distances from the centre.
        visible: (..., N) bool, Z + ξR > 0.
    """
    xi = _check_xi(xi)
    p = _points_in_camera(X_CO, p_OP)
    R = np.linalg.norm(p, axis=-1)
    d = p[..., 2] + xi * R
    visible = d > 0.0
    xy = np.where(visible[..., None],
                  p[..., :2] / np.where(visible, d, 1.0)[..., None], 0.0)
    return xy.reshape(xy.shape[:-2] + (-1,)), R, visible


def unified_lift(s, xi):
    """Lifts unified-model image points (..., 2N) back onto the sphere: (..., 3N)."""
    xi = _check_xi(xi)
    xy = _blocks(s, 2, "s")
    r2 = np.sum(xy * xy, axis=-1)
    eta = (xi + np.sqrt(1.0 + (1.0 - xi * xi) * r2)) / (1.0 + r2)
    xs = np.concatenate([eta[..., None] * xy, (eta - xi)[..., None]], axis=-1)
    return xs.reshape(xs.shape[:-2] + (-1,))


def unified_interaction_matrix(s, R, xi):
    """Returns L_x of unified-model image points, shape (..., 2N, 6).

    Args:
        s: (..., 2N) normalised unified coordinates of visible points.
        R: (..., N) distances of the points from the centre (or a scalar), > 0.
        xi: mirror parameter in [0, 1].
    """
    xy = _blocks(s, 2, "s")
    R = _positive(R, xy.shape[:-1], "distance R")
    xs = unified_lift(s, xi).reshape(xy.shape[:-1] + (3,))
    xi = float(xi)
    d = R * (xs[..., 2] + xi)  # > 0 for every lifted point.
    grad_d = xi * xs
    grad_d[..., 2] += 1.0
    J = -xy[..., :, None] * grad_d[..., None, :]
    J[..., 0, 0] += 1.0
    J[..., 1, 1] += 1.0
    J = J / d[..., None, None]
    L = np.concatenate([-J, R[..., None, None] * (J @ skew(xs))], axis=-1)
    return L.reshape(xy.shape[:-2] + (-1, 6))


def unified_features(X_CO, p_OP, xi, X_CdO=None, *, invalid="raise"):
    """FeatureSet of the unified-model image points at X_CO.

    ``invalid`` ("raise" or "nan") handles a current pose where a point is not
    visible (Z + ξR ≤ 0), as in ``polar_features``.

    Raises:
        ValueError: see ``invalid``; a point not visible from the desired pose.
    """
    s, R, visible = project_unified(X_CO, p_OP, xi)
    visible = visible & (R > 0.0)
    L = unified_interaction_matrix(s, np.where(visible, R, 1.0), xi)
    if X_CdO is None:
        s_star = s
    else:
        s_star, _, visible_star = project_unified(X_CdO, p_OP, xi)
        if not np.all(visible_star):
            raise ValueError("unified_features: a target point is not visible from "
                             "the desired pose")
    s, s_star = np.broadcast_arrays(s, s_star)
    return mark_lost(FeatureSet(s=s.copy(), s_star=s_star.copy(), L=L),
                 np.all(visible, axis=-1), invalid,
                 "unified_features: a target point is not visible (Z + xi·R <= 0)")
