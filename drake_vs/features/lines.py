"""Image lines (ρ, θ), with their L (34.2.7).

**Lines.** A 3-D line, given by a point p and a direction u in the camera frame
(or as two planes, ``line_from_planes``), projects to the image line
x cos θ + y sin θ = ρ: its interpretation plane through the centre has the normal
n = p × u, and (cos θ, sin θ, −ρ) = n/‖(n_x, n_y)‖. The direction u orients the
line, so (ρ, θ) is unique: θ ∈ (−π, π] and ρ is signed; reversing u gives
(−ρ, θ ± π). Wrap θ − θ* (``line_features`` shifts θ* by 2πk for that). The line
has no image when it crosses the centre (n = 0) or lies in the plane Z = 0
(n_x = n_y = 0).

Interaction matrix (the classical derivation, redone here and checked by finite
differences): take any plane A X + B Y + C Z + D = 0 that contains the line and
not the centre (D ≠ 0), so 1/Z = −(A x + B y + C)/D on the line's image. Write the
image line x(τ) = ρ(c, s) + τ(−s, c) (c = cos θ, s = sin θ). Material points obey
ρ̇ − τ θ̇ = (c, s) · L_x(x(τ), Z(τ)) v_c for all τ; matching the terms in τ⁰, τ¹:

    λ_ρ = (A ρ c + B ρ s + C)/D,   λ_θ = (A s − B c)/D,
    L_ρ = [λ_ρ c, λ_ρ s, −λ_ρ ρ, (1 + ρ²) s, −(1 + ρ²) c, 0]
    L_θ = [λ_θ c, λ_θ s, −λ_θ ρ, −ρ c, −ρ s, −1]

(the form of Espiau, Chaumette and Rives [1], which finite differences confirm).
The plane is free: ``line_plane`` picks A, B, C = q, D = −‖q‖², with q the point of
the line closest to the centre.

**Segments** (x_c, y_c, l, α) are in ``drake_vs.features.segments`` (re-exported
here).

``polygon_edge_line_features_from_points`` gives the lines of a polygon's edges
from its measured vertices (s, Z); ``line_features`` those of lines in the object
frame seen from a pose. Both end in the same code.
"""

import numpy as np

from drake_vs.features.feature_set import FeatureSet, check_invalid_policy, mark_lost
from drake_vs.features.points import (
    desired_points,
    measured_points,
    points_from_image,
)
from drake_vs.features.segments import (  # noqa: F401 (re-exported)
    segment_features,
    segment_from_endpoints,
    segment_interaction_matrix,
)

# A line whose ‖(n_x, n_y)‖ is below this fraction of ‖n‖ has no usable image.
_DEGENERATE = 1e-12


def _wrap(a):
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def _vectors(a, name):
    a = np.asarray(a, dtype=float)
    if a.ndim < 1 or a.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3), got {a.shape}")
    return a


def line_from_planes(plane_1, plane_2):
    """Returns (p, u): the line where the planes (..., 4) = (A, B, C, D) meet.

    u = n₁ × n₂, p the point of the line closest to the origin.
    """
    P1, P2 = np.asarray(plane_1, dtype=float), np.asarray(plane_2, dtype=float)
    if P1.shape[-1:] != (4,) or P2.shape[-1:] != (4,):
        raise ValueError("planes must have shape (..., 4): (A, B, C, D)")
    n1, n2 = P1[..., :3], P2[..., :3]
    u = np.cross(n1, n2)
    a11, a12, a22 = (n1 * n1).sum(-1), (n1 * n2).sum(-1), (n2 * n2).sum(-1)
    det = a11 * a22 - a12 * a12
    if not np.all(det > 1e-24 * a11 * a22):
        raise ValueError("line_from_planes: the planes are parallel")
    # p = α n₁ + β n₂ with n₁·p = −D₁, n₂·p = −D₂.
    alpha = (-P1[..., 3] * a22 + P2[..., 3] * a12) / det
    beta = (-P2[..., 3] * a11 + P1[..., 3] * a12) / det
    return alpha[..., None] * n1 + beta[..., None] * n2, u


def line_plane(p, u):
    """Returns (A, B, C, D) (..., 4) of a plane that contains the line (p, u) and
    not the centre: normal q (the line's point closest to the centre), D = −‖q‖²."""
    p, u = _vectors(p, "p"), _vectors(u, "u")
    uu = (u * u).sum(-1)
    if not np.all(uu > 0.0):
        raise ValueError("line_plane: the direction u must not be zero")
    q = p - ((p * u).sum(-1) / uu)[..., None] * u
    qq = (q * q).sum(-1)
    if not np.all(qq > 1e-24 * (p * p).sum(-1)):
        raise ValueError("line_plane: the line passes through the camera centre")
    return np.concatenate([q, -qq[..., None]], axis=-1)


def lines_in_camera(X_CO, p_OL, u_OL):
    """Returns (p_C, u_C), (..., N, 3): lines given in O expressed in C."""
    X_CO = np.asarray(X_CO, dtype=float)
    p_OL, u_OL = _vectors(p_OL, "p_OL"), _vectors(u_OL, "u_OL")
    if X_CO.shape[-2:] != (4, 4) or p_OL.shape != u_OL.shape or p_OL.ndim != 2:
        raise ValueError("expected X_CO (..., 4, 4), p_OL and u_OL (N, 3)")
    R_T = np.swapaxes(X_CO[..., :3, :3], -1, -2)
    return p_OL @ R_T + X_CO[..., None, :3, 3], u_OL @ R_T


def project_lines(p_C, u_C):
    """Returns (s, ok): s (..., 2N) = (ρ_1, θ_1, …) of lines (p_C, u_C) (..., N, 3)
    in the camera frame; ok (..., N) is False where a line has no image (s is 0)."""
    n = np.cross(_vectors(p_C, "p_C"), _vectors(u_C, "u_C"))
    m = np.hypot(n[..., 0], n[..., 1])
    ok = m > _DEGENERATE * np.linalg.norm(n, axis=-1)
    safe_m = np.where(ok, m, 1.0)
    rho = np.where(ok, -n[..., 2] / safe_m, 0.0)
    theta = np.where(ok, np.arctan2(n[..., 1], n[..., 0]), 0.0)
    s = np.stack([rho, theta], axis=-1)
    return s.reshape(s.shape[:-2] + (-1,)), ok


def line_interaction_matrix(s, planes):
    """Returns L of lines (ρ, θ), shape (..., 2N, 6).

    Args:
        s: (..., 2N) = (ρ_1, θ_1, …).
        planes: (..., N, 4) = (A, B, C, D), in the camera frame, a plane containing
            each line with D ≠ 0 (``line_plane``).
    """
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] % 2 != 0:
        raise ValueError(f"s must have shape (..., 2N), got {s.shape}")
    rho, theta = s[..., 0::2], s[..., 1::2]
    planes = np.asarray(planes, dtype=float)
    if planes.shape[-2:] != rho.shape[-1:] + (4,):
        raise ValueError(f"planes must have shape (..., {rho.shape[-1]}, 4), "
                         f"got {planes.shape}")
    A, B, C, D = np.moveaxis(planes, -1, 0)
    scale = np.linalg.norm(planes[..., :3], axis=-1)
    if not np.all(np.abs(D) > 1e-12 * scale):
        raise ValueError("line_interaction_matrix: each plane needs D != 0 (a plane "
                         "through the camera centre gives no depth)")
    c, sn = np.cos(theta), np.sin(theta)
    lam_rho = (A * rho * c + B * rho * sn + C) / D
    lam_theta = (A * sn - B * c) / D
    k = 1.0 + rho * rho
    zero, one = np.zeros_like(k), np.ones_like(k)
    L_rho = np.stack([lam_rho * c, lam_rho * sn, -lam_rho * rho, k * sn, -k * c,
                      zero], axis=-1)
    L_theta = np.stack([lam_theta * c, lam_theta * sn, -lam_theta * rho, -rho * c,
                        -rho * sn, -one], axis=-1)
    L = np.stack([L_rho, L_theta], axis=-2)
    return L.reshape(L.shape[:-3] + (-1, 6))


def _wrap_error(s, s_star, period=2, index=1):
    """s − s* with the angles (every period-th entry from index) wrapped."""
    e = s - s_star
    e[..., index::period] = _wrap(e[..., index::period])
    return e


def _line_feature_set(p_C, u_C, star, seen, invalid, message):
    """The one FeatureSet of lines (p_C, u_C) (..., N, 3) in the camera frame.

    star: the desired lines (p_C*, u_C*), or None (s* = s). seen (..., N): False
    where a line's data were not measured (the view is then lost, as it is where
    a line has no image).
    """
    s, ok = project_lines(p_C, u_C)
    ok = ok & seen
    good = ok[..., None]
    planes = line_plane(np.where(good, p_C, 1.0), np.where(good, u_C, [0.0, 0.0, 1.0]))
    L = line_interaction_matrix(s, planes)
    s_star = s
    if star is not None:
        s_star, ok_star = project_lines(*star)
        if not np.all(ok_star):
            raise ValueError("line features: a line has no image in the desired view")
    s, s_star = np.broadcast_arrays(s, s_star)
    return mark_lost(FeatureSet(s=s.copy(), s_star=s - _wrap_error(s, s_star), L=L),
                     np.all(ok, axis=-1), invalid, message)


def line_features(X_CO, p_OL, u_OL, X_CdO=None, *, invalid="raise"):
    """FeatureSet of N lines (point p_OL, direction u_OL in O), seen from X_CO.

    ``invalid`` ("raise" or "nan", as in ``polar_features``) handles a current
    pose where a line has no image or crosses the centre. s* θ's are unwrapped
    so that ``error`` is wrapped.

    A line's image needs no point of it in front of the camera, so this works on
    the lines in C (``lines_in_camera``) rather than on projected points; it ends in
    the code of ``polygon_edge_line_features_from_points``, the lines through
    measured points.
    """
    p_C, u_C = lines_in_camera(X_CO, p_OL, u_OL)
    star = None if X_CdO is None else lines_in_camera(X_CdO, p_OL, u_OL)
    return _line_feature_set(p_C, u_C, star, True, invalid,
                             "line_features: a line has no image (it crosses the "
                             "camera centre or lies in the plane Z = 0)")


def _polygon_edges(s, Z):
    """Edges (p, u) (..., N, 3) of the polygon through P_k = (x_k Z_k, y_k Z_k, Z_k):
    p = P_k, u = P_{k+1} − P_k (P_N = P_0)."""
    P = points_from_image(s, Z)
    return P, np.roll(P, -1, axis=-2) - P


def polygon_edge_line_features_from_points(s, Z, s_star, Z_star, *, invalid="raise"):
    """FeatureSet of the image lines (ρ, θ) (34.2.7) of a polygon's edges, from its
    measured vertices: line k runs from vertex k to vertex k + 1, and line N − 1
    from the last vertex back to the first (``line_features`` with p_OL = p_OP and
    u_OL = roll(p_OP, −1) − p_OP, the orientation included).

    Args:
        s: (..., 2N) normalised image points of the vertices, in order.
        Z: (..., N) their depths (L needs them: 1/Z on each line).
        s_star, Z_star: the same for the desired view, every Z* > 0; both None
            give s_star = s.
        invalid: a current view with a vertex not measured (Z ≤ 0, or not finite)
            or an edge with no image (its vertices coincide, or it crosses the
            centre): "raise" a ValueError, or "nan" (s NaN, L 0: FEATURES_LOST).

    Returns:
        FeatureSet with s, s_star (..., 2N) = (ρ_1, θ_1, …) and L (..., 2N, 6); θ* is
        unwrapped so that ``error`` is wrapped.
    """
    check_invalid_policy(invalid)
    s, Z, seen = measured_points(s, Z)
    star = None
    if s_star is not None or Z_star is not None:
        star = _polygon_edges(*desired_points(
            s_star, Z_star, Z.shape[-1],
            "line features: a vertex is behind the desired camera (Z* ≤ 0)"))
    return _line_feature_set(*_polygon_edges(s, Z), star,
                             seen & np.roll(seen, -1, axis=-1), invalid,
                             "line features: a vertex is on or behind the camera "
                             "plane (Z ≤ 0), or an edge has no image")
