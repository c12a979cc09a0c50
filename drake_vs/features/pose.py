"""Pose features for PBVS (34.3): ᶜt_o, ᶜ*t_c and θu, with their interaction matrices.

The rotation feature is θu of ᶜ*R_c, the rotation of the current camera frame C in
the desired camera frame C* (X_C*C = X_C*O · X_CO⁻¹). Its desired value is 0, so its
error is the feature itself: the rotation error, not a difference of two θu vectors.
"""

import numpy as np

from drake_vs.features.feature_set import FeatureSet
from drake_vs.spatial import (
    inverse_pose,
    skew,
    theta_u_from_rotation,
    theta_u_interaction_matrix,
)

POSE_FEATURES = ("cto", "cstar_tc")


def desired_camera_pose(X_CO, X_CdO):
    """Returns X_C*C, the current camera pose in the desired camera frame."""
    return np.asarray(X_CdO, dtype=float) @ inverse_pose(X_CO)


def pose_feature_cto(X_CO, X_CdO):
    """s = (ᶜt_o, θu), s* = (ᶜ*t_o, 0), the features of (34.22)–(34.23).

    L_e = [[−I₃, [ᶜt_o]×], [0, L_θu]], so that, with the pseudo-inverse, the law
    v_c = −λ L_e⁻¹ e gives v = −λ((ᶜ*t_o − ᶜt_o) + [ᶜt_o]× θu), ω = −λ θu:
    the object origin moves on a straight line in the image.
    """
    X_CO = np.asarray(X_CO, dtype=float)
    X_CdO = np.asarray(X_CdO, dtype=float)
    t_CO = X_CO[..., :3, 3]
    theta_u = theta_u_from_rotation(desired_camera_pose(X_CO, X_CdO)[..., :3, :3])
    L = np.zeros(t_CO.shape[:-1] + (6, 6))
    L[..., :3, :3] = -np.eye(3)
    L[..., :3, 3:] = skew(t_CO)
    L[..., 3:, 3:] = theta_u_interaction_matrix(theta_u)
    s = np.concatenate([t_CO, theta_u], axis=-1)
    s_star = np.concatenate(
        [np.broadcast_to(X_CdO[..., :3, 3], t_CO.shape), np.zeros_like(theta_u)], axis=-1)
    return FeatureSet(s=s, s_star=s_star, L=L)


def pose_feature_cstar_tc(X_CO, X_CdO):
    """s = (ᶜ*t_c, θu), s* = 0, the features of (34.24)–(34.25).

    L_e = [[ᶜ*R_c, 0], [0, L_θu]], so the law gives v = −λ ᶜ*R_cᵀ ᶜ*t_c and
    ω = −λ θu: the camera origin moves on a straight line in 3-D.
    """
    X_CdC = desired_camera_pose(X_CO, X_CdO)
    R_CdC = X_CdC[..., :3, :3]
    theta_u = theta_u_from_rotation(R_CdC)
    L = np.zeros(R_CdC.shape[:-2] + (6, 6))
    L[..., :3, :3] = R_CdC
    L[..., 3:, 3:] = theta_u_interaction_matrix(theta_u)
    s = np.concatenate([X_CdC[..., :3, 3], theta_u], axis=-1)
    return FeatureSet(s=s, s_star=np.zeros_like(s), L=L)


def pose_feature(kind, X_CO, X_CdO):
    """Dispatches on ``kind`` in POSE_FEATURES."""
    if kind == "cto":
        return pose_feature_cto(X_CO, X_CdO)
    if kind == "cstar_tc":
        return pose_feature_cstar_tc(X_CO, X_CdO)
    raise ValueError(f"unknown pose feature {kind!r}; expected one of {POSE_FEATURES}")
