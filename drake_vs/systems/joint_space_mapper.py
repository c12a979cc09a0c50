"""The joint-space mapper: camera twist (or feature error) → arm joint velocities
(34.9), with damping near singularities, velocity limits and joint-limit avoidance
in the null space (34.5.1)."""

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import (
    BasicVector,
    Diagram,
    DiagramBuilder,
    LeafSystem,
    NumericParameterIndex,
)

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
from drake_vs.control.joint_limits import position_limited_velocity_bounds
from drake_vs.control.law import DEFAULT_RCOND
from drake_vs.spatial import reorder_twist
from drake_vs.systems._ports import PackedLayout, export_split

_MODES = ("twist", "direct")


class _JointVelocity(LeafSystem):
    """The mapping itself, velocity_command and manipulability packed; the checks
    and the private plant context are here, JointSpaceMapper names the parts."""

    def __init__(self, *, plant, camera_frame, model_instance, damping,
                 singular_threshold, rcond, velocity_lower_limits,
                 velocity_upper_limits, joint_limit_gain, position_limit_time_constant,
                 mode, num_features, gain):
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
        self._frame = camera_frame
        self._instance = model_instance
        self._plant_context = plant.CreateDefaultContext()
        self._rcond = float(rcond)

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
        self._q_lower = plant.GetPositionsFromArray(
            model_instance, plant.GetPositionLowerLimits())
        self._q_upper = plant.GetPositionsFromArray(
            model_instance, plant.GetPositionUpperLimits())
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
        if mode == "twist":
            if num_features is not None or gain is not None:
                raise ValueError("num_features and gain are for mode='direct'")
            self._twist_port = self.DeclareVectorInputPort("camera_twist", 6)
            prerequisites.add(self._twist_port.ticket())
        else:
            self._k = check_integer("num_features", num_features, minimum=1)
            gain = check_positive("gain", gain)
            self._gain_index = self.DeclareNumericParameter(BasicVector([gain]))
            self._error_port = self.DeclareVectorInputPort("error", self._k)
            self._L_port = self.DeclareVectorInputPort("interaction_matrix", 6 * self._k)
            prerequisites |= {self._error_port.ticket(), self._L_port.ticket(),
                              self.numeric_parameter_ticket(
                                  NumericParameterIndex(self._gain_index))}
        self._q_port = self.DeclareVectorInputPort("position", nq)
        prerequisites.add(self._q_port.ticket())
        self.layout = PackedLayout([("velocity_command", nv), ("manipulability", 1)])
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

    def CalcCameraJacobian(self, q):
        """Returns J_vw (6×nv): v_c = J_vw q̇, rows (v, ω), in the camera frame.

        Args:
            q: (nq,) positions of the model instance (written into the private
                plant context).
        """
        plant = self._plant
        plant.SetPositions(self._plant_context, self._instance, np.asarray(q, float))
        J_WC_C = plant.CalcJacobianSpatialVelocity(
            self._plant_context, JacobianWrtVariable.kV, self._frame, np.zeros(3),
            plant.world_frame(), self._frame)
        return reorder_twist(J_WC_C[:, self._v_indices], axis=-2)

    def _Calc(self, context, output):
        q = self._q_port.Eval(context)
        nv = self._nv
        if not np.all(np.isfinite(q)):
            self.layout.write(output, velocity_command=np.zeros(nv),
                              manipulability=(0.0,))
            return
        J = self.CalcCameraJacobian(q)
        secondary = (joint_limit_avoidance_gradient(q, self._q_lower, self._q_upper)
                     if self._joint_limit_gain > 0.0 else None)
        options = dict(damping=self._damping, singular_threshold=self._singular_threshold,
                       rcond=self._rcond, secondary=secondary,
                       secondary_gain=self._joint_limit_gain)
        if self._mode == "twist":
            result = joint_velocity_from_twist(J, self._twist_port.Eval(context), **options)
            sigma = result.singular_values
        else:
            L = self._L_port.Eval(context).reshape(self._k, 6)
            gain = context.get_numeric_parameter(self._gain_index).GetAtIndex(0)
            result = direct_joint_law(
                L @ J, self._error_port.Eval(context), gain, **options)
            sigma = np.linalg.svd(J, compute_uv=False)  # J is finite here.
        lower, upper = self._v_lower, self._v_upper
        if self._limit_tau is not None:
            lower, upper = position_limited_velocity_bounds(
                q, self._q_lower, self._q_upper, lower, upper, self._limit_tau)
        qdot, _ = scale_to_velocity_limits(result.joint_velocity, lower, upper)
        self.layout.write(output, velocity_command=qdot,
                          manipulability=(float(sigma[-1]),))


class JointSpaceMapper(Diagram):
    """Maps a camera twist (or a feature error) to the joint velocities of one arm.

    .. pydrake_system::

        name: JointSpaceMapper
        input_ports:
        - camera_twist   (mode="twist")
        - error          (mode="direct")
        - interaction_matrix   (mode="direct")
        - position
        output_ports:
        - velocity_command
        - manipulability

    ``position`` is the measured q of ``model_instance`` (its nq positions, in the
    plant's order for that instance, as ``plant.get_state_output_port(instance)``
    gives them first). ``velocity_command`` is its nv joint velocities q̇ (the
    generalized velocities v, = q̇ for revolute and prismatic joints), meant for an
    ``Integrator`` or a desired-state port. ``manipulability`` is σ_min, the
    smallest singular value of the 6×n camera Jacobian at q (one minimum-singular-
    value measure of manipulability, not Yoshikawa's √det(JJᵀ)); 0 at a
    singularity.

    The Jacobian is that of ``camera_frame`` itself, relative to the world and
    expressed in the camera frame, ``CalcJacobianSpatialVelocity(..., kV, C, 0, W,
    C)``, restricted to the instance's velocity columns, with its rows swapped to
    the library's (v, ω) order (Drake puts ω first): J_vw such that
    v_c = J_vw q̇. Being the camera frame's own Jacobian it already contains the
    twist transform ᶜX_N of (34.35): J_vw = ᶜX_N ᴺJ(q) for the end-effector frame
    N that carries the camera, so no hand–eye matrix is needed here.

    mode="twist": q̇ = J⁺_μ v_c + (I − J⁺J)(−k ∇h), with v_c = (v, ω) in the camera
    frame on ``camera_twist``.

    mode="direct": q̇ = −λ Ĵ_s⁺ e + (I − Ĵ_s⁺Ĵ_s)(−k ∇h) (34.38 without ∂e/∂t),
    with Ĵ_s = L̂ J_vw, e on ``error`` (k) and L̂ on ``interaction_matrix`` (k×6,
    row-major, columns in (v, ω) order). The damping then acts on the singular
    values of Ĵ_s; ``manipulability`` still reports the camera Jacobian's σ_min.

    J⁺_μ is the damped least-squares inverse (``damped_pseudo_inverse``): constant
    damping μ = ``damping`` when ``singular_threshold`` is 0, else μ = 0 while
    σ_min ≥ ε = ``singular_threshold`` and μ² = μ_max²(1 − (σ_min/ε)²) below. The
    secondary task, on when ``joint_limit_gain`` k > 0, is the gradient of
    h = ½ Σ ((q_i − q̄_i)/Δq_i)² (``joint_limit_avoidance_gradient``, joints with
    infinite limits ignored), projected onto the null space of the task Jacobian:
    it never changes J q̇, and does nothing for a 6-dof arm at a regular pose.
    Finally q̇ is scaled uniformly (direction kept) into the velocity limits,
    tightened near the position limits so that no joint moves toward a limit
    faster than (distance to it)/τ (``position_limited_velocity_bounds``,
    τ = ``position_limit_time_constant``): q never leaves its range; the arm slows
    and stops at the first limit it meets. Any
    non-finite input gives q̇ = 0 (and manipulability 0 if q is not finite).

    The system has no state and direct feedthrough from every input. It keeps a
    private plant context into which it writes q before each Jacobian: that
    context is not part of (and not cloned with) the diagram context, so two
    contexts of this system evaluated concurrently would race on it, and positions
    of other model instances stay at the plant's defaults there (fine for an arm
    welded to the world; the Jacobian is relative to the world frame).

    Args:
        plant: a finalized MultibodyPlant (double).
        camera_frame: a Frame of ``plant`` (e.g. ``camera_optical``) moved by the
            arm.
        model_instance: the arm's ModelInstanceIndex; its velocities are the
            columns used.
        damping: μ (constant) or μ_max (adaptive), ≥ 0.
        singular_threshold: ε ≥ 0 of the adaptive damping; 0 for constant damping.
        rcond: singular values below rcond × σ_max are treated as zero.
        velocity_lower_limits, velocity_upper_limits: (nv,) limits on q̇, with
            lower ≤ 0 ≤ upper; default the plant's (URDF ``velocity``) for the
            instance.
        joint_limit_gain: k ≥ 0 of the joint-limit secondary task; 0 disables it.
        position_limit_time_constant: τ > 0 [s] of the approach to a position
            limit (the plant's limits for the instance), or None to ignore the
            position limits.
        mode: "twist" or "direct".
        num_features: k, the error size (mode="direct" only).
        gain: λ > 0 (mode="direct" only); a numeric parameter of the context
            (``set_gain``).
    """

    def __init__(self, *, plant, camera_frame, model_instance, damping=0.0,
                 singular_threshold=0.0, rcond=DEFAULT_RCOND,
                 velocity_lower_limits=None, velocity_upper_limits=None,
                 joint_limit_gain=0.0, position_limit_time_constant=0.1,
                 mode="twist", num_features=None, gain=None):
        super().__init__()
        builder = DiagramBuilder()
        law = builder.AddNamedSystem("joint_velocity", _JointVelocity(
            plant=plant, camera_frame=camera_frame, model_instance=model_instance,
            damping=damping, singular_threshold=singular_threshold, rcond=rcond,
            velocity_lower_limits=velocity_lower_limits,
            velocity_upper_limits=velocity_upper_limits,
            joint_limit_gain=joint_limit_gain,
            position_limit_time_constant=position_limit_time_constant, mode=mode,
            num_features=num_features, gain=gain))
        for i in range(law.num_input_ports()):
            name = law.get_input_port(i).get_name()
            builder.ExportInput(law.get_input_port(i), name)
        export_split(builder, law.GetOutputPort("command"), law.layout)
        builder.BuildInto(self)
        self._law = law

    @property
    def velocity_indices(self):
        """The instance's columns of the plant-wide velocity vector."""
        return self._law.velocity_indices

    def set_gain(self, context, gain):
        """Sets λ in ``context``, this mapper's own (mode="direct"; in a larger
        diagram, ``mapper.GetMyMutableContextFromRoot(root_context)``)."""
        self._law.set_gain(self.GetMutableSubsystemContext(self._law, context), gain)

    def CalcCameraJacobian(self, q):
        """Returns J_vw (6×nv): v_c = J_vw q̇, rows (v, ω), in the camera frame.

        Args:
            q: (nq,) positions of the model instance (written into the private
                plant context).
        """
        return self._law.CalcCameraJacobian(q)
