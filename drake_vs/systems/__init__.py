"""Drake systems (layer 3): thin shells over the layer-2 methods, each a LeafSystem
or a small Diagram whose LeafSystem computes its vector outputs in one packed output
that a (C++) Demultiplexer splits into the named ports."""

from drake_vs.systems.camera_jacobian import CameraJacobian, EyeInHand, EyeToHand
from drake_vs.systems.camera_path_visualizer import CameraPathVisualizer
from drake_vs.systems.estimators import HomographyEstimator, PoseEstimator
from drake_vs.systems.feature_detector import FeatureDetector
from drake_vs.systems.feature_noise import FeatureNoise
from drake_vs.systems.feature_trajectory import FeatureTrajectorySource
from drake_vs.systems.fiducial_detector import FiducialDetector
from drake_vs.systems.frame_pose import FramePoseFromPositions
from drake_vs.systems.free_body_positions import FreeBodyPositions
from drake_vs.systems.free_flying_camera import FreeFlyingCamera
from drake_vs.systems.interaction_matrix_estimator import InteractionMatrixEstimator
from drake_vs.systems.joint_space_mapper import JointSpaceMapper
from drake_vs.systems.lens_distortion import LensDistortionStage
from drake_vs.systems.lqg_servo_controller import LqgServoController
from drake_vs.systems.meshcat_pose import MeshcatPoseSetter
from drake_vs.systems.numerical_interaction_estimator import NumericalInteractionEstimator
from drake_vs.systems.occluder_pose import OccluderPose
from drake_vs.systems.point_projector import PointProjector
from drake_vs.systems.quadrotor_servo import (
    DerotatedPoints,
    ImuAttitude,
    VelocityReferenceFromTwist,
)
from drake_vs.systems.realized_motion import RealizedJointVelocity, RealizedTwist
from drake_vs.systems.pose_features import FeaturesFromPose, FeaturesFromVectors, PoseFeatures
from drake_vs.systems.relative_pose import RelativePose
from drake_vs.systems.scheme_controllers import PartitionedController, SwitchingController
from drake_vs.systems.servo_diagnostics import ServoDiagnostics
from drake_vs.systems.target_motion_estimator import TargetMotionEstimator
from drake_vs.systems.target_trajectory_source import TargetTrajectorySource
from drake_vs.systems.timed_occlusion import TimedOcclusion
from drake_vs.systems.two_view_estimators import EssentialEstimator, StereoDepthEstimator
from drake_vs.systems.unicycle_base import UnicycleBase
from drake_vs.systems.wheeled_base_laws import WheeledBaseServoLaw
from drake_vs.systems.visual_servo_controller import VisualServoController

__all__ = [
    "CameraJacobian",
    "CameraPathVisualizer",
    "DerotatedPoints",
    "EssentialEstimator",
    "EyeInHand",
    "EyeToHand",
    "FeatureDetector",
    "FeatureNoise",
    "FeatureTrajectorySource",
    "FiducialDetector",
    "FeaturesFromPose",
    "FeaturesFromVectors",
    "FramePoseFromPositions",
    "FreeBodyPositions",
    "FreeFlyingCamera",
    "HomographyEstimator",
    "ImuAttitude",
    "InteractionMatrixEstimator",
    "JointSpaceMapper",
    "LensDistortionStage",
    "LqgServoController",
    "MeshcatPoseSetter",
    "NumericalInteractionEstimator",
    "OccluderPose",
    "PartitionedController",
    "PointProjector",
    "PoseEstimator",
    "PoseFeatures",
    "RealizedJointVelocity",
    "RealizedTwist",
    "RelativePose",
    "ServoDiagnostics",
    "StereoDepthEstimator",
    "SwitchingController",
    "TargetMotionEstimator",
    "TargetTrajectorySource",
    "TimedOcclusion",
    "UnicycleBase",
    "VelocityReferenceFromTwist",
    "VisualServoController",
    "WheeledBaseServoLaw",
]
