"""Control laws and their diagnostics (layer 2)."""

from drake_vs.control.diagnostics import (
    InteractionDiagnostics,
    ServoDiagnosticsSample,
    condition_number,
    interaction_diagnostics,
    motion_perceptibility,
    servo_diagnostics,
    stability_margins,
)
from drake_vs.control.eye_to_hand import (
    JointSpaceMargins,
    base_referenced_jacobian,
    eye_to_hand_feature_jacobian,
    eye_to_hand_feature_jacobian_from_base,
    joint_space_stability_margins,
)
from drake_vs.control.law import (
    DEFAULT_RCOND,
    AdaptiveGain,
    pseudo_inverse,
    saturate_twist,
    servo_velocity,
)
from drake_vs.control.status import ServoStatus
from drake_vs.control.servo import ServoCommand, servo_step
from drake_vs.control.partitioned import (
    PartitionedCommand,
    longest_segment_pair,
    partitioned_velocity,
    polygon_sigma,
    polygon_sigma_interaction,
    segment_angle,
    segment_angle_interaction,
)
from drake_vs.control.switching import (
    ServoLaw,
    SwitchingState,
    lyapunov_functions,
    next_law,
    switching_step,
)
from drake_vs.control.trajectory import (
    PROFILES,
    FeatureTrajectory,
    plan_feature_trajectory,
    tracking_velocity,
)
from drake_vs.control.unicycle import (
    camera_point_jacobian,
    check_polar_gains,
    polar_coordinates,
    polar_law,
    redundancy_law,
    unicycle_step,
)


__all__ = [
    "AdaptiveGain",
    "DEFAULT_RCOND",
    "FeatureTrajectory",
    "InteractionDiagnostics",
    "JointSpaceMargins",
    "PROFILES",
    "PartitionedCommand",
    "ServoCommand",
    "ServoLaw",
    "ServoDiagnosticsSample",
    "ServoStatus",
    "SwitchingState",
    "base_referenced_jacobian",
    "camera_point_jacobian",
    "check_polar_gains",
    "condition_number",
    "eye_to_hand_feature_jacobian",
    "eye_to_hand_feature_jacobian_from_base",
    "interaction_diagnostics",
    "joint_space_stability_margins",
    "longest_segment_pair",
    "motion_perceptibility",
    "lyapunov_functions",
    "next_law",
    "partitioned_velocity",
    "plan_feature_trajectory",
    "polar_coordinates",
    "polar_law",
    "polygon_sigma",
    "polygon_sigma_interaction",
    "pseudo_inverse",
    "redundancy_law",
    "saturate_twist",
    "servo_diagnostics",
    "segment_angle",
    "segment_angle_interaction",
    "servo_step",
    "servo_velocity",
    "stability_margins",
    "switching_step",
    "tracking_velocity",
    "unicycle_step",
]
