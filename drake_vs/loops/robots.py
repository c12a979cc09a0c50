"""Robots: how a loop turns the law's command into motion.

``AddFreeCamera`` is the chapter's kinematic camera; ``AddEyeInHandArm`` drives an
arm station carrying the camera, through the camera twist (34.35) or the direct
joint-space law on e and L̂ (34.38).
"""

import numpy as np
from pydrake.systems.primitives import ZeroOrderHold

from drake_vs.systems import FreeFlyingCamera, JointSpaceMapper

__all__ = ["JOINT_LAWS", "AddEyeInHandArm", "AddFreeCamera"]

# How an arm follows the scheme: q̇ = J⁺ v_c from the law's twist, or
# q̇ = −λ Ĵ_s⁺ e with Ĵ_s = L̂ ᶜX_N J(q) (34.38).
JOINT_LAWS = ("twist", "direct")


def AddFreeCamera(builder, *, period, X_WC_initial, max_linear_speed, max_angular_speed):
    """Adds a FreeFlyingCamera (``camera_twist`` in, ``X_WC`` out) and returns it."""
    return builder.AddNamedSystem("camera", FreeFlyingCamera(
        period=period, X_WC_initial=X_WC_initial, max_linear_speed=max_linear_speed,
        max_angular_speed=max_angular_speed))


def AddEyeInHandArm(builder, *, station, period, scheme, law, joint_law="twist",
                    gain=None, damping=0.0, singular_threshold=0.0,
                    position_limit_time_constant=0.1, near_limit_angle=np.radians(1.0)):
    """Adds a JointSpaceMapper driving ``station`` (an ArmStation) from the law
    and returns it.

    ``joint_law="twist"``: the mapper reads the law's ``camera_twist`` (34.35).
    ``"direct"``: it reads the law's sampled ``error`` and the scheme's L̂, held
    over the period, and applies q̇ = −λ Ĵ_s⁺ e (34.38; λ = ``gain``); the law's
    twist is then only recorded. Either way the mapper sees q sampled at the
    control ticks (the command changes only there too), so q̇ is computed once per
    period and held, as a robot controller receiving joint velocities at the
    camera rate would hold it. The mapper keeps q inside the station's position
    limits (a margin inside the hard ones) and reports on ``limited_joint`` a
    clipped joint within ``near_limit_angle`` [rad] of one.

    Args:
        scheme: the SchemePorts; law: the system with ``camera_twist``, ``error``.
    """
    if joint_law not in JOINT_LAWS:
        raise ValueError(f"joint_law: unknown {joint_law!r}; expected one of {JOINT_LAWS}")
    direct = joint_law == "direct"
    if direct and scheme.interaction_matrix is None:
        raise ValueError("joint_law: 'direct' needs a scheme with an interaction "
                         "matrix L̂ (not one with a law of its own)")
    k = scheme.features.size()
    mapper = builder.AddNamedSystem("mapper", JointSpaceMapper(
        plant=station.plant, camera_frame=station.camera_frame,
        model_instance=station.arm, damping=damping,
        singular_threshold=singular_threshold,
        position_limit_time_constant=position_limit_time_constant,
        position_lower_limits=station.position_lower_limits,
        position_upper_limits=station.position_upper_limits,
        near_limit_angle=near_limit_angle, mode=joint_law, num_features=k if direct else None,
        gain=gain if direct else None))
    sampled_q = builder.AddNamedSystem("sampled_position", ZeroOrderHold(
        period, station.plant.num_positions(station.arm)))
    builder.Connect(station.position, sampled_q.get_input_port())
    builder.Connect(sampled_q.get_output_port(), mapper.GetInputPort("position"))
    if direct:
        # L̂ held like e: evaluated between ticks it would render a new image.
        sampled_L = builder.AddNamedSystem("sampled_interaction_matrix",
                                           ZeroOrderHold(period, 6 * k))
        builder.Connect(scheme.interaction_matrix, sampled_L.get_input_port())
        builder.Connect(sampled_L.get_output_port(),
                        mapper.GetInputPort("interaction_matrix"))
        builder.Connect(law.GetOutputPort("error"), mapper.GetInputPort("error"))
    else:
        builder.Connect(scheme.commanded_twist or law.GetOutputPort("camera_twist"),
                        mapper.GetInputPort("camera_twist"))
    builder.Connect(mapper.GetOutputPort("velocity_command"), station.velocity_command)
    return mapper
