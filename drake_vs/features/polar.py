"""Cylindrical (polar) coordinates of image points, γ = (ρ, θ), and L_γ (34.16).

For a point x = (x, y) in normalised coordinates, x = ρ cos θ and y = ρ sin θ:

    ρ = √(x² + y²),   θ = atan2(y, x) ∈ (−π, π].

From ρ̇ = (x ẋ + y ẏ)/ρ, θ̇ = (x ẏ − y ẋ)/ρ² and the rows of L_x (34.12), with
c = cos θ, s = sin θ and the twist v_c = (v, ω) in the camera frame (linear first):

    L_ρ = [−c/Z, −s/Z, ρ/Z, (1 + ρ²) s, −(1 + ρ²) c, 0]
    L_θ = [s/(ρZ), −c/(ρZ), 0, c/ρ, s/ρ, −1]

(the chapter's 34.16, which the tests check by finite differences). A rotation
about the optical axis changes θ only, θ̇ = −ω_z, and leaves ρ alone; a translation
along it changes ρ only.

At the principal point (ρ = 0) θ is not defined and L_θ is singular. Nothing here
returns inf or NaN there: where ρ ≤ ``rho_min`` the point is reported as *not
defined* (a boolean flag, one per point), θ is the value atan2 gives (0 at exactly
ρ = 0) and the 1/ρ terms of L_θ are replaced by 0, leaving L_θ = [0, 0, 0, 0, 0, −1].
A controller should drop (or down-weight) the θ rows of flagged points.

Angles wrap: θ − θ* must be taken in (−π, π]. ``polar_features`` shifts each θ* of
s_star by a multiple of 2π to within π of the current θ, so ``FeatureSet.error`` is
already the wrapped difference; ``polar_error`` does the same for plain arrays.

``polar_features_from_points`` computes all of this from measured image points and
depths (s, Z), as a detector gives them; ``polar_features`` projects a target at a
pose and calls it.
"""

import numpy as np

from drake_vs.features.feature_set import FeatureSet, check_invalid_policy, mark_lost
from drake_vs.features.points import desired_points, measured_points, project_points

# Below this ρ (normalised units) a point is "at the principal point": θ undefined.
RHO_MIN = 1e-9


def wrap_angle(a):
    """Returns a wrapped to [−π, π) (elementwise)."""
    a = np.asarray(a, dtype=float)
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def _split_xy(s, name="s"):
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] % 2 != 0:
        raise ValueError(f"{name} must have shape (..., 2N), got {s.shape}")
    xy = s.reshape(s.shape[:-1] + (-1, 2))
    return xy[..., 0], xy[..., 1]


def cartesian_to_polar(s, *, rho_min=RHO_MIN):
    """Returns γ = (ρ_1, θ_1, …, ρ_N, θ_N) of the image points s = (x_1, y_1, …).

    Args:
        s: (..., 2N) normalised coordinates.
        rho_min: points with ρ ≤ rho_min have no defined θ.

    Returns:
        gamma: (..., 2N), θ ∈ (−π, π] (atan2; 0 at ρ = 0).
        defined: (..., N) bool, False where ρ ≤ rho_min.
    """
    x, y = _split_xy(s)
    rho = np.hypot(x, y)
    gamma = np.stack([rho, np.arctan2(y, x)], axis=-1)
    return gamma.reshape(gamma.shape[:-2] + (-1,)), rho > rho_min


def polar_to_cartesian(gamma):
    """Returns s = (x_1, y_1, …) from γ = (ρ_1, θ_1, …), shape (..., 2N)."""
    rho, theta = _split_xy(gamma, "gamma")
    xy = np.stack([rho * np.cos(theta), rho * np.sin(theta)], axis=-1)
    return xy.reshape(xy.shape[:-2] + (-1,))


def polar_interaction_matrix(gamma, Z, *, rho_min=RHO_MIN):
    """Returns L_γ (34.16) stacked for N points, shape (..., 2N, 6).

    Rows 2i and 2i+1 are L_ρ and L_θ of point i (see the module docstring). Where
    ρ ≤ rho_min the 1/ρ terms of L_θ are set to 0 (see ``cartesian_to_polar`` for
    the flag); nothing is inf or NaN.

    Args:
        gamma: (..., 2N) polar coordinates (ρ_1, θ_1, …).
        Z: (..., N) depths, or a scalar for every point; must be > 0.

    Raises:
        ValueError: a bad shape, a depth Z ≤ 0 or not finite, or ρ < 0.
    """
    rho, theta = _split_xy(gamma, "gamma")
    Z = np.asarray(Z, dtype=float)
    try:
        Z = np.broadcast_to(Z, rho.shape)
    except ValueError:
        raise ValueError(
            f"Z of shape {Z.shape} does not match {rho.shape[-1]} points") from None
    if not np.all(np.isfinite(Z) & (Z > 0.0)):
        raise ValueError("polar_interaction_matrix: every depth Z must be finite "
                         "and > 0 (a point on or behind the camera plane)")
    if np.any(rho < 0.0):
        raise ValueError("polar_interaction_matrix: ρ must be ≥ 0")
    c, s = np.cos(theta), np.sin(theta)
    iz = 1.0 / Z
    defined = rho > rho_min
    inv_rho = np.where(defined, 1.0 / np.where(defined, rho, 1.0), 0.0)
    k = 1.0 + rho * rho
    L = np.zeros(rho.shape + (2, 6))
    L[..., 0, 0] = -c * iz
    L[..., 0, 1] = -s * iz
    L[..., 0, 2] = rho * iz
    L[..., 0, 3] = k * s
    L[..., 0, 4] = -k * c
    L[..., 1, 0] = s * iz * inv_rho
    L[..., 1, 1] = -c * iz * inv_rho
    L[..., 1, 3] = c * inv_rho
    L[..., 1, 4] = s * inv_rho
    L[..., 1, 5] = -1.0
    return L.reshape(rho.shape[:-1] + (-1, 6))


def polar_error(gamma, gamma_star):
    """Returns γ − γ* with each θ difference wrapped to [−π, π)."""
    gamma = np.asarray(gamma, dtype=float)
    e = gamma - np.asarray(gamma_star, dtype=float)
    e[..., 1::2] = wrap_angle(e[..., 1::2])
    return e


def _unwrapped_star(gamma, gamma_star):
    """γ* with each θ* moved by 2πk to within π of θ (so γ − γ* is wrapped)."""
    return gamma - polar_error(gamma, gamma_star)


def polar_features_from_points(s, Z, s_star, Z_star, *, rho_min=RHO_MIN,
                                invalid="raise"):
    """The polar features (34.16) of measured image points, with L_γ at (s, Z).

    Args:
        s: (..., 2N) normalised image points (x_1, y_1, …) of the current view.
        Z: (..., N) their depths.
        s_star, Z_star: the same for the desired view, every Z* > 0; both None
            give s_star = s (γ* = γ).
        rho_min: the threshold of the "θ defined" flag.
        invalid: what a current view with a point not measured (Z ≤ 0, or not
            finite) gives: "raise" a ValueError, or "nan": s of that view is NaN
            and its L is 0 (the servo step then reports FEATURES_LOST).

    Returns:
        (FeatureSet(s, s_star, L), defined): s = γ (..., 2N), L (..., 2N, 6);
        defined (..., N) is False for points at the principal point (in the
        current image, or in the desired one). Each θ* is shifted by 2πk to within
        π of θ, so ``error`` is wrapped.

    Raises:
        ValueError: see ``invalid``; a bad shape; a desired depth Z* ≤ 0.
    """
    check_invalid_policy(invalid)
    s, Z, seen = measured_points(s, Z)
    gamma, defined = cartesian_to_polar(s, rho_min=rho_min)
    L = polar_interaction_matrix(gamma, Z, rho_min=rho_min)
    if s_star is None and Z_star is None:
        gamma_star, defined_star = gamma, defined
    else:
        s_star, _ = desired_points(s_star, Z_star, Z.shape[-1], "polar features: a "
                                   "target point is behind the desired camera (Z* ≤ 0)")
        gamma_star, defined_star = cartesian_to_polar(s_star, rho_min=rho_min)
    gamma, gamma_star = np.broadcast_arrays(gamma, gamma_star)
    fs = FeatureSet(s=gamma.copy(), s_star=_unwrapped_star(gamma, gamma_star), L=L)
    fs = mark_lost(fs, np.all(seen, axis=-1), invalid, "polar features: a target "
                   "point is on or behind the camera plane (Z ≤ 0)")
    return fs, defined & defined_star


def polar_features(X_CO, p_OP, X_CdO=None, *, rho_min=RHO_MIN, invalid="raise"):
    """The polar features of target points seen from X_CO, with L_γ at X_CO.

    Projects the points (``project_points``) at X_CO and X_CdO and returns
    ``polar_features_from_points`` of them.

    Args:
        X_CO: (..., 4, 4) pose of the object frame in the camera frame.
        p_OP: (N, 3) target points in O.
        X_CdO: desired pose (..., 4, 4); None gives s_star = s.
        rho_min: the threshold of the "θ defined" flag.
        invalid: what a current pose with a point on or behind the camera plane
            (Z ≤ 0) gives: "raise" a ValueError, or "nan": s of that pose is NaN
            and its L is 0 (FeaturesFromPose's controller then reports
            FEATURES_LOST).

    Returns:
        (FeatureSet(s, s_star, L), defined): defined (..., N) is False for points
        at the principal point (in the current image, or in the desired one).

    Raises:
        ValueError: see ``invalid``; a point behind the desired camera (Z* ≤ 0).
    """
    check_invalid_policy(invalid)
    s, Z = project_points(X_CO, p_OP)
    s_star, Z_star = (None, None) if X_CdO is None else project_points(X_CdO, p_OP)
    return polar_features_from_points(s, Z, s_star, Z_star, rho_min=rho_min,
                                      invalid=invalid)
