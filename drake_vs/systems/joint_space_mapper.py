"""The joint-space mapper: camera twist (or feature error) → arm joint velocities
(34.9), with damping near singularities, velocity limits and joint-limit avoidance
in the null space (34.5.1)."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder

from drake_vs.control.law import DEFAULT_RCOND
from drake_vs.systems._ports import export_split
from drake_vs.systems.joint_velocity import JointVelocity

__all__ = ["JointSpaceMapper"]


class JointSpaceMapper(Diagram):
    """Maps a camera twist (or a feature error) to the joint velocities of one arm.

    .. pydrake_system::

        name: JointSpaceMapper
        input_ports:
        - camera_twist   (mode="twist")
        - joint_velocity (mode="joint")
        - error          (mode="direct")
        - interaction_matrix   (mode="direct")
        - error_time_derivative (mode="direct", optional)
        - law_status (mode="direct", optional)
        - position
        - X_CN (EyeToHand placement without X_C0)
        - true_interaction_matrix (with true_placement)
        - true_X_CN (with an EyeToHand true_placement without X_C0)
        output_ports:
        - velocity_command
        - manipulability
        - command_scale
        - limited_joint
        - joint_margins (with true_placement)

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
    N that carries the camera, so no hand–eye matrix is needed here. Another
    ``placement`` replaces J_vw by its G(q) (v_c = G q̇, ``CameraJacobian``): a
    calibrated mount, or a fixed camera watching the tool (34.36, 34.37), where
    the features move as the camera moving the other way would.

    mode="twist": q̇ = J⁺_μ v_c + (I − J⁺J)(−k ∇h), with v_c = (v, ω) in the camera
    frame on ``camera_twist``.

    mode="joint": q̇ on ``joint_velocity`` as it is (a law that computes q̇
    itself, from a numerical Ĵ_s: the end of 34.9), only kept to the limits below.

    mode="direct": q̇ = −Ĵ_s⁺ (λ e + ∂ê/∂t) + (I − Ĵ_s⁺Ĵ_s)(−k ∇h) (34.38),
    with Ĵ_s = L̂ J_vw, e on ``error`` (k), L̂ on ``interaction_matrix`` (k×6,
    row-major, columns in (v, ω) order) and the feed-forward ∂ê/∂t (k) on
    ``error_time_derivative`` (a tracking law's estimate, a planned s*'s −ṡ*);
    left unconnected it is 0 (34.38 without the term). With the law's ``status``
    on ``law_status`` (a ServoStatus code), a FEATURES_LOST sample gives q̇ = 0,
    as the law's own twist is then: its e is stale. The damping then acts on
    the singular values of Ĵ_s; ``manipulability`` still reports the camera
    Jacobian's σ_min.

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

    ``command_scale`` is that uniform factor in [0, 1]: 1 when q̇ is the law's,
    below 1 when a limit clipped it, 0 when nothing was executed (a non-finite
    input, or a joint held at a limit). ``limited_joint`` is 1 + the index of the
    first joint within ``near_limit_angle`` of its position limit whose q̇ into
    that limit was clipped, 0 when none is: what a ``joint_limit`` status needs.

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
            limit, or None to ignore the position limits.
        position_lower_limits, position_upper_limits: (nq,) the position limits
            the command respects; default the plant's for the instance (a station
            may pass limits a margin inside them).
        near_limit_angle: how close [rad] to a position limit a clipped joint
            counts as blocked by it (``limited_joint``).
        mode: "twist", "joint" or "direct".
        num_features: k, the error size (mode="direct" only).
        gain: λ > 0 (mode="direct" only); a numeric parameter of the context
            (``set_gain``).
        placement: where the camera is, as the law knows it
            (``drake_vs.systems.camera_jacobian``): EyeInHand() (the default: the
            plant's ``camera_frame``), EyeInHand(X_NC) (a mount on the tool frame,
            then ``camera_frame`` is the tool frame), EyeToHand(X_C0) or
            EyeToHand() (a fixed camera; ``camera_frame`` is the tool frame that
            carries the features, ᶜX_N on ``X_CN``).
        true_placement: the true placement (mode="direct"): then
            ``joint_margins`` are the positivity margins of the law (34.39,
            34.40) against J_s = L_e G_true, L_e on ``true_interaction_matrix``
            (k×6) and the tool's true pose on ``true_X_CN`` where it needs one.
    """

    def __init__(self, *, plant, camera_frame, model_instance, damping=0.0,
                 singular_threshold=0.0, rcond=DEFAULT_RCOND,
                 velocity_lower_limits=None, velocity_upper_limits=None,
                 joint_limit_gain=0.0, position_limit_time_constant=0.1,
                 position_lower_limits=None, position_upper_limits=None,
                 near_limit_angle=np.radians(1.0), mode="twist", num_features=None,
                 gain=None, placement=None, true_placement=None):
        super().__init__()
        builder = DiagramBuilder()
        law = builder.AddNamedSystem("joint_velocity", JointVelocity(
            plant=plant, camera_frame=camera_frame, model_instance=model_instance,
            damping=damping, singular_threshold=singular_threshold, rcond=rcond,
            velocity_lower_limits=velocity_lower_limits,
            velocity_upper_limits=velocity_upper_limits,
            joint_limit_gain=joint_limit_gain,
            position_limit_time_constant=position_limit_time_constant,
            position_lower_limits=position_lower_limits,
            position_upper_limits=position_upper_limits,
            near_limit_angle=near_limit_angle, mode=mode, num_features=num_features,
            gain=gain, placement=placement, true_placement=true_placement))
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
