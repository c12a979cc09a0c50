"""Image segments (x_c, y_c, l, α), with their L (34.2.7).

From the endpoint image points a and b: centre x_c = (a + b)/2,
length l = ‖b − a‖, orientation α = atan2(y_b − y_a, x_b − x_a) ∈ (−π, π]. L is the
chain rule on the endpoints' L_x (34.12): L_c = (L_a + L_b)/2,
L_l = (Δx ΔL_x + Δy ΔL_y)/l, L_α = (Δx ΔL_y − Δy ΔL_x)/l², with ΔL = L_b − L_a.
"""

import numpy as np

from drake_vs.features.feature_set import FeatureSet, mark_lost
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.features.polar import wrap_angle


def segment_from_endpoints(s):
    """(x_a, y_a, x_b, y_b) per segment (..., 4N) → (x_c, y_c, l, α) (..., 4N)."""
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] % 4 != 0:
        raise ValueError(f"s must have shape (..., 4N), got {s.shape}")
    e = s.reshape(s.shape[:-1] + (-1, 2, 2))
    d = e[..., 1, :] - e[..., 0, :]
    f = np.concatenate([0.5 * (e[..., 0, :] + e[..., 1, :]),
                        np.hypot(d[..., :1], d[..., 1:]),
                        np.arctan2(d[..., 1:], d[..., :1])], axis=-1)
    return f.reshape(s.shape)


def segment_interaction_matrix(s, Z):
    """Returns L of segments (x_c, y_c, l, α), shape (..., 4N, 6).

    Args:
        s: (..., 4N) endpoint coordinates (x_a, y_a, x_b, y_b, …).
        Z: (..., 2N) endpoint depths (> 0), or a scalar.
    """
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] % 4 != 0:
        raise ValueError(f"s must have shape (..., 4N), got {s.shape}")
    Z = np.asarray(Z, dtype=float)
    if not np.all(np.isfinite(Z) & (Z > 0.0)):
        raise ValueError("segment_interaction_matrix: every endpoint depth Z must "
                         "be finite and > 0")
    e = s.reshape(s.shape[:-1] + (-1, 2, 2))
    d = e[..., 1, :] - e[..., 0, :]
    l2 = (d * d).sum(-1)
    if not np.all(l2 > 1e-24):
        raise ValueError("segment_interaction_matrix: a segment has zero length")
    Lp = point_interaction_matrix(s, np.broadcast_to(Z, s.shape[:-1] + (s.shape[-1] // 2,)))
    Lp = Lp.reshape(e.shape[:-1] + (2, 6))  # (..., N, endpoint, x/y, 6)
    dL = Lp[..., 1, :, :] - Lp[..., 0, :, :]
    dx, dy = d[..., 0, None], d[..., 1, None]
    L = np.stack([0.5 * (Lp[..., 0, 0, :] + Lp[..., 1, 0, :]),
                  0.5 * (Lp[..., 0, 1, :] + Lp[..., 1, 1, :]),
                  (dx * dL[..., 0, :] + dy * dL[..., 1, :]) / np.sqrt(l2)[..., None],
                  (dx * dL[..., 1, :] - dy * dL[..., 0, :]) / l2[..., None]], axis=-2)
    return L.reshape(s.shape + (6,))


def segment_features(X_CO, p_OA, p_OB, X_CdO=None, *, invalid="raise"):
    """FeatureSet of N segments with endpoints p_OA, p_OB (N, 3) in O.

    ``invalid`` handles an endpoint on or behind the camera plane (Z ≤ 0) as in
    ``polar_features``; α* is unwrapped so that ``error`` is wrapped.
    """
    p = np.stack([np.asarray(p_OA, float), np.asarray(p_OB, float)], axis=1)
    if p.ndim != 3 or p.shape[-1] != 3:
        raise ValueError("p_OA and p_OB must have shape (N, 3)")
    ends, Z = project_points(X_CO, p.reshape(-1, 3))
    ok = np.all(Z > 0.0, axis=-1)
    dummy = np.tile([0.0, 0.0, 1.0, 0.0], p.shape[0])  # Only where ok is False.
    L = segment_interaction_matrix(np.where(ok[..., None], ends, dummy),
                                   np.where(Z > 0.0, Z, 1.0))
    s = segment_from_endpoints(ends)
    s_star = s
    if X_CdO is not None:
        ends_star, Z_star = project_points(X_CdO, p.reshape(-1, 3))
        if not np.all(Z_star > 0.0):
            raise ValueError("segment_features: an endpoint is behind the desired camera")
        s_star = segment_from_endpoints(ends_star)
    s, s_star = np.broadcast_arrays(s, s_star)
    e = s - s_star
    e[..., 3::4] = wrap_angle(e[..., 3::4])
    s_star = s - e
    return mark_lost(FeatureSet(s=s.copy(), s_star=s_star, L=L), ok, invalid,
                   "segment_features: an endpoint is on or behind the camera plane")
