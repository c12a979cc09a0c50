"""Depth-scaled homogeneous pixel coordinates of points, (uZ, vZ, Z) ([41], 34.4.1).

The chapter (34.4.1) cites [41] for the features

    s = (u_1 Z_1, v_1 Z_1, Z_1, …, u_n Z_n, v_n Z_n, Z_n),

the homogeneous pixel coordinates (u, v, 1) of each point multiplied by its depth.
Since (u, v, 1) Z = K (X, Y, Z) with the intrinsic matrix
K = [[f_x, 0, c_u], [0, f_y, c_v], [0, 0, 1]], each triple is K p_C: the 3-D point in
the camera frame seen through a constant linear map (with normalised coordinates,
K = I, it is the point itself). So, with ṗ = −v − ω × p = [−I₃ | [p]×] v_c for the
camera twist v_c = (v, ω) (camera frame, linear first),

    L_i = K [−I₃ | [p_i]×],   p_i = K⁻¹ s_i,

which needs no depth estimate beyond the feature itself. k = 3n ≥ 9: redundant
for n ≥ 3, and L has rank 6 for three non-collinear points (rank 3n for n ≤ 1,
5 for two points or any set of collinear points: a rotation about their line moves
none of them).

"Free of attractive local minima" ([42], as the chapter says): with K = I,
‖e‖² = Σ ‖R q_i + t − p*_i‖² over the camera poses is an orthogonal Procrustes cost;
its critical points (where v_c = −λ L⁺ e vanishes, Lᵀe = 0) are the desired pose
and the poses turned by π about the principal axes of the point scatter, which
are saddles or maxima, so the law converges from almost every pose. The tests
check both the critical points and closed loops from large errors (also with a
pixel K).

``depth_scaled_features_from_points`` builds the features from measured points and
depths (s, Z); ``depth_scaled_pixel_points`` from a target at a pose.
"""

import numpy as np

from drake_vs.features.feature_set import FeatureSet, check_invalid_policy, mark_lost
from drake_vs.features.points import (
    desired_points,
    measured_points,
    points_from_image,
    project_points,
)
from drake_vs.spatial import skew


def intrinsic_matrix(K=None):
    """Returns the 3×3 intrinsic matrix from None (identity: normalised
    coordinates), a 3×3 array, or an object with focal_x, focal_y, center_x,
    center_y (``drake_vs.camera_model.PinholeCamera``)."""
    if K is None:
        return np.eye(3)
    if hasattr(K, "focal_x"):
        return np.array([[K.focal_x, 0.0, K.center_x], [0.0, K.focal_y, K.center_y],
                         [0.0, 0.0, 1.0]])
    K = np.asarray(K, dtype=float)
    if K.shape != (3, 3) or not np.allclose(K[2], [0.0, 0.0, 1.0]) or K[1, 0] != 0.0:
        raise ValueError("K must be a 3×3 upper-triangular intrinsic matrix with "
                         "last row (0, 0, 1)")
    if not (K[0, 0] > 0.0 and K[1, 1] > 0.0 and np.all(np.isfinite(K))):
        raise ValueError("K must have finite, positive focal lengths")
    return K


def _triples(s):
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] % 3 != 0 or s.shape[-1] == 0:
        raise ValueError(f"s must have shape (..., 3N), got {s.shape}")
    return s.reshape(s.shape[:-1] + (-1, 3))


def depth_scaled_from_image(uv, Z):
    """Returns s = (u_1 Z_1, v_1 Z_1, Z_1, …) (..., 3N) from measured image points
    uv (..., 2N) (pixels, or normalised coordinates with K = I) and depths Z."""
    uv = np.asarray(uv, dtype=float)
    if uv.ndim < 1 or uv.shape[-1] % 2 != 0:
        raise ValueError(f"uv must have shape (..., 2N), got {uv.shape}")
    uv = uv.reshape(uv.shape[:-1] + (-1, 2))
    Z = np.broadcast_to(np.asarray(Z, dtype=float), uv.shape[:-1])
    s = np.concatenate([uv * Z[..., None], Z[..., None]], axis=-1)
    return s.reshape(s.shape[:-2] + (-1,))


def depth_scaled_interaction_matrix(s, *, K=None):
    """Returns L (..., 3N, 6) of s = (u_1 Z_1, v_1 Z_1, Z_1, …): L_i = K [−I | [p_i]×].

    Args:
        s: (..., 3N) depth-scaled homogeneous pixel coordinates.
        K: intrinsics (see ``intrinsic_matrix``); None for normalised coordinates.
    """
    K = intrinsic_matrix(K)
    p = _triples(s) @ np.linalg.inv(K).T  # p_C of every point.
    M = np.concatenate([np.broadcast_to(-np.eye(3), p.shape + (3,)), skew(p)], axis=-1)
    L = K @ M
    return L.reshape(L.shape[:-3] + (-1, 6))


def depth_scaled_features_from_points(s, Z, s_star, Z_star, *, K=None,
                                      invalid="raise"):
    """FeatureSet of (u_i Z_i, v_i Z_i, Z_i) ([41], 34.4.1) from measured points.

    Args:
        s: (..., 2N) normalised image points (x_1, y_1, …) of the current view
            (K⁻¹ of the pixels).
        Z: (..., N) their depths.
        s_star, Z_star: the same for the desired view, every Z* > 0; both None
            give s_star = s.
        K: intrinsics (see ``intrinsic_matrix``); None: normalised coordinates,
            s_i = (x_i Z_i, y_i Z_i, Z_i), the 3-D point.
        invalid: a point not measured (Z ≤ 0, or not finite) in the current view:
            "raise" a ValueError, or "nan" (s of that view NaN, L 0:
            FEATURES_LOST downstream).

    Returns:
        FeatureSet with s, s_star (..., 3N) = K (x Z, y Z, Z) per point and
        L (..., 3N, 6).
    """
    check_invalid_policy(invalid)
    K = intrinsic_matrix(K)

    def features(s, Z):
        p = points_from_image(s, Z)
        return (p @ K.T).reshape(p.shape[:-2] + (-1,))

    s, Z, seen = measured_points(s, Z)
    f = features(s, Z)
    L = depth_scaled_interaction_matrix(f, K=K)
    f_star = f
    if s_star is not None or Z_star is not None:
        f_star = features(*desired_points(
            s_star, Z_star, Z.shape[-1],
            "depth-scaled features: a target point is behind the desired camera"))
    f, f_star = np.broadcast_arrays(f, f_star)
    return mark_lost(FeatureSet(s=f.copy(), s_star=f_star.copy(), L=L),
                     np.all(seen, axis=-1), invalid, "depth-scaled features: a "
                     "target point is on or behind the camera plane (Z ≤ 0)")


def depth_scaled_pixel_points(X_CO, p_OP, X_CdO=None, *, K=None, invalid="raise"):
    """FeatureSet of (u_i Z_i, v_i Z_i, Z_i) for target points seen from X_CO.

    Projects the points (``project_points``) at X_CO and X_CdO and returns
    ``depth_scaled_features_from_points`` of them.

    Args:
        X_CO: (..., 4, 4) pose of the object frame in the camera frame.
        p_OP: (N, 3) target points in O.
        X_CdO: desired pose; None gives s_star = s.
        K: intrinsics (see ``intrinsic_matrix``); None: normalised coordinates,
            s_i = p_C (the 3-D point).
        invalid: the features are defined for any depth, but a point with Z ≤ 0
            cannot be measured: "raise" a ValueError, or "nan" (s of that pose NaN,
            L 0: FEATURES_LOST downstream).
    """
    check_invalid_policy(invalid)
    X_CO = np.asarray(X_CO, dtype=float)
    p_OP = np.asarray(p_OP, dtype=float)
    if X_CO.shape[-2:] != (4, 4) or p_OP.ndim != 2 or p_OP.shape[1] != 3:
        raise ValueError("expected X_CO (..., 4, 4) and p_OP (N, 3)")
    s, Z = project_points(X_CO, p_OP)
    s_star, Z_star = (None, None) if X_CdO is None else project_points(X_CdO, p_OP)
    return depth_scaled_features_from_points(s, Z, s_star, Z_star, K=K,
                                             invalid=invalid)
