"""Image moments of a planar polygon: area, centroid, orientation (34.2.7).

The object is a planar polygon whose vertices are image points (x_k, y_k) (its
image is the polygon through the projected vertices: a plane's straight edges stay
straight). Its moments m_pq = ∬ x^p y^q dx dy follow from Green's theorem, with
c_k = x_k y_{k+1} − x_{k+1} y_k:

    m00 = ½ Σ c_k,   m10 = ⅙ Σ (x_k + x_{k+1}) c_k,   m01 = ⅙ Σ (y_k + y_{k+1}) c_k,
    m20 = 1/12 Σ (x_k² + x_k x_{k+1} + x_{k+1}²) c_k,   m02 likewise in y,
    m11 = 1/24 Σ (x_k y_{k+1} + 2 x_k y_k + 2 x_{k+1} y_{k+1} + x_{k+1} y_k) c_k.

(Vertices in either order: the sign is fixed so that a > 0.) The features are

    a = m00,  x_g = m10/a,  y_g = m01/a,  α = ½ atan2(2 μ11, μ20 − μ02)

with the centred moments μ20 = m20 − a x_g², μ02 = m02 − a y_g²,
μ11 = m11 − a x_g y_g.

**Why the polygon.** Each moment is an exact polynomial of the vertices, so its
interaction matrix is the chain rule L_f = (∂f/∂m)(∂m/∂s) L_x, with L_x the
vertices' point interaction matrix (34.12) at their depths: exact (no sampling
error), and verified by finite differences to ~1e-8. It is the same matrix as the
planar-object moments of Chaumette [21] with 1/Z = A x + B y + C (the tests check
L_a, L_xg, L_yg against that closed form), while moments of N sampled points [22]
would only approximate the shape's.

α ∈ (−π/2, π/2] and has period π: α − α* wraps to [−π/2, π/2) (``moment_features``
shifts α* by kπ). α is not defined for a shape with μ11 = 0 and μ20 = μ02
(a square, a regular polygon, a disc): there the flag ``alpha_defined`` is False,
α = 0 and its row of L is [0, 0, 0, 0, 0, −1] (a rotation about the optical axis
still turns the image: α̇ = −ω_z for any shape).

``moment_features_from_points`` works from the measured vertices and their depths
(s, Z); ``moment_features`` projects a polygon at a pose and calls it.
"""

import numpy as np

from drake_vs.features.feature_set import FeatureSet, check_invalid_policy
from drake_vs.features.points import (
    desired_points,
    measured_points,
    point_interaction_matrix,
    project_points,
)

MOMENT_NAMES = ("m00", "m10", "m01", "m20", "m11", "m02")
FEATURE_NAMES = ("x_g", "y_g", "a", "alpha")
# α is undefined where √(N² + D²) ≤ this fraction of μ20 + μ02 (an isotropic shape).
ALPHA_TOL = 1e-9


def wrap_orientation(a):
    """Returns a wrapped to [−π/2, π/2) (α has period π)."""
    return (np.asarray(a, dtype=float) + 0.5 * np.pi) % np.pi - 0.5 * np.pi


def _vertices(s):
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] % 2 != 0 or s.shape[-1] < 6:
        raise ValueError(f"s must have shape (..., 2n), n ≥ 3 vertices, got {s.shape}")
    return s.reshape(s.shape[:-1] + (-1, 2))


def _moments_and_gradient(s):
    """m (..., 6) and dm/ds (..., 6, 2n), oriented so that m00 > 0."""
    v = _vertices(s)
    x0, y0 = v[..., 0], v[..., 1]
    x1, y1 = np.roll(x0, -1, axis=-1), np.roll(y0, -1, axis=-1)
    c = x0 * y1 - x1 * y0
    zero, one = np.zeros_like(x0), np.ones_like(x0)
    g = np.stack([0.5 * one, (x0 + x1) / 6, (y0 + y1) / 6,
                  (x0 * x0 + x0 * x1 + x1 * x1) / 12,
                  (x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) / 24,
                  (y0 * y0 + y0 * y1 + y1 * y1) / 12], axis=-1)  # (..., n, 6)
    # ∂g/∂(x0, y0, x1, y1), (..., n, 6, 4).
    dg = np.stack([
        np.stack([zero, zero, zero, zero], -1),
        np.stack([one / 6, zero, one / 6, zero], -1),
        np.stack([zero, one / 6, zero, one / 6], -1),
        np.stack([(2 * x0 + x1) / 12, zero, (x0 + 2 * x1) / 12, zero], -1),
        np.stack([(y1 + 2 * y0) / 24, (2 * x0 + x1) / 24, (2 * y1 + y0) / 24,
                  (x0 + 2 * x1) / 24], -1),
        np.stack([zero, (2 * y0 + y1) / 12, zero, (y0 + 2 * y1) / 12], -1),
    ], axis=-2)
    dc = np.stack([y1, -x1, -y0, x0], axis=-1)  # (..., n, 4)
    T = dg * c[..., None, None] + g[..., :, None] * dc[..., None, :]
    # Vertex k is (x0, y0) of edge k and (x1, y1) of edge k − 1.
    G = T[..., :2] + np.roll(T[..., 2:], 1, axis=-3)  # (..., n, 6, 2)
    m = np.sum(g * c[..., None], axis=-2)
    sign = np.where(m[..., 0] < 0.0, -1.0, 1.0)
    G = np.moveaxis(G, -3, -2).reshape(G.shape[:-3] + (6, -1))
    return m * sign[..., None], G * sign[..., None, None]


def polygon_moments(s):
    """Returns (m00, m10, m01, m20, m11, m02), shape (..., 6), of the polygon whose
    vertices are the image points s = (x_1, y_1, …, x_n, y_n), n ≥ 3."""
    return _moments_and_gradient(s)[0]


def polygon_moment_features(s, Z, *, alpha_tol=ALPHA_TOL):
    """Returns (f, L, alpha_defined) of the polygon with vertices s at depths Z.

    Args:
        s: (..., 2n) vertex image points, in order around the polygon.
        Z: (..., n) vertex depths (> 0), or a scalar.

    Returns:
        f: (..., 4) = (x_g, y_g, a, α).
        L: (..., 4, 6), ḟ = L v_c.
        alpha_defined: (...) bool (see the module docstring).

    Raises:
        ValueError: a bad shape, a depth Z ≤ 0, or a polygon of zero area.
    """
    m, G = _moments_and_gradient(s)
    Z = np.asarray(Z, dtype=float)
    if not np.all(np.isfinite(Z) & (Z > 0.0)):
        raise ValueError("polygon_moment_features: every vertex depth Z must be "
                         "finite and > 0")
    n = G.shape[-1] // 2
    try:
        Z = np.broadcast_to(Z, np.shape(s)[:-1] + (n,))
    except ValueError:
        raise ValueError(f"Z of shape {Z.shape} does not match {n} vertices") from None
    m00, m10, m01, m20, m11, m02 = np.moveaxis(m, -1, 0)
    if not np.all(m00 > 0.0):
        raise ValueError("polygon_moment_features: the polygon has zero area")
    a = m00
    xg, yg = m10 / a, m01 / a
    mu20, mu02, mu11 = m20 - a * xg * xg, m02 - a * yg * yg, m11 - a * xg * yg
    N, D = 2.0 * mu11, mu20 - mu02
    r2 = N * N + D * D
    alpha_defined = np.sqrt(r2) > alpha_tol * np.abs(mu20 + mu02)
    alpha = np.where(alpha_defined, 0.5 * np.arctan2(N, D), 0.0)
    # ∂f/∂m, (..., 4, 6), in the order of MOMENT_NAMES.
    zero, one = np.zeros_like(a), np.ones_like(a)
    d_mu20 = np.stack([xg * xg, -2 * xg, zero, one, zero, zero], -1)
    d_mu02 = np.stack([yg * yg, zero, -2 * yg, zero, zero, one], -1)
    d_mu11 = np.stack([xg * yg, -yg, -xg, zero, one, zero], -1)
    w = np.where(alpha_defined, 1.0 / np.where(alpha_defined, 2.0 * r2, 1.0), 0.0)
    d_alpha = (D[..., None] * 2.0 * d_mu11 - N[..., None] * (d_mu20 - d_mu02)) * w[..., None]
    F = np.stack([np.stack([-xg / a, 1 / a, zero, zero, zero, zero], -1),
                  np.stack([-yg / a, zero, 1 / a, zero, zero, zero], -1),
                  np.stack([one, zero, zero, zero, zero, zero], -1), d_alpha], axis=-2)
    L = F @ G @ point_interaction_matrix(s, Z)
    L[..., 3, 5] = np.where(alpha_defined, L[..., 3, 5], -1.0)
    return np.stack([xg, yg, a, alpha], axis=-1), L, alpha_defined


def moment_features_from_points(s, Z, s_star, Z_star, *, invalid="raise",
                                alpha_tol=ALPHA_TOL):
    """(x_g, y_g, a, α) (34.2.7) of the polygon through measured image vertices.

    Args:
        s: (..., 2n) normalised image points of the vertices, in order around the
            polygon, n ≥ 3.
        Z: (..., n) their depths (L needs them).
        s_star, Z_star: the same for the desired view, every Z* > 0; both None
            give s_star = s.
        invalid: a current view with a vertex not measured (Z ≤ 0, or not
            finite): "raise" a ValueError, or "nan" (s NaN, L 0: FEATURES_LOST).
        alpha_tol: see ``polygon_moment_features``.

    Returns:
        (FeatureSet(s, s_star, L), alpha_defined) with s of shape (..., 4), L
        (..., 4, 6) and alpha_defined (...) False where α is not defined in the
        current or the desired view, or the view is lost. α* is shifted by kπ so
        that ``error`` is wrapped.
    """
    check_invalid_policy(invalid)
    _vertices(s)
    s, Z, seen = measured_points(s, Z)
    ok = np.all(seen, axis=-1)
    if not np.all(ok) and invalid == "raise":
        raise ValueError("moment features: a vertex is on or behind the camera plane")
    # Where not ok, a stand-in triangle keeps the arithmetic finite; s is then NaN.
    stand_in = np.zeros(s.shape[-1])
    stand_in[:6] = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0]
    f, L, alpha_defined = polygon_moment_features(
        np.where(ok[..., None], s, stand_in), Z, alpha_tol=alpha_tol)
    f_star = f
    if s_star is not None or Z_star is not None:
        s_star, Z_star = desired_points(
            s_star, Z_star, Z.shape[-1],
            "moment features: a vertex is behind the desired camera")
        f_star, _, defined_star = polygon_moment_features(s_star, Z_star,
                                                          alpha_tol=alpha_tol)
        alpha_defined = alpha_defined & defined_star
    f, f_star = np.broadcast_arrays(f, f_star)
    f_star = f_star.copy()
    f_star[..., 3] = f[..., 3] - wrap_orientation(f[..., 3] - f_star[..., 3])
    f = np.where(ok[..., None], f, np.nan)
    L = np.where(ok[..., None, None], L, 0.0)
    return FeatureSet(s=f, s_star=f_star, L=L), alpha_defined & ok


def moment_features(X_CO, p_OV, X_CdO=None, *, invalid="raise", alpha_tol=ALPHA_TOL):
    """(x_g, y_g, a, α) of the planar polygon with vertices p_OV (n, 3) in O.

    Projects the vertices (``project_points``) at X_CO and X_CdO and returns
    ``moment_features_from_points`` of them. ``invalid`` ("raise" or "nan", as in
    ``polar_features``) handles a current pose with a vertex on or behind the
    camera plane. α* is shifted by kπ so that ``error`` is wrapped.

    Returns:
        (FeatureSet(s, s_star, L), alpha_defined) with s of shape (..., 4).
    """
    check_invalid_policy(invalid)
    s, Z = project_points(X_CO, p_OV)
    s_star, Z_star = (None, None) if X_CdO is None else project_points(X_CdO, p_OV)
    return moment_features_from_points(s, Z, s_star, Z_star, invalid=invalid,
                                       alpha_tol=alpha_tol)
