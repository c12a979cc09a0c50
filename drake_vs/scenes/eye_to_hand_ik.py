"""Where must the arm be for a fixed camera to see its tool markers at a given
pose? Inverse kinematics for eye-to-hand servoing (34.9, Fig. 34.15b; layer 4).

The camera C is fixed in the world at X_WC; the markers' frame M rides on the
flange (``drake_vs.scenes.tool_markers``). Seeing M at X_CM in the camera means
putting M at X_WM = X_WC · X_CM, which ``reach_frame_pose``
(``drake_vs.scenes.arm_reach``: Gauss–Newton on M's world pose error with M's
Jacobian, each step projected onto the joint limits) solves for q. Teaching the
eye-to-hand goal (place the arm so, render, detect) and placing the start both
need it.
"""

import math

from pydrake.math import RigidTransform

from drake_vs.checks import check_positive
from drake_vs.scenes.arm_reach import reach_frame_pose
from drake_vs.scenes.arm_station import POSITION_LIMIT_MARGIN

__all__ = ["solve_tool_pose_ik"]


def solve_tool_pose_ik(plant, arm, marker_frame, X_CM_desired, X_WC, q_guess, *,
                       position_lower_limits=None, position_upper_limits=None,
                       position_tolerance=1e-6, rotation_tolerance=1e-6,
                       iterations=100, field="X_CM_desired"):
    """Returns the arm's q that puts the markers at ``X_CM_desired`` in the fixed
    camera at ``X_WC`` (module docstring), within the joint limits.

    The solution is the one the bounded Gauss–Newton reaches from ``q_guess``
    (clipped into the limits); the camera's view of the markers is not checked
    (render and detect there for that).

    Args:
        plant: a finalized MultibodyPlant with the arm and the markers (e.g. an
            ``ArmStation``'s ``plant`` with ``tool_markers=True``).
        arm: the arm's ModelInstanceIndex.
        marker_frame: the markers' frame M, of ``plant`` (``station.marker_frame``).
        X_CM_desired: RigidTransform, the markers' desired pose in the camera.
        X_WC: RigidTransform, the camera's pose in the world.
        q_guess: (6,) the start of the iterations [rad].
        position_lower_limits, position_upper_limits: (nq,) the joint range [rad];
            default: the plant's, ``POSITION_LIMIT_MARGIN`` inside (the
            ``ArmStation``'s command limits).
        position_tolerance, rotation_tolerance: the largest residual position
            [m] and rotation [rad] errors of M accepted.
        iterations: the most Gauss–Newton steps.
        field: the name the unreachable error starts with (the scenario field
            the pose comes from).

    Returns:
        (nq,) the joint positions [rad].

    Raises:
        ValueError: ``f"{field}: ..."`` when the pose is not reached within the
            joint limits (with the residual and the joints at a limit); bad
            arguments (naming the argument).
    """
    for name, value in (("X_CM_desired", X_CM_desired), ("X_WC", X_WC)):
        if not isinstance(value, RigidTransform):
            raise ValueError(f"{name}: must be a RigidTransform, got {value!r}")
    position_tolerance = check_positive("position_tolerance", position_tolerance)
    rotation_tolerance = check_positive("rotation_tolerance", rotation_tolerance)
    if position_lower_limits is None:
        position_lower_limits = plant.GetPositionsFromArray(
            arm, plant.GetPositionLowerLimits()) + POSITION_LIMIT_MARGIN
    if position_upper_limits is None:
        position_upper_limits = plant.GetPositionsFromArray(
            arm, plant.GetPositionUpperLimits()) - POSITION_LIMIT_MARGIN
    reach = reach_frame_pose(plant, arm, marker_frame, X_WC.multiply(X_CM_desired),
                             q_guess, position_lower_limits=position_lower_limits,
                             position_upper_limits=position_upper_limits,
                             iterations=iterations)
    if (reach.position_error > position_tolerance
            or reach.rotation_error > rotation_tolerance):
        at_limit = reach.joints_at_limits
        raise ValueError(
            f"{field}: the arm cannot put the tool markers at this pose in the camera "
            f"within its joint limits: the closest it gets from q_guess is "
            f"{reach.position_error:.3g} m and "
            f"{math.degrees(reach.rotation_error):.3g}° away (tolerance {position_tolerance:.3g} m, "
            f"{math.degrees(rotation_tolerance):.3g}°)"
            + (f"; at a limit: {', '.join(at_limit)}" if at_limit else ""))
    return reach.q
