"""Hybrid (2.5-D) features of 34.4.1, with their block-triangular interaction matrices.

Two feature sets, both 6-vectors with an invertible 6×6 L_e, so that the law
v_c = −λ L_e⁻¹ e (34.5) is the chapter's partitioned law:

* ``hybrid_25d_feature``: 2-1/2-D visual servoing [36],
  s = (x, y, log ρ_Z, θu), s* = (x*, y*, 0, 0), ρ_Z = Z/Z*, with
  L_e = [[L_v, L_ω], [0, L_θu]] and
  L_v = 1/(Z* ρ_Z) [[−1, 0, x], [0, −1, y], [0, 0, −1]],
  L_ω = [[xy, −(1 + x²), y], [1 + y², −xy, −x], [−y, x, 0]].
  The law gives ω = −λ θu (34.27) and v = −L_v⁻¹(λ e_t + L_ω ω) (34.28): the
  reference point moves on a straight line in the image.
* ``hybrid_tc_xg_feature``: the scheme of [40], s = (ᶜ*t_c, x_g, θu_z), s* =
  (0, x_g*, 0), with L_e = [[ᶜ*R_c, 0], [L_v', L_ω']], block lower-triangular:
  L_v' = [[−1/Z, 0, x/Z], [0, −1/Z, y/Z], [0, 0, 0]] and L_ω' the ω columns of
  L_x (34.12) over the third row of L_θu. The camera origin moves on a 3-D
  straight line and x_g on an image straight line.

Conventions are those of ``drake_vs.features.pose``: θu is that of ᶜ*R_c, the
current camera's rotation in the desired frame, and its error is the feature
itself; L_θu carries the +θ/2 [u]× sign that finite differences give (see
``drake_vs.spatial.theta_u_interaction_matrix``). The L rows here were checked
against finite differences of the features (tests/test_features_hybrid.py); the
chapter's printed L_v and L_ω agree with them.

The ``*_from_measurements`` variants take what a homography decomposition
(``drake_vs.estimation.decompose_homography``: θu, ρ_Z of the reference point,
ᶜ*t_c/d*) and the image supply, with Z* (resp. d*) the one unknown constant.
"""

import typing

import numpy as np

from drake_vs.features.feature_set import FeatureSet
from drake_vs.features.pose import desired_camera_pose
from drake_vs.spatial import (
    rotation_from_theta_u,
    theta_u_from_rotation,
    theta_u_interaction_matrix,
)

_TRANSLATION = slice(0, 3)
_ROTATION = slice(3, 6)


def _point_in_camera(X_CO, p_OP):
    X_CO = np.asarray(X_CO, dtype=float)
    return (X_CO[..., :3, :3] @ np.asarray(p_OP, dtype=float)) + X_CO[..., :3, 3]


def _omega_columns(x, y):
    """(..., 3, 3): the rows of ẋ, ẏ, d(log Z)/dt due to ω (the L_ω of 34.4.1)."""
    L = np.zeros(np.shape(x) + (3, 3))
    L[..., 0, :] = np.stack([x * y, -(1.0 + x * x), y], axis=-1)
    L[..., 1, :] = np.stack([1.0 + y * y, -x * y, -x], axis=-1)
    L[..., 2, :] = np.stack([-y, x, np.zeros_like(x)], axis=-1)
    return L


def hybrid_25d_feature_from_measurements(x, y, rho_Z, theta_u, Z_star, *,
                                         x_star, y_star):
    """The 2.5-D feature of [36] from measured quantities.

    Args:
        x, y: (...,) current normalised image coordinates of the reference point.
        rho_Z: (...,) ρ_Z = Z/Z* of that point (from a homography, or true);
            ρ_Z ≤ 0 gives a non-finite s, which the servo step reports as
            features lost.
        theta_u: (..., 3) θu of ᶜ*R_c.
        Z_star: (...,) depth of the reference point at the desired pose (the one
            3-D parameter; only L depends on it, not e).
        x_star, y_star: its desired image coordinates.

    Returns:
        FeatureSet with s = (x, y, log ρ_Z, θu), s* = (x*, y*, 0, 0, 0, 0) and
        L (..., 6, 6) = [[L_v, L_ω], [0, L_θu]].
    """
    x, y, rho_Z, Z_star, x_star, y_star = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (x, y, rho_Z, Z_star, x_star, y_star)))
    theta_u = np.asarray(theta_u, dtype=float)
    inv_Z = 1.0 / (Z_star * rho_Z)
    L = np.zeros(x.shape + (6, 6))
    L[..., 0, 0] = -inv_Z
    L[..., 0, 2] = x * inv_Z
    L[..., 1, 1] = -inv_Z
    L[..., 1, 2] = y * inv_Z
    L[..., 2, 2] = -inv_Z
    L[..., :3, _ROTATION] = _omega_columns(x, y)
    L[..., _ROTATION, _ROTATION] = theta_u_interaction_matrix(theta_u)
    s = np.concatenate([np.stack([x, y, np.log(rho_Z)], axis=-1), theta_u], axis=-1)
    zeros = np.zeros(x.shape + (4,))
    s_star = np.concatenate([np.stack([x_star, y_star], axis=-1), zeros], axis=-1)
    return FeatureSet(s=s, s_star=s_star, L=L)


class HomographyReference(typing.NamedTuple):
    """The reference point of 2.5-D servoing from a homography, at the goal.

    Attributes:
        x_star, y_star: its desired image: the centroid of the desired points.
        Z_star: its desired depth, taken as the mean of the points' Z* (the
            depth of their 3-D centroid): exact for a target parallel to the
            image plane at the goal, as a taught plate is; only L's gains
            depend on it, not e.
        n_star_hint: the plane normal in C*, oriented away from the camera as the
            homography decomposition's normal is (34.26), to pick its solution.
    """

    x_star: float
    y_star: float
    Z_star: float
    n_star_hint: np.ndarray


def homography_reference(s_star, Z_star, n_star):
    """The HomographyReference of desired points s* (2n,), depths Z* (n,) and the
    target plane's normal ``n_star`` in C* (either sign)."""
    x_star, y_star = np.asarray(s_star, dtype=float).reshape(-1, 2).mean(axis=0)
    n_star = np.asarray(n_star, dtype=float).reshape(3)
    if n_star @ [x_star, y_star, 1.0] < 0:
        n_star = -n_star
    return HomographyReference(float(x_star), float(y_star),
                               float(np.mean(Z_star)), n_star)


def hybrid_25d_feature(X_CO, X_CdO, p_OP_reference):
    """The 2.5-D feature of [36] from ground-truth poses.

    Args:
        X_CO: (..., 4, 4) current pose of the object in the camera frame.
        X_CdO: (4, 4) desired pose of the object in the camera frame.
        p_OP_reference: (3,) the reference point in O (e.g. the target's centre).

    Returns:
        See ``hybrid_25d_feature_from_measurements``.
    """
    p = _point_in_camera(X_CO, p_OP_reference)
    p_star = _point_in_camera(X_CdO, p_OP_reference)
    theta_u = theta_u_from_rotation(desired_camera_pose(X_CO, X_CdO)[..., :3, :3])
    Z, Z_star = p[..., 2], np.broadcast_to(p_star[..., 2], p[..., 2].shape)
    return hybrid_25d_feature_from_measurements(
        p[..., 0] / Z, p[..., 1] / Z, Z / Z_star, theta_u, Z_star,
        x_star=p_star[..., 0] / p_star[..., 2], y_star=p_star[..., 1] / p_star[..., 2])


def hybrid_25d_velocity(feature, gain):
    """v_c of (34.27)–(34.28) for a ``hybrid_25d_feature``: ω = −λ θu,
    v = −L_v⁻¹(λ e_t + L_ω ω). Equal to −λ L_e⁻¹ e (block back-substitution)."""
    e = feature.error
    L = feature.L
    omega = -gain * e[..., _ROTATION]
    rhs = gain * e[..., _TRANSLATION] + (L[..., :3, _ROTATION] @ omega[..., None])[..., 0]
    v = -np.linalg.solve(L[..., :3, _TRANSLATION], rhs[..., None])[..., 0]
    return np.concatenate([v, omega], axis=-1)


def hybrid_tc_xg_feature_from_measurements(p_CdC, theta_u, x, y, Z, *,
                                           x_star, y_star):
    """The feature s = (ᶜ*t_c, x_g, θu_z) of [40] from measured quantities.

    Args:
        p_CdC: (..., 3) ᶜ*t_c, the current camera's position in C* (from a
            homography: d* · ᶜ*t_c/d*).
        theta_u: (..., 3) θu of ᶜ*R_c; R = ᶜ*R_c is rebuilt from it.
        x, y: (...,) current image of the reference point x_g.
        Z: (...,) its current depth (Z = ρ_Z Z* from a homography).
        x_star, y_star: its desired image.

    Returns:
        FeatureSet with s = (ᶜ*t_c, x, y, θu_z), s* = (0, 0, 0, x*, y*, 0) and
        L (..., 6, 6) = [[ᶜ*R_c, 0], [L_v', L_ω']].
    """
    p_CdC = np.asarray(p_CdC, dtype=float)
    theta_u = np.asarray(theta_u, dtype=float)
    x, y, Z, x_star, y_star = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (x, y, Z, x_star, y_star)))
    inv_Z = 1.0 / Z
    L = np.zeros(x.shape + (6, 6))
    L[..., :3, _TRANSLATION] = rotation_from_theta_u(theta_u)
    L[..., 3, 0] = -inv_Z
    L[..., 3, 2] = x * inv_Z
    L[..., 4, 1] = -inv_Z
    L[..., 4, 2] = y * inv_Z
    L[..., 3:5, _ROTATION] = _omega_columns(x, y)[..., :2, :]
    L[..., 5, _ROTATION] = theta_u_interaction_matrix(theta_u)[..., 2, :]
    s = np.concatenate(
        [p_CdC, np.stack([x, y], axis=-1), theta_u[..., 2:]], axis=-1)
    s_star = np.concatenate(
        [np.zeros(x.shape + (3,)), np.stack([x_star, y_star], axis=-1),
         np.zeros(x.shape + (1,))], axis=-1)
    return FeatureSet(s=s, s_star=s_star, L=L)


def hybrid_tc_xg_feature(X_CO, X_CdO, p_OP_reference):
    """The feature s = (ᶜ*t_c, x_g, θu_z) of [40] from ground-truth poses.

    Args:
        X_CO: (..., 4, 4) current pose of the object in the camera frame.
        X_CdO: (4, 4) desired pose.
        p_OP_reference: (3,) the point x_g images (e.g. the target's centre of
            gravity), in O.

    Returns:
        See ``hybrid_tc_xg_feature_from_measurements``.
    """
    X_CdC = desired_camera_pose(X_CO, X_CdO)
    p = _point_in_camera(X_CO, p_OP_reference)
    p_star = _point_in_camera(X_CdO, p_OP_reference)
    Z = p[..., 2]
    return hybrid_tc_xg_feature_from_measurements(
        X_CdC[..., :3, 3], theta_u_from_rotation(X_CdC[..., :3, :3]),
        p[..., 0] / Z, p[..., 1] / Z, Z,
        x_star=p_star[..., 0] / p_star[..., 2], y_star=p_star[..., 1] / p_star[..., 2])


def hybrid_tc_xg_velocity(feature, gain):
    """v_c = −λ L_e⁻¹ e for a ``hybrid_tc_xg_feature``, by forward substitution:
    v = −λ ᶜ*R_cᵀ ᶜ*t_c (the 3-D straight line), then
    ω = −L_ω'⁻¹(λ e_2 + L_v' v) with e_2 = (x_g − x_g*, θu_z)."""
    e = feature.error
    L = feature.L
    R = L[..., :3, _TRANSLATION]
    v = -gain * (np.swapaxes(R, -1, -2) @ e[..., :3, None])[..., 0]
    rhs = gain * e[..., 3:] + (L[..., 3:, _TRANSLATION] @ v[..., None])[..., 0]
    omega = -np.linalg.solve(L[..., 3:, _ROTATION], rhs[..., None])[..., 0]
    return np.concatenate([v, omega], axis=-1)
