"""Hand–eye calibration (34.9: "an accurate estimation is possible through classical
hand–eye calibration methods"), layer 2, with OpenCV.

Frames: 0 the robot base, N the flange (the tool frame of the forward kinematics),
C the camera, M a marker plate fixed on the flange (eye-to-hand), O a target fixed
in the world (eye-in-hand). Poses are 4×4 (X_AB maps coordinates in B to A), as in
``drake_vs.spatial``; translations are in the units of the inputs (m here).

* Eye-to-hand (a fixed camera, Fig. 34.15b): ``calibrate_eye_to_hand`` gives the
  extrinsic X_C0 that (34.37) needs and the marker's mount X_NM, from flange poses
  X_0N(i) and marker poses X_CM(i) (PnP, ``estimate_pose_pnp``). Each pose gives
  X_CM(i) X_MN = X_C0 X_0N(i): OpenCV's robot-world/hand-eye problem
  A_i X = Z B_i (``cv2.calibrateRobotWorldHandEye``) with the roles renamed.
* Eye-in-hand (a camera on the flange, Fig. 34.15a): ``calibrate_eye_in_hand``
  gives the camera mount X_NC (ᶜX_N of 34.35), from X_0N(i) and the target poses
  X_CO(i): X_0N(i) X_NC X_CO(i) = X_0O for all i, OpenCV's AX = XB
  (``cv2.calibrateHandEye``).

OpenCV's names, read off its documentation ("transforms a point expressed in frame
a to frame b" is X_ba here):

==========================  ===============  =====================================
OpenCV argument             its ᵇT_a         what is passed / returned here
==========================  ===============  =====================================
calibrateRobotWorldHandEye
  R/t_world2cam             ᶜT_w             X_CM(i)  ("world" := the marker M)
  R/t_base2gripper          ᵍT_b             X_0N(i)  ("gripper" := 0, "base" := N)
  → R/t_base2world          ʷT_b             X_MN     (returned inverted: X_NM)
  → R/t_gripper2cam         ᶜT_g             X_C0
calibrateHandEye
  R/t_gripper2base          ᵇT_g             X_0N(i)
  R/t_target2cam            ᶜT_t             X_CO(i)
  → R/t_cam2gripper         ᵍT_c             X_NC
==========================  ===============  =====================================

The renaming for the eye-to-hand case: OpenCV's chain ᶜT_w ʷT_b = ᶜT_g ᵍT_b is
X_CM X_MN = X_C0 X_0N once its "gripper" is our base 0 and its "base" our flange
N. tests/test_estimation_hand_eye.py recovers known X_C0, X_NM and X_NC from exact
synthetic data to 1e-9, and shows that the naive reading (passing X_N0 as
"base2gripper") does not.

Both problems need at least three poses whose relative rotations are about at
least two non-parallel axes: with every rotation about one axis the solution is
not unique (a translation along it, or a rotation about it, is not observable).
The functions refuse such data with a one-line ValueError naming the argument.
"""

import math
import typing

import cv2
import numpy as np

from drake_vs.checks import check_choice
from drake_vs.spatial import homogeneous, inverse_pose, theta_u_from_rotation

__all__ = [
    "EyeToHandCalibration",
    "HAND_EYE_METHODS",
    "MIN_AXIS_SPREAD_DEG",
    "MIN_POSES",
    "MIN_RELATIVE_ROTATION_DEG",
    "ROBOT_WORLD_METHODS",
    "calibrate_eye_in_hand",
    "calibrate_eye_to_hand",
    "rotation_axis_spread",
]

# OpenCV's solvers, by the names used here.
HAND_EYE_METHODS = {
    "tsai": cv2.CALIB_HAND_EYE_TSAI,
    "park": cv2.CALIB_HAND_EYE_PARK,
    "horaud": cv2.CALIB_HAND_EYE_HORAUD,
    "andreff": cv2.CALIB_HAND_EYE_ANDREFF,
    "daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS,
}
ROBOT_WORLD_METHODS = {
    "shah": cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH,
    "li": cv2.CALIB_ROBOT_WORLD_HAND_EYE_LI,
}
MIN_POSES = 3
# Relative rotations smaller than this carry no usable axis (it is noise).
MIN_RELATIVE_ROTATION_DEG = 1.0
# Below this spread of the relative rotation axes the data are refused.
MIN_AXIS_SPREAD_DEG = 2.0
# |RᵀR − I|, |det R − 1| and the last row of a pose beyond this: not rigid.
_RIGID_TOL = 1e-6


class EyeToHandCalibration(typing.NamedTuple):
    """The result of ``calibrate_eye_to_hand``.

    Attributes:
        X_C0: (4, 4) the pose of the robot base 0 in the camera C (the extrinsic
            ᶜX_0 of 34.37).
        X_NM: (4, 4) the pose of the marker M on the flange N.
    """

    X_C0: np.ndarray
    X_NM: np.ndarray


def _as_poses(name, poses):
    """(m, 4, 4) finite rigid transforms, or a one-line ValueError naming ``name``."""
    try:
        X = np.asarray(poses, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a sequence of 4×4 poses") from None
    if X.ndim != 3 or X.shape[1:] != (4, 4):
        raise ValueError(f"{name}: expected a sequence of 4×4 poses, got shape "
                         f"{X.shape}")
    bad = ~np.isfinite(X).all(axis=(1, 2))
    if bad.any():
        raise ValueError(f"{name}[{int(np.argmax(bad))}]: values must be finite")
    R = X[:, :3, :3]
    orthogonal = np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max(axis=(1, 2))
    last_row = np.abs(X[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1)
    bad = ((orthogonal > _RIGID_TOL) | (np.abs(np.linalg.det(R) - 1.0) > _RIGID_TOL)
           | (last_row > _RIGID_TOL))
    if bad.any():
        raise ValueError(f"{name}[{int(np.argmax(bad))}]: not a rigid transform "
                         f"(R must be a rotation, the last row 0 0 0 1)")
    return X


def _check_pairs(first, X_first, second, X_second):
    if len(X_first) != len(X_second):
        raise ValueError(f"{second}: has {len(X_second)} poses, {first} has "
                         f"{len(X_first)}; one of each per robot pose")
    if len(X_first) < MIN_POSES:
        raise ValueError(f"{first}: needs at least {MIN_POSES} poses, got "
                         f"{len(X_first)}")


def rotation_axis_spread(R_list):
    """How far apart the axes of the relative rotations R_j R_iᵀ (i < j) are, in
    degrees: 2·atan(√(λ₂/λ₁)) of the scatter Σ u uᵀ of their unit axes u (the
    angle between the two axes when there are two; 0 when all are parallel).

    Relative rotations under ``MIN_RELATIVE_ROTATION_DEG`` are left out. Returns
    (spread in degrees, the number of relative rotations used); (0, 0) if none.
    """
    R = np.asarray(R_list, dtype=float)
    i, j = np.triu_indices(len(R), k=1)
    w = theta_u_from_rotation(R[j] @ np.swapaxes(R[i], 1, 2))
    angle = np.linalg.norm(w, axis=-1)
    keep = angle >= math.radians(MIN_RELATIVE_ROTATION_DEG)
    if not keep.any():
        return 0.0, 0
    u = w[keep] / angle[keep, None]
    scatter = u.T @ u / len(u)
    lam = np.linalg.eigvalsh(scatter)  # Ascending.
    ratio = max(lam[1], 0.0) / lam[2]
    return math.degrees(2.0 * math.atan(math.sqrt(ratio))), int(keep.sum())


def _check_rotations(name, X, what):
    spread, used = rotation_axis_spread(X[:, :3, :3])
    if used == 0:
        raise ValueError(
            f"{name}: {what} all have the same orientation (no relative rotation "
            f"≥ {MIN_RELATIVE_ROTATION_DEG:g}°); rotate about at least two "
            f"non-parallel axes")
    if spread < MIN_AXIS_SPREAD_DEG:
        raise ValueError(
            f"{name}: {what} rotate about parallel axes only (axis spread "
            f"{spread:.3g}° < {MIN_AXIS_SPREAD_DEG:g}°), so the calibration is not "
            f"unique; rotate about at least two non-parallel axes")


def _split(X):
    return [np.ascontiguousarray(x[:3, :3]) for x in X], [
        np.ascontiguousarray(x[:3, 3:]) for x in X]


def _pose(R, t):
    """A 4×4 from OpenCV's R, t, with R projected onto the rotations (SVD)."""
    U, _, Vt = np.linalg.svd(np.asarray(R, dtype=float))
    R = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt
    return homogeneous(R, np.asarray(t, dtype=float).reshape(3))


def calibrate_eye_to_hand(X_0N_list, X_CM_list, method="shah"):
    """Calibrates a fixed camera and a marker on the flange (robot-world/hand-eye,
    solved by ``cv2.calibrateRobotWorldHandEye``).

    Solves X_CM(i) X_MN = X_C0 X_0N(i) for the two constant poses.

    Args:
        X_0N_list: (m, 4, 4) the flange poses in the base, from forward kinematics.
        X_CM_list: (m, 4, 4) the marker poses in the camera at the same robot
            poses (e.g. ``estimate_pose_pnp(...).X_CO`` of the marker's model).
        method: "shah" (rotation then translation, Kronecker product; the default)
            or "li" (simultaneous, dual quaternions); ``ROBOT_WORLD_METHODS``.

    Returns:
        EyeToHandCalibration(X_C0, X_NM), both (4, 4).

    Raises:
        ValueError: fewer than ``MIN_POSES`` poses, lists of different lengths, a
            non-finite or non-rigid pose, or rotations about parallel axes only
            (the solution is then not unique); the message names the argument.
    """
    X_0N, X_CM = _checked_pose_pairs(method, ROBOT_WORLD_METHODS, X_0N_list,
                                     ("X_CM_list", X_CM_list, "the marker poses"))
    R_A, t_A = _split(X_CM)  # OpenCV's world2cam: world := the marker M.
    R_B, t_B = _split(X_0N)  # base2gripper: gripper := 0, base := N.
    R_X, t_X, R_Z, t_Z = cv2.calibrateRobotWorldHandEye(
        R_A, t_A, R_B, t_B, method=ROBOT_WORLD_METHODS[method])
    return EyeToHandCalibration(X_C0=_pose(R_Z, t_Z),
                                X_NM=inverse_pose(_pose(R_X, t_X)))


def calibrate_eye_in_hand(X_0N_list, X_CO_list, method="park"):
    """Calibrates a camera on the flange (hand-eye AX = XB, solved by
    ``cv2.calibrateHandEye``): its mount X_NC.

    Solves X_0N(i) X_NC X_CO(i) = X_0O (the same for all i) for X_NC.

    Args:
        X_0N_list: (m, 4, 4) the flange poses in the base, from forward kinematics.
        X_CO_list: (m, 4, 4) the pose of a target fixed in the world, seen from the
            wrist camera at each robot pose (PnP).
        method: "park" (the default), "tsai", "horaud", "andreff" or
            "daniilidis"; ``HAND_EYE_METHODS``.

    Returns:
        (4, 4) X_NC, the pose of the camera C in the flange frame N.

    Raises:
        ValueError: as ``calibrate_eye_to_hand``.
    """
    X_0N, X_CO = _checked_pose_pairs(method, HAND_EYE_METHODS, X_0N_list,
                                     ("X_CO_list", X_CO_list, "the target poses"))
    R_g, t_g = _split(X_0N)  # gripper2base = ᵇT_g = X_0N.
    R_t, t_t = _split(X_CO)  # target2cam = ᶜT_t = X_CO.
    R, t = cv2.calibrateHandEye(R_g, t_g, R_t, t_t, method=HAND_EYE_METHODS[method])
    return _pose(R, t)


def _checked_pose_pairs(method, methods, X_0N_list, observed):
    """The method checked, and (X_0N, the observed poses) as (m, 4, 4) arrays,
    checked as pairs with enough rotation; ``observed`` is (name, list, what)."""
    check_choice("method", method, tuple(methods))
    name, poses, what = observed
    X_0N = _as_poses("X_0N_list", X_0N_list)
    X_obs = _as_poses(name, poses)
    _check_pairs("X_0N_list", X_0N, name, X_obs)
    _check_rotations("X_0N_list", X_0N, "the flange poses")
    _check_rotations(name, X_obs, what)
    return X_0N, X_obs
