"""Robots: how a loop turns the law's command into motion.

``AddFreeCamera`` is the chapter's kinematic camera; ``AddEyeInHandArm`` drives an
arm station carrying the camera, through the camera twist (34.35) or the direct
joint-space law on e and L̂ (34.38).
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.primitives import ZeroOrderHold

from drake_vs.checks import check_choice
from drake_vs.loops.estimated_interaction import is_estimated
from drake_vs.loops.law_configs import Adaptive, Lqg
from drake_vs.systems import (
    EyeInHand,
    EyeToHand,
    FreeFlyingCamera,
    JointSpaceMapper,
    RealizedJointVelocity,
    RealizedTwist,
)

__all__ = ["JOINT_LAWS", "AddEyeInHandArm", "AddEyeToHandArm", "AddFreeCamera",
           "AddRealizedMotion", "check_joint_law"]

# How an arm follows the scheme: q̇ = J⁺ v_c from the law's twist, q̇ =
# −λ Ĵ_s⁺ e with Ĵ_s = L̂ ᶜX_N J(q) (34.38), or q̇ = −λ Ĵ_s⁺ e with Ĵ_s learned
# from (Δq, Δs) (the end of 34.9: no intrinsics, depth or arm model), which the
# law's "twist" then is.
JOINT_LAWS = ("twist", "direct", "estimated")


def AddFreeCamera(builder, *, period, X_WC_initial, max_linear_speed, max_angular_speed):
    """Adds a FreeFlyingCamera (``camera_twist`` in, ``X_WC`` out) and returns it."""
    return builder.AddNamedSystem("camera", FreeFlyingCamera(
        period=period, X_WC_initial=X_WC_initial, max_linear_speed=max_linear_speed,
        max_angular_speed=max_angular_speed))


def AddEyeInHandArm(builder, *, station, period, scheme, law, joint_law="twist",
                    gain=None, damping=0.0, singular_threshold=0.0,
                    position_limit_time_constant=0.1, near_limit_angle=np.radians(1.0),
                    model_instance=None, camera_mount=None):
    """Adds a JointSpaceMapper driving ``station`` (an ArmStation, a
    PanTiltStation: any station with ``plant``, ``camera_frame``, ``position``,
    ``velocity_command`` and position limits) from the law and returns it.

    ``joint_law="twist"``: the mapper reads the law's ``camera_twist`` (34.35).
    ``"estimated"``: the law's output is q̇ itself (its L̂ is Ĵ_s, learned from the
    joints' motion), which the mapper only keeps to the limits.
    ``"direct"``: it reads the law's sampled ``error`` and the scheme's L̂, held
    over the period, and applies q̇ = −Ĵ_s⁺ (λ e + ∂ê/∂t) (34.38; λ = ``gain``,
    ∂ê/∂t the scheme's ``error_time_derivative`` held likewise, where it has
    one); the law's twist is then only recorded, and the mapper's
    ``joint_margins`` are the law's (34.39, 34.40) against the true J_s (L_e of
    the scheme's ``true_interaction_matrix`` and the true mount). Either way the
    mapper sees q sampled at the control ticks (the command changes only there
    too), so q̇ is computed once per period and held, as a robot controller
    receiving joint velocities at the camera rate would hold it. The mapper keeps
    q inside the station's position limits (a margin inside the hard ones) and
    reports on ``limited_joint`` a clipped joint within ``near_limit_angle``
    [rad] of one.

    Args:
        scheme: the SchemePorts; law: the system with ``camera_twist``, ``error``.
        model_instance: the ModelInstanceIndex of the robot in ``station.plant``
            (its joints are the mapper's); default ``station.arm``.
        camera_mount: (tool frame N, X̂_NC 4×4, X_NC 4×4): the camera's mount on
            N as the law knows it (e.g. calibrated) and the true one; None: the
            plant's camera frame (exact).
    """
    if camera_mount is None:
        frame, placement, true_placement = station.camera_frame, EyeInHand(), EyeInHand()
    else:
        frame, X_NC_hat, X_NC = camera_mount
        placement, true_placement = EyeInHand(X_NC=X_NC_hat), EyeInHand(X_NC=X_NC)
    return _add_mapper(builder, station=station, period=period, scheme=scheme, law=law,
                       joint_law=joint_law, gain=gain, damping=damping,
                       singular_threshold=singular_threshold,
                       position_limit_time_constant=position_limit_time_constant,
                       near_limit_angle=near_limit_angle, model_instance=model_instance,
                       frame=frame, placement=placement, true_placement=true_placement)


def AddEyeToHandArm(builder, *, station, period, scheme, law, joint_law, gain,
                    X_C0_hat, X_C0, tool_pose=None, damping=0.0,
                    position_limit_time_constant=0.1, near_limit_angle=np.radians(1.0)):
    """Adds a JointSpaceMapper driving ``station`` (an ArmStation whose tool, the
    station's ``marker_frame``'s body frame ``link6``, carries the features) for a
    fixed camera (Fig. 34.15b), and returns it: as AddEyeInHandArm, with G =
    −ᶜX_N ᴺJ (34.36) from the tool's estimated pose in the camera on
    ``tool_pose`` (an abstract RigidTransform port, e.g. PnP of the markers,
    held over the period) or, without it, G = −ᶜX_0 ⁰J (34.37) with the law's
    extrinsic ``X_C0_hat`` (4×4). ``X_C0`` (4×4), the true extrinsic, gives the
    direct law's ``joint_margins``."""
    frame = station.plant.GetFrameByName("link6", station.arm)
    placement = EyeToHand() if tool_pose is not None else EyeToHand(X_C0=X_C0_hat)
    mapper = _add_mapper(builder, station=station, period=period, scheme=scheme, law=law,
                         joint_law=joint_law, gain=gain, damping=damping,
                         singular_threshold=0.0,
                         position_limit_time_constant=position_limit_time_constant,
                         near_limit_angle=near_limit_angle, model_instance=None,
                         frame=frame, placement=placement,
                         true_placement=EyeToHand(X_C0=X_C0))
    if tool_pose is not None:
        held = builder.AddNamedSystem("sampled_tool_pose", ZeroOrderHold(
            period, AbstractValue.Make(RigidTransform())))
        builder.Connect(tool_pose, held.get_input_port())
        builder.Connect(held.get_output_port(), mapper.GetInputPort("X_CN"))
    return mapper


def _add_mapper(builder, *, station, period, scheme, law, joint_law, gain, damping,
                singular_threshold, position_limit_time_constant, near_limit_angle,
                model_instance, frame, placement, true_placement):
    """The JointSpaceMapper of AddEyeInHandArm and AddEyeToHandArm, wired."""
    check_choice("joint_law", joint_law, JOINT_LAWS)
    direct = joint_law == "direct"
    if direct and scheme.interaction_matrix is None:
        raise ValueError("joint_law: 'direct' needs a scheme with an interaction "
                         "matrix L̂ (not one with a law of its own)")
    k = scheme.features.size()
    instance = station.arm if model_instance is None else model_instance
    margins = direct and scheme.true_interaction_matrix is not None
    mapper = builder.AddNamedSystem("mapper", JointSpaceMapper(
        plant=station.plant, camera_frame=frame,
        model_instance=instance, damping=damping,
        singular_threshold=singular_threshold,
        position_limit_time_constant=position_limit_time_constant,
        position_lower_limits=station.position_lower_limits,
        position_upper_limits=station.position_upper_limits,
        near_limit_angle=near_limit_angle,
        mode="joint" if joint_law == "estimated" else joint_law,
        num_features=k if direct else None, gain=gain if direct else None,
        placement=placement, true_placement=true_placement if margins else None))
    sampled_q = builder.AddNamedSystem("sampled_position", ZeroOrderHold(
        period, station.plant.num_positions(instance)))
    builder.Connect(station.position, sampled_q.get_input_port())
    builder.Connect(sampled_q.get_output_port(), mapper.GetInputPort("position"))
    if direct:
        # L̂ (and L_e, ∂ê/∂t) held like e: evaluated between ticks they would
        # render a new image.
        for name, port, size in (
                ("interaction_matrix", scheme.interaction_matrix, 6 * k),
                ("error_time_derivative", scheme.error_time_derivative, k),
                ("true_interaction_matrix",
                 scheme.true_interaction_matrix if margins else None, 6 * k)):
            if port is not None:
                held = builder.AddNamedSystem(f"sampled_{name}", ZeroOrderHold(period, size))
                builder.Connect(port, held.get_input_port())
                builder.Connect(held.get_output_port(), mapper.GetInputPort(name))
        builder.Connect(law.GetOutputPort("error"), mapper.GetInputPort("error"))
        builder.Connect(law.GetOutputPort("status"), mapper.GetInputPort("law_status"))
    else:
        commanded = (law.GetOutputPort("camera_twist") if scheme.commanded_twist is None
                     else scheme.commanded_twist)
        builder.Connect(commanded,
                        mapper.GetInputPort("joint_velocity" if joint_law == "estimated"
                                            else "camera_twist"))
    builder.Connect(mapper.GetOutputPort("velocity_command"), station.velocity_command)
    return mapper


def check_joint_law(joint_law, scheme, gain, law=None):
    """Raises ValueError (naming ``joint_law`` or ``gain``) unless the arm's
    ``joint_law`` fits the scheme config, the gain and the law config."""
    check_choice("joint_law", joint_law, JOINT_LAWS)
    estimated = is_estimated(scheme)
    if joint_law == "direct":
        if getattr(scheme, "own_law", False):
            raise ValueError(f"joint_law: 'direct' needs L̂, and {scheme.name} has a law "
                             f"of its own")
        if isinstance(gain, Adaptive):
            raise ValueError("gain: joint_law 'direct' takes a constant gain λ, not "
                             "!Adaptive")
        if estimated:
            raise ValueError("joint_law: 'direct' maps L̂ through the arm's Jacobian; "
                             "for an L̂ learned from motion use 'twist' or 'estimated'")
        if isinstance(law, Lqg):
            raise ValueError("joint_law: 'direct' is a law of its own; law: !Lqg needs "
                             "'twist' or 'estimated'")
    if joint_law == "estimated" and not (estimated and scheme.numerical.initial == "probing"):
        raise ValueError("joint_law: 'estimated' learns Ĵ_s from the joints' motion: it "
                         "needs a scheme with interaction: batch or broyden, started by "
                         "probing")


def AddRealizedMotion(builder, *, scheme, period, joint_law, position, X_WC):
    """What an L̂ learned from motion (34.2.9) pairs with Δs on an arm: the
    camera's twist realised over each period, from its pose ``X_WC`` (a dynamic
    arm lags its command), or for joint_law "estimated" the joints' velocities
    from ``position`` (no arm model). Returns its port; None for an analytic L̂
    (``scheme`` its config)."""
    if not is_estimated(scheme):
        return None
    if joint_law == "estimated":
        motion = builder.AddNamedSystem("realized_joint_velocity", RealizedJointVelocity(
            period=period, num_positions=position.size()))
        builder.Connect(position, motion.GetInputPort("position"))
        return motion.GetOutputPort("applied_velocity")
    motion = builder.AddNamedSystem("realized_twist", RealizedTwist(period=period))
    builder.Connect(X_WC, motion.GetInputPort("X_WC"))
    return motion.GetOutputPort("applied_twist")
