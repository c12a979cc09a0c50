"""Partitioned IBVS (34.4.2, Corke and Hutchinson [12]): the optic-axis motion
v_z = (v_z, ω_z) from two image features, the rest from the image points.

Whatever s, ṡ = L_s v_c = L_xy v_xy + L_z v_z, where L_xy holds columns 1, 2, 4, 5
of L_s (v_xy = (v_x, v_y, ω_x, ω_y)) and L_z columns 3 and 6 (v_z = (v_z, ω_z)).
Asking ė = −λe gives v_xy = −L_xy⁺ [λ e + L_z v_z], and v_z is chosen from

* α ∈ [0, 2π), the angle between the image's x axis and the directed segment
  from point i to point j: α = atan2(y_j − y_i, x_j − x_i). Its ω_z entry of
  L_α is exactly −1 (the ω_z column of L_x is (y, −x) for every point: the
  image turns by −ω_z), so
      ω_z = λ_ωz (α − α*)          (wrapped to (−π, π]),
  which makes α − α* decay as exp(−λ_ωz t). The chapter prints
  ω_z = λ_ωz (α* − α): that sign holds for α measured the other way round
  (atan2(−Δy, Δx), counter-clockwise on a y-down screen); with α as defined
  here and the chapter's L_x it would drive α away (checked by finite
  differences in tests/test_control_partitioned.py).
* σ = √(area of the polygon of the points), the chapter's "σ² the area": for a
  fronto-parallel target σ ∝ 1/Z, d(ln σ)/dt = v_z/Z, and
      v_z = λ_vz ln(σ*/σ)
  (the chapter's sign) moves the camera forward when the image is too small.
  Area is invariant to ω_z, so the ω_z entry of L_σ is 0.

Which two points define α: by default the pair whose segment is the longest in
the desired image (Corke and Hutchinson's advice, for conditioning), chosen once
from s* so that α's definition does not jump during the motion; ties go to the
lowest indices. Pass ``pair`` to choose. The polygon's vertices are the points
in the order given (they must form a simple polygon, e.g. a square's corners in
order).
"""

import math
import typing

import numpy as np

from drake_vs.control.law import gain_value, pseudo_inverse

XY_COLUMNS = (0, 1, 3, 4)
Z_COLUMNS = (2, 5)


def _points(s):
    s = np.asarray(s, dtype=float)
    if s.ndim != 1 or s.size % 2:
        raise ValueError(f"s must be (2N,), got shape {s.shape}")
    return s.reshape(-1, 2)


def longest_segment_pair(s_star):
    """(i, j), i < j, of the longest segment between two points of s_star."""
    p = _points(s_star)
    if len(p) < 2:
        raise ValueError("α needs at least two points")
    best, pair = -1.0, (0, 1)
    for i in range(len(p)):
        for j in range(i + 1, len(p)):
            d = float(np.sum((p[j] - p[i]) ** 2))
            if d > best * (1.0 + 1e-12):
                best, pair = d, (i, j)
    return pair


def wrap_angle(a):
    """a wrapped to (−π, π]."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)


def segment_angle(s, pair):
    """α ∈ [0, 2π) of the segment from point pair[0] to point pair[1]."""
    p = _points(s)
    d = p[pair[1]] - p[pair[0]]
    return math.atan2(d[1], d[0]) % (2.0 * math.pi)


def segment_angle_interaction(s, L, pair):
    """L_α (6,): α̇ = L_α v_c, with L the (2N, 6) interaction matrix of s."""
    p = _points(s)
    i, j = pair
    dx, dy = p[j] - p[i]
    r2 = dx * dx + dy * dy
    L = np.asarray(L, dtype=float)
    d_dot = L[2 * j:2 * j + 2] - L[2 * i:2 * i + 2]  # rows of ḋx, ḋy
    return (dx * d_dot[1] - dy * d_dot[0]) / r2


def polygon_area(s):
    """Signed shoelace area of the polygon of the points, in their order."""
    p = _points(s)
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def polygon_sigma(s):
    """σ = √|area| (the chapter's σ² = area)."""
    if len(_points(s)) < 3:
        raise ValueError("σ needs at least three points")
    return math.sqrt(abs(polygon_area(s)))


def polygon_sigma_interaction(s, L):
    """L_σ (6,): σ̇ = L_σ v_c, with L the (2N, 6) interaction matrix of s."""
    p = _points(s)
    nxt, prv = np.roll(p, -1, axis=0), np.roll(p, 1, axis=0)
    # ∂A/∂x_k = (y_{k+1} − y_{k−1})/2, ∂A/∂y_k = (x_{k−1} − x_{k+1})/2.
    grad = 0.5 * np.stack([nxt[:, 1] - prv[:, 1], prv[:, 0] - nxt[:, 0]], axis=1)
    area = polygon_area(s)
    grad_sigma = math.copysign(1.0, area) * grad.ravel() / (2.0 * math.sqrt(abs(area)))
    return grad_sigma @ np.asarray(L, dtype=float)


class PartitionedCommand(typing.NamedTuple):
    """The result of ``partitioned_velocity``.

    Attributes:
        camera_twist: (6,) v_c = (v_x, v_y, v_z, ω_x, ω_y, ω_z).
        alpha_error: α − α*, wrapped to (−π, π].
        log_sigma_ratio: ln(σ*/σ).
        pair: the two points that define α.
        gain: the λ applied to e (an AdaptiveGain's λ(‖e‖∞)).
    """

    camera_twist: np.ndarray
    alpha_error: float
    log_sigma_ratio: float
    pair: tuple
    gain: float = math.nan


def partitioned_velocity(s, s_star, L, *, gain, gain_vz, gain_wz, pair=None):
    """The partitioned law of 34.4.2.

    Args:
        s, s_star: (2N,) current and desired points, N ≥ 3, in polygon order.
        L: (2N, 6) L̂ of s (e.g. ``point_interaction_matrix(s, Z)``).
        gain: λ of v_xy = −L_xy⁺ [λ e + L_z v_z]: a number, or an AdaptiveGain
            taken at e = s − s* (λ_vz and λ_ωz stay constant).
        gain_vz: λ_vz of v_z = λ_vz ln(σ*/σ).
        gain_wz: λ_ωz of ω_z = λ_ωz (α − α*).
        pair: (i, j) for α; default ``longest_segment_pair(s_star)``.

    Returns:
        PartitionedCommand.

    Raises:
        ValueError: for bad shapes, or a polygon of zero area (σ = 0).
    """
    s = np.asarray(s, dtype=float)
    s_star = np.asarray(s_star, dtype=float)
    L = np.asarray(L, dtype=float)
    if s.shape != s_star.shape or L.shape != (s.size, 6):
        raise ValueError(f"shapes s {s.shape}, s_star {s_star.shape}, L {L.shape}")
    pair = longest_segment_pair(s_star) if pair is None else tuple(pair)
    alpha_error = wrap_angle(segment_angle(s, pair) - segment_angle(s_star, pair))
    sigma, sigma_star = polygon_sigma(s), polygon_sigma(s_star)
    if not (sigma > 0.0 and sigma_star > 0.0):
        raise ValueError(f"degenerate polygon: σ = {sigma}, σ* = {sigma_star}")
    log_sigma_ratio = math.log(sigma_star / sigma)
    v_z = np.array([gain_vz * log_sigma_ratio, gain_wz * alpha_error])
    L_xy = L[:, XY_COLUMNS]
    L_z = L[:, Z_COLUMNS]
    L_xy_pinv, _, _ = pseudo_inverse(L_xy)
    e = s - s_star
    gain = gain_value(gain, e)
    v_xy = -L_xy_pinv @ (gain * e + L_z @ v_z)
    v_c = np.empty(6)
    v_c[list(XY_COLUMNS)] = v_xy
    v_c[list(Z_COLUMNS)] = v_z
    return PartitionedCommand(v_c, alpha_error, log_sigma_ratio, pair, gain)
