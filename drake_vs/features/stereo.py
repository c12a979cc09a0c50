"""IBVS with a stereo rig (34.2.5): a point's coordinates in both images, stacked.

The rig is two cameras L (left) and R (right), rigidly linked; its calibration is
X_LR, the pose of the right camera in the left camera frame. The sensor frame is
the left camera: **the twist v_c = (v, ω) is the left camera's, expressed in L**
(linear first). For each point

    s_i = (x_l, y_l, x_r, y_r),   L_i = [ L_x(x_l, Z_l) ; L_x(x_r, Z_r) ʳV_l ]

with L_x of (34.12) in each camera and ʳV_l the twist transform (34.15) of X_RL =
X_LR⁻¹, which maps the rig's twist expressed in L to the same motion expressed in R
(``drake_vs.spatial.twist_transform``). Rank: 3 for one point, whatever the rig
(the epipolar constraint ties the four coordinates: a point has three degrees of
freedom), 5 for two points, 6 for three points in general position, as the
chapter says.

``stereo_features_from_points`` works from the left camera's measured points and
depths (s, Z), the right image following from the calibration;
``stereo_point_features`` from a target at a pose.
"""

import numpy as np

from drake_vs.features.feature_set import FeatureSet, check_invalid_policy, mark_lost
from drake_vs.features.points import (
    desired_points,
    measured_points,
    point_interaction_matrix,
    points_from_image,
    project_points,
)
from drake_vs.spatial import inverse_pose, twist_transform


def _rig(X_LR):
    X_LR = np.asarray(X_LR, dtype=float)
    if X_LR.shape[-2:] != (4, 4):
        raise ValueError(f"X_LR must have shape (..., 4, 4), got {X_LR.shape}")
    R = X_LR[..., :3, :3]
    if not np.allclose(R @ np.swapaxes(R, -1, -2), np.eye(3), atol=1e-9):
        raise ValueError("X_LR must be a rigid transform (its rotation is not "
                         "orthonormal)")
    return X_LR


def stereo_twist_transform(X_LR):
    """Returns ʳV_l (..., 6, 6): v_R = ʳV_l v_L for the rig's twist, where X_LR is
    the right camera's pose in the left camera frame."""
    X_RL = inverse_pose(_rig(X_LR))
    return twist_transform(X_RL[..., :3, :3], X_RL[..., :3, 3])


def project_stereo(X_LO, p_OP, X_LR):
    """Projects target points into both cameras of the rig.

    Args:
        X_LO: (..., 4, 4) pose of the object frame in the left camera frame.
        p_OP: (N, 3) target points in O.
        X_LR: (4, 4) pose of the right camera in the left camera frame.

    Returns:
        s: (..., 4N) = (x_l1, y_l1, x_r1, y_r1, …); 0 where a point is behind a
        camera (as ``project_points``): test the depths.
        Z_l, Z_r: (..., N) depths in the left and right cameras.
    """
    X_LO = np.asarray(X_LO, dtype=float)
    X_RO = inverse_pose(_rig(X_LR)) @ X_LO
    s_l, Z_l = project_points(X_LO, p_OP)
    s_r, Z_r = project_points(X_RO, p_OP)
    s = np.concatenate([s_l.reshape(s_l.shape[:-1] + (-1, 2)),
                        s_r.reshape(s_r.shape[:-1] + (-1, 2))], axis=-1)
    return s.reshape(s.shape[:-2] + (-1,)), Z_l, Z_r


def stereo_interaction_matrix(s, Z_l, Z_r, X_LR):
    """Returns L_xs (..., 4N, 6) for the twist of the left camera, expressed in L.

    Args:
        s: (..., 4N) = (x_l, y_l, x_r, y_r) per point.
        Z_l, Z_r: (..., N) depths (> 0) in the left and right cameras.
        X_LR: (4, 4) pose of the right camera in the left camera frame.
    """
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] % 4 != 0 or s.shape[-1] == 0:
        raise ValueError(f"s must have shape (..., 4N), got {s.shape}")
    n = s.shape[-1] // 4
    depths = []
    for name, Z in (("Z_l", Z_l), ("Z_r", Z_r)):
        Z = np.asarray(Z, dtype=float)
        try:
            Z = np.broadcast_to(Z, s.shape[:-1] + (n,))
        except ValueError:
            raise ValueError(f"{name} of shape {Z.shape} does not match {n} "
                             "points") from None
        if not np.all(np.isfinite(Z) & (Z > 0.0)):
            raise ValueError(f"stereo_interaction_matrix: every depth {name} must be "
                             "finite and > 0 (a point behind a camera)")
        depths.append(Z)
    pairs = s.reshape(s.shape[:-1] + (n, 2, 2))  # (..., N, camera, x/y)
    L_l = point_interaction_matrix(pairs[..., 0, :].reshape(s.shape[:-1] + (-1,)),
                                   depths[0])
    L_r = point_interaction_matrix(pairs[..., 1, :].reshape(s.shape[:-1] + (-1,)),
                                   depths[1])
    L_r = L_r @ stereo_twist_transform(X_LR)
    L = np.concatenate([L_l.reshape(L_l.shape[:-2] + (n, 2, 6)),
                        L_r.reshape(L_r.shape[:-2] + (n, 2, 6))], axis=-2)
    return L.reshape(L.shape[:-3] + (-1, 6))


def _both_images(s, Z, X_RL):
    """(s (..., 4N), Z_r (..., N)) of left image points s (..., 2N) at depths Z:
    P_R = X_RL · P_L with P_L = (xZ, yZ, Z); 0 in s where Z_r ≤ 0."""
    P_R = (points_from_image(s, Z) @ np.swapaxes(X_RL[..., :3, :3], -1, -2)
           + X_RL[..., None, :3, 3])
    Z_r = P_R[..., 2]
    in_front = Z_r > 0.0
    xy_r = np.where(in_front[..., None],
                    P_R[..., :2] / np.where(in_front, Z_r, 1.0)[..., None], 0.0)
    xy_l = np.broadcast_to(s.reshape(s.shape[:-1] + (-1, 2)), xy_r.shape)
    both = np.concatenate([xy_l, xy_r], axis=-1)
    return both.reshape(both.shape[:-2] + (-1,)), Z_r


def stereo_features_from_points(s, Z, s_star, Z_star, X_LR, *, invalid="raise"):
    """FeatureSet of measured left-camera points in both images of the rig (34.2.5).

    The right camera's points are X_RL · P_L, P_L = (xZ, yZ, Z) (X_RL = X_LR⁻¹).

    Args:
        s: (..., 2N) normalised left-image points (x_1, y_1, …), current view.
        Z: (..., N) their depths in the left camera.
        s_star, Z_star: the same for the desired view, every point in front of
            both cameras; both None give s_star = s.
        X_LR: (4, 4) right camera pose in the left camera frame.
        invalid: a current view with a point not measured (Z ≤ 0, or not finite)
            or on or behind the right camera plane: "raise" a ValueError, or "nan"
            (s NaN, L 0: FEATURES_LOST).

    Returns:
        FeatureSet with s, s_star (..., 4N) = (x_l, y_l, x_r, y_r) per point and
        L (..., 4N, 6) for the left camera's twist, expressed in L.
    """
    check_invalid_policy(invalid)
    X_RL = inverse_pose(_rig(X_LR))
    s, Z, seen = measured_points(s, Z)
    s4, Z_r = _both_images(s, Z, X_RL)
    seen = seen & (Z_r > 0.0)
    L = stereo_interaction_matrix(s4, Z, np.where(seen, Z_r, 1.0), X_LR)
    s4_star = s4
    if s_star is not None or Z_star is not None:
        message = ("stereo features: a target point is behind a camera at the "
                   "desired pose")
        s4_star, Zd_r = _both_images(*desired_points(s_star, Z_star, Z.shape[-1],
                                                     message), X_RL)
        if not np.all(Zd_r > 0.0):
            raise ValueError(message)
    s4, s4_star = np.broadcast_arrays(s4, s4_star)
    return mark_lost(FeatureSet(s=s4.copy(), s_star=s4_star.copy(), L=L),
                     np.all(seen, axis=-1), invalid,
                     "stereo features: a target point is on or behind a camera "
                     "plane (Z ≤ 0)")


def stereo_point_features(X_LO, p_OP, X_LR, X_LdO=None, *, invalid="raise"):
    """FeatureSet of the target points in both images of the rig.

    Projects the points into the left camera (``project_points``) at X_LO and
    X_LdO and returns ``stereo_features_from_points`` of them.

    Args:
        X_LO: (..., 4, 4) target pose in the left camera frame.
        p_OP: (N, 3) target points.
        X_LR: (4, 4) right camera pose in the left camera frame.
        X_LdO: desired target pose in the left camera frame; None gives s* = s.
        invalid: a current pose with a point on or behind either camera plane
            gives "raise" a ValueError, or "nan" (s NaN, L 0: FEATURES_LOST).
    """
    check_invalid_policy(invalid)
    s, Z = project_points(X_LO, p_OP)
    s_star, Z_star = (None, None) if X_LdO is None else project_points(X_LdO, p_OP)
    return stereo_features_from_points(s, Z, s_star, Z_star, X_LR, invalid=invalid)
