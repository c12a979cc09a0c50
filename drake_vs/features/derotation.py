"""Image features of a virtual camera whose optical axis stays vertical (34.10,
[71]): an under-actuated vehicle tilts to accelerate, and removing its roll and
pitch from the measured image points, with the attitude an IMU gives, leaves
features that move only with the degrees of freedom the vehicle controls
directly (its translation and yaw)."""

import numpy as np
from pydrake.math import RollPitchYaw

from drake_vs.checks import check_shape

__all__ = ["DEROTATED_COLUMNS", "derotate_points", "level_camera_rotation",
           "reduced_interaction_matrix", "velocity_reference_from_twist"]

# The twist components a level virtual camera on a quadrotor commands: (v, ω_z)
# (its roll and pitch are the inner loop's, not the law's).
DEROTATED_COLUMNS = (0, 1, 2, 5)


def level_camera_rotation(roll, pitch, R_BC):
    """R_VC: the camera C (mounted at R_BC on the body B) seen from the virtual
    camera V that has the body's yaw but no roll or pitch.

    With R_WB = R_z(ψ) R_y(θ) R_x(φ) (roll φ, pitch θ, yaw ψ) and the virtual
    camera R_WV = R_z(ψ) R_BC, R_VC = R_BCᵀ R_y(θ) R_x(φ) R_BC: the yaw cancels.
    """
    R_BC = check_shape("R_BC", R_BC, (3, 3))
    tilt = RollPitchYaw(roll, pitch, 0.0).ToRotationMatrix().matrix()  # R_y(θ) R_x(φ)
    return R_BC.T @ tilt @ R_BC


def derotate_points(s, Z, R_VC):
    """The points' normalised coordinates and depths in the virtual camera V
    (same centre as C, rotated by R_VC): each ray Z (x, y, 1) in C rotated into
    V and projected again. Returns (s_V (2n), Z_V (n))."""
    s = np.asarray(s, dtype=float).reshape(-1, 2)
    Z = np.asarray(Z, dtype=float)
    p_C = np.column_stack([s * Z[:, None], Z])
    p_V = p_C @ np.asarray(R_VC, dtype=float).T
    return (p_V[:, :2] / p_V[:, 2:]).ravel(), p_V[:, 2].copy()


def reduced_interaction_matrix(L, columns=DEROTATED_COLUMNS):
    """L with the columns outside ``columns`` zeroed: L̂⁺ of it commands those
    components only (the others 0), and ė = −λe holds for the components the
    vehicle executes."""
    L = np.array(L, dtype=float)
    mask = np.zeros(L.shape[-1], dtype=bool)
    mask[list(columns)] = True
    L[..., ~mask] = 0.0
    return L


def velocity_reference_from_twist(v_c, attitude, R_BC, derotated):
    """(v_x, v_y, v_z, yaw rate) in the world for a vehicle whose camera (R_BC on
    the body) is to move with the twist v_c = (v, ω): the level virtual camera's
    (``derotated``, R_WV = R_z(ψ) R_BC) or the real camera's (R_WC = R_WB R_BC),
    R_WB from ``attitude`` = (roll, pitch, yaw). v_W = R v; the yaw rate is the
    world z component of R ω. A twist that is not finite gives zeros (hover)."""
    v_c = np.asarray(v_c, dtype=float)
    if not np.all(np.isfinite(v_c)):
        return np.zeros(4)
    roll, pitch, yaw = attitude
    R_WB = RollPitchYaw(0.0 if derotated else roll, 0.0 if derotated else pitch,
                        yaw).ToRotationMatrix().matrix()
    R = R_WB @ np.asarray(R_BC, dtype=float)
    return np.concatenate([R @ v_c[:3], [(R @ v_c[3:])[2]]])
