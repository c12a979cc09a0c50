"""Where the camera is, for a joint-space law (34.9): the matrix G(q) with
v_c = G q̇, the camera's twist relative to what it sees, that L_s multiplies into
the feature Jacobian J_s = L_s G (34.35–34.37)."""

import dataclasses

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from drake_vs.checks import check_shape
from drake_vs.control.eye_to_hand import (
    base_referenced_jacobian,
    eye_to_hand_feature_jacobian,
    eye_to_hand_feature_jacobian_from_base,
)
from drake_vs.spatial import inverse_pose, reorder_twist, twist_transform

__all__ = ["CAMERA_PLACEMENTS", "CameraJacobian", "EyeInHand", "EyeToHand"]


@dataclasses.dataclass(frozen=True)
class EyeInHand:
    """The camera rides on the robot (Fig. 34.15a). ``X_NC`` (4×4) is its mount on
    the tool frame N as the law knows it (e.g. calibrated, ``calibrateHandEye``):
    G = ᶜX_N ᴺJ(q) (34.35). None: the plant's camera frame itself (the true
    mount), G = ᶜJ(q)."""

    X_NC: np.ndarray | None = None


@dataclasses.dataclass(frozen=True)
class EyeToHand:
    """A fixed camera watches the tool (Fig. 34.15b): the features move as the
    camera moving the other way would, G = −ᶜX_N ᴺJ(q) (34.36), with ᶜX_N the
    tool's pose in the camera on the ``X_CN`` input (estimated, e.g. PnP of the
    markers) when ``X_C0`` is None, else G = −ᶜX_0 ⁰J(q) (34.37) with the
    constant, possibly coarse, camera extrinsic ``X_C0`` (4×4, frame 0 = the
    world, where the arm's base is) and ⁰J = ⁰X_N ᴺJ the tool's Jacobian
    referenced at 0's origin."""

    X_C0: np.ndarray | None = None


CAMERA_PLACEMENTS = (EyeInHand, EyeToHand)
_IDENTITY = np.eye(6)


class CameraJacobian:
    """G(q) of one arm (model instance) for a camera ``placement``.

    Args:
        plant: a finalized MultibodyPlant (not necessarily in a diagram).
        model_instance: the arm; G's columns are its velocities, in the plant's
            order for it.
        frame: the plant's camera frame (EyeInHand without X_NC) or the tool
            frame N (EyeInHand with X_NC, EyeToHand).
        placement: an EyeInHand or an EyeToHand.
    """

    def __init__(self, plant, model_instance, frame, placement):
        if not isinstance(placement, CAMERA_PLACEMENTS):
            raise ValueError(f"placement: expected EyeInHand or EyeToHand, got "
                             f"{placement!r}")
        self._plant, self._frame, self._placement = plant, frame, placement
        self._context = plant.CreateDefaultContext()
        self._instance = model_instance
        self._columns = plant.GetVelocitiesFromArray(
            model_instance, np.arange(plant.num_velocities(), dtype=float)).astype(int)
        self._V = None  # ᶜX_N of a known mount.
        if isinstance(placement, EyeInHand) and placement.X_NC is not None:
            X_CN = inverse_pose(check_shape("placement.X_NC", placement.X_NC, (4, 4)))
            self._V = twist_transform(X_CN[:3, :3], X_CN[:3, 3])
        if isinstance(placement, EyeToHand) and placement.X_C0 is not None:
            check_shape("placement.X_C0", placement.X_C0, (4, 4))

    @property
    def needs_tool_pose(self):
        """Whether ``Calc`` needs the tool's pose in the camera (34.36)."""
        return isinstance(self._placement, EyeToHand) and self._placement.X_C0 is None

    def _frame_jacobian(self, q):
        """(the frame's body Jacobian (v, ω) rows, 6×n, its pose X_WF) at q."""
        plant, frame = self._plant, self._frame
        plant.SetPositions(self._context, self._instance, np.asarray(q, dtype=float))
        J = plant.CalcJacobianSpatialVelocity(
            self._context, JacobianWrtVariable.kV, frame, np.zeros(3),
            plant.world_frame(), frame)
        return reorder_twist(J[:, self._columns], axis=-2), frame.CalcPoseInWorld(
            self._context)

    def Calc(self, q, X_CN=None):
        """G(q) (6×n); ``X_CN`` (4×4) the tool's pose in the camera where
        ``needs_tool_pose``."""
        J, X_WF = self._frame_jacobian(q)
        if isinstance(self._placement, EyeInHand):
            return J if self._V is None else self._V @ J
        # G is the eye-to-hand J_s of L_s = I: the features' formulas, once.
        if self._placement.X_C0 is not None:  # −ᶜX_0 ⁰X_N ᴺJ (34.37).
            return eye_to_hand_feature_jacobian_from_base(
                _IDENTITY, self._placement.X_C0,
                base_referenced_jacobian(X_WF.GetAsMatrix4(), J))
        return eye_to_hand_feature_jacobian(_IDENTITY, X_CN, J)  # (34.36)
