"""The LeafSystem inside JointSpaceMapper: q̇ from the camera twist (or from e and
L̂), velocity_command, manipulability, command_scale and limited_joint packed in
one output (see JointSpaceMapper for what each means)."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem, NumericParameterIndex

from drake_vs.checks import (
    check_choice,
    check_integer,
    check_non_negative,
    check_positive,
)
from drake_vs.control.joint_space import (
    direct_joint_law,
    joint_limit_avoidance_gradient,
    joint_velocity_from_twist,
    scale_to_velocity_limits,
)
from drake_vs.control.joint_limits import (
    blocked_joints,
    position_limited_velocity_bounds,
)
from drake_vs.control.eye_to_hand import joint_space_stability_margins
from drake_vs.control.status import ServoStatus
from drake_vs.systems._ports import PackedLayout, rigid_transform_value
from drake_vs.systems.camera_jacobian import CameraJacobian, EyeInHand

__all__ = ["JointVelocity"]

_MODES = ("twist", "direct", "joint")


class JointVelocity(LeafSystem):
    """The mapping itself, its outputs packed in ``command`` (``layout`` names the
    parts); the checks and the private plant context are here. Use it through
    JointSpaceMapper, which documents the arguments and exports the parts."""

    def __init__(self, *, plant, camera_frame, model_instance, damping,
                 singular_threshold, rcond, velocity_lower_limits,
                 velocity_upper_limits, joint_limit_gain, position_limit_time_constant,
                 position_lower_limits, position_upper_limits, near_limit_angle,
                 mode, num_features, gain, placement=None, true_placement=None):
        super().__init__()
        if not plant.is_finalized():
            raise ValueError("JointSpaceMapper needs a finalized MultibodyPlant")
        self._mode = check_choice("mode", mode, _MODES)
        self._damping = check_non_negative("damping", damping)
        self._singular_threshold = check_non_negative("singular_threshold",
                                                      singular_threshold)
        self._joint_limit_gain = check_non_negative("joint_limit_gain", joint_limit_gain)
        self._limit_tau = (
            None if position_limit_time_constant is None
            else check_positive("position_limit_time_constant",
                                position_limit_time_constant))
        self._plant = plant
        self._instance = model_instance
        self._rcond = float(rcond)
        self._jacobian = CameraJacobian(plant, model_instance, camera_frame,
                                        EyeInHand() if placement is None else placement)
        self._true_jacobian = (None if true_placement is None else CameraJacobian(
            plant, model_instance, camera_frame, true_placement))

        nq = plant.num_positions(model_instance)
        nv = plant.num_velocities(model_instance)
        if nv == 0:
            raise ValueError("model_instance has no velocities")
        self._nq, self._nv = nq, nv
        # The instance's columns of the plant-wide velocity vector, in the order the
        # plant uses for that instance (joint.velocity_start() of each of its
        # joints, as GetVelocitiesFromArray / the instance state port order them).
        self._v_indices = plant.GetVelocitiesFromArray(
            model_instance, np.arange(plant.num_velocities(), dtype=float)).astype(int)
        if nq != nv:  # Quaternion joints: q and q̇ do not pair up one to one.
            self._limit_tau = None
        if self._joint_limit_gain > 0.0 and nq != nv:
            raise ValueError(
                "joint_limit_gain > 0 needs nq == nv (no quaternion joints) in the arm")
        self._q_lower, self._q_upper = (
            plant.GetPositionsFromArray(model_instance, limits) if given is None
            else np.asarray(given, dtype=float).reshape(-1)
            for limits, given in ((plant.GetPositionLowerLimits(), position_lower_limits),
                                  (plant.GetPositionUpperLimits(), position_upper_limits)))
        if (self._q_lower.size != nq or self._q_upper.size != nq
                or not np.all(self._q_lower <= self._q_upper)):
            raise ValueError(f"position_lower_limits, position_upper_limits: expected "
                             f"{nq} entries each with lower ≤ upper")
        self._near_limit = check_non_negative("near_limit_angle", near_limit_angle)
        if velocity_lower_limits is None:
            velocity_lower_limits = plant.GetVelocitiesFromArray(
                model_instance, plant.GetVelocityLowerLimits())
        if velocity_upper_limits is None:
            velocity_upper_limits = plant.GetVelocitiesFromArray(
                model_instance, plant.GetVelocityUpperLimits())
        self._v_lower = np.asarray(velocity_lower_limits, dtype=float).reshape(-1)
        self._v_upper = np.asarray(velocity_upper_limits, dtype=float).reshape(-1)
        if self._v_lower.size != nv or self._v_upper.size != nv:
            raise ValueError(f"velocity limits must have {nv} entries")
        if np.any(~(self._v_lower <= 0.0)) or np.any(~(self._v_upper >= 0.0)):
            raise ValueError("velocity limits must satisfy lower ≤ 0 ≤ upper")

        prerequisites = set()
        if mode in ("twist", "joint"):
            if num_features is not None or gain is not None:
                raise ValueError("num_features and gain are for mode='direct'")
            self._twist_port = (self.DeclareVectorInputPort("camera_twist", 6)
                                if mode == "twist" else
                                self.DeclareVectorInputPort("joint_velocity", nv))
            prerequisites.add(self._twist_port.ticket())
        else:
            self._k = check_integer("num_features", num_features, minimum=1)
            gain = check_positive("gain", gain)
            self._gain_index = self.DeclareNumericParameter(BasicVector([gain]))
            self._error_port = self.DeclareVectorInputPort("error", self._k)
            self._L_port = self.DeclareVectorInputPort("interaction_matrix", 6 * self._k)
            self._de_dt_port = self.DeclareVectorInputPort("error_time_derivative",
                                                           self._k)
            self._status_port = self.DeclareVectorInputPort("law_status", 1)
            prerequisites |= {self._error_port.ticket(), self._L_port.ticket(),
                              self._de_dt_port.ticket(), self._status_port.ticket(),
                              self.numeric_parameter_ticket(
                                  NumericParameterIndex(self._gain_index))}
        self._q_port = self.DeclareVectorInputPort("position", nq)
        prerequisites.add(self._q_port.ticket())
        parts = [("velocity_command", nv), ("manipulability", 1), ("command_scale", 1),
                 ("limited_joint", 1)]
        if self._jacobian.needs_tool_pose:
            self._X_CN_port = self.DeclareAbstractInputPort("X_CN", rigid_transform_value())
            prerequisites.add(self._X_CN_port.ticket())
        if self._true_jacobian is not None:
            if mode != "direct":
                raise ValueError("true_placement: the joint-space margins are those of "
                                 "mode='direct'")
            self._true_L_port = self.DeclareVectorInputPort("true_interaction_matrix",
                                                            6 * self._k)
            prerequisites.add(self._true_L_port.ticket())
            if self._true_jacobian.needs_tool_pose:
                self._true_X_CN_port = self.DeclareAbstractInputPort(
                    "true_X_CN", rigid_transform_value())
                prerequisites.add(self._true_X_CN_port.ticket())
            parts.append(("joint_margins", 2))
        self.layout = PackedLayout(parts)
        self.DeclareVectorOutputPort("command", self.layout.size, self._Calc,
                                     prerequisites_of_calc=prerequisites)

    @property
    def velocity_indices(self):
        return self._v_indices.copy()

    def set_gain(self, context, gain):
        """Sets λ in ``context``, this system's (mode="direct")."""
        if self._mode != "direct":
            raise RuntimeError("set_gain is for mode='direct'")
        gain = check_positive("gain", gain)
        context.get_mutable_numeric_parameter(self._gain_index).SetAtIndex(0, gain)

    def CalcCameraJacobian(self, q, X_CN=None):
        """Returns G (6×nv): v_c = G q̇, the camera's twist relative to what it
        sees, rows (v, ω), in the camera frame, for this mapper's placement
        (``CameraJacobian``; the camera frame's own Jacobian by default).

        Args:
            q: (nq,) positions of the model instance.
            X_CN: the tool's pose in the camera (4×4), for an EyeToHand placement
                without a constant extrinsic.
        """
        return self._jacobian.Calc(q, X_CN)

    def _tool_pose(self, port, context):
        return port.Eval(context).GetAsMatrix4()

    def _Calc(self, context, output):
        q = self._q_port.Eval(context)
        nv = self._nv
        J = (self._jacobian.Calc(q, self._tool_pose(self._X_CN_port, context)
                                 if self._jacobian.needs_tool_pose else None)
             if np.all(np.isfinite(q)) else None)
        if J is None or not np.all(np.isfinite(J)):  # Or the tool's pose not estimated.
            self._WriteNothing(output)
            return
        margins = None
        secondary = (joint_limit_avoidance_gradient(q, self._q_lower, self._q_upper)
                     if self._joint_limit_gain > 0.0 else None)
        options = dict(damping=self._damping, singular_threshold=self._singular_threshold,
                       rcond=self._rcond, secondary=secondary,
                       secondary_gain=self._joint_limit_gain)
        if self._mode == "twist":
            result = joint_velocity_from_twist(J, self._twist_port.Eval(context), **options)
            requested, sigma = result.joint_velocity, result.singular_values
        elif self._mode == "joint":  # q̇ given: only the limits below apply.
            requested = self._twist_port.Eval(context)
            if not np.all(np.isfinite(requested)):
                requested = np.zeros(nv)
            sigma = np.linalg.svd(J, compute_uv=False)
        elif (self._status_port.HasValue(context) and
              self._status_port.Eval(context)[0] == ServoStatus.FEATURES_LOST):
            # The law's e is stale where features were lost: no command, as the
            # law's own twist is zero then.
            requested = np.zeros(nv)
            sigma = np.linalg.svd(J, compute_uv=False)
        else:
            L = self._L_port.Eval(context).reshape(self._k, 6)
            gain = context.get_numeric_parameter(self._gain_index).GetAtIndex(0)
            de_dt = (self._de_dt_port.Eval(context)
                     if self._de_dt_port.HasValue(context) else None)
            requested = direct_joint_law(
                L @ J, self._error_port.Eval(context), gain, error_time_derivative=de_dt,
                **options).joint_velocity
            sigma = np.linalg.svd(J, compute_uv=False)  # J is finite here.
            if self._true_jacobian is not None:
                margins = self._margins(context, q, L @ J)
        lower, upper = self._v_lower, self._v_upper
        if self._limit_tau is not None:
            lower, upper = position_limited_velocity_bounds(
                q, self._q_lower, self._q_upper, lower, upper, self._limit_tau)
        qdot, scale = scale_to_velocity_limits(requested, lower, upper)
        parts = dict(velocity_command=qdot, manipulability=(float(sigma[-1]),),
                     command_scale=(scale,),
                     limited_joint=(self._limited_joint(q, requested, lower, upper),))
        if self._true_jacobian is not None:
            parts["joint_margins"] = (np.full(2, np.nan) if margins is None
                                      else margins)
        self.layout.write(output, **parts)

    def _WriteNothing(self, output):
        """q̇ = 0, manipulability 0, nothing executed (a non-finite input)."""
        parts = dict(velocity_command=np.zeros(self._nv), manipulability=(0.0,),
                     command_scale=(0.0,), limited_joint=(0.0,))
        if self._true_jacobian is not None:
            parts["joint_margins"] = np.full(2, np.nan)
        self.layout.write(output, **parts)

    def _margins(self, context, q, J_s_hat):
        """(34.39/34.40) of the law's Ĵ_s against the true J_s = L_e G_true:
        λ_min of the symmetric part and min Re λ of Ĵ_s⁺ J_s (n×n) for k ≥ n; of
        J_s Ĵ_s⁺ (k×k) for k < n, where Ĵ_s⁺ J_s has n − k zero eigenvalues
        whatever the estimate (computed from the transposes, which have the same
        eigenvalues and symmetric part)."""
        L_e = self._true_L_port.Eval(context).reshape(self._k, 6)
        G = self._true_jacobian.Calc(q, self._tool_pose(self._true_X_CN_port, context)
                                     if self._true_jacobian.needs_tool_pose else None)
        J_s = L_e @ G
        if self._k < self._nv:
            return np.array(joint_space_stability_margins(J_s_hat.T, J_s.T))
        return np.array(joint_space_stability_margins(J_s_hat, J_s))

    def _limited_joint(self, q, requested, lower, upper):
        if self._limit_tau is None:
            return 0.0
        blocked = blocked_joints(q, self._q_lower, self._q_upper, requested, lower,
                                 upper, self._near_limit)
        return float(blocked[0] + 1) if blocked.size else 0.0
