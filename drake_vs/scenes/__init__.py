"""Scene builders (layer 4): the arm (with tool markers), the pan-tilt head, the
quadrotor and its inner loop, the wheeled base's geometry, the target (fixed or
moving), the cameras (on a robot or in the world), added to a builder."""

from drake_vs.scenes.arm import TARGET_POINTS_O, VIPER850_Q_READY
from drake_vs.scenes.arm_reach import check_arm_target_path, check_camera_path_reachable
from drake_vs.scenes.arm_station import ARM_DYNAMICS, AddArmStation, ArmStation, PdGains
from drake_vs.scenes.camera_ik import solve_camera_ik
from drake_vs.scenes.eye_to_hand_ik import solve_tool_pose_ik
from drake_vs.scenes.moving_target import AddMovingTarget, AddOccluder, MovingBody
from drake_vs.scenes.pan_tilt import AddPanTilt
from drake_vs.scenes.quadrotor import AddQuadrotor, Quadrotor, QuadrotorParams
from drake_vs.scenes.quadrotor_control import AddQuadrotorVelocityController
from drake_vs.scenes.pan_tilt_station import AddPanTiltStation, PanTiltStation
from drake_vs.scenes.rgbd_camera import AddRgbdCamera, CameraModelFromConfig
from drake_vs.scenes.tool_markers import AddToolMarkers
from drake_vs.scenes.wheeled_base import AddWheeledBaseGeometry, AddWheeledBaseGeometryFor
from drake_vs.scenes.world_camera import look_at, world_camera_config

__all__ = [
    "ARM_DYNAMICS",
    "AddArmStation",
    "AddMovingTarget",
    "AddOccluder",
    "AddPanTilt",
    "AddPanTiltStation",
    "AddQuadrotor",
    "AddQuadrotorVelocityController",
    "AddRgbdCamera",
    "AddToolMarkers",
    "AddWheeledBaseGeometry",
    "AddWheeledBaseGeometryFor",
    "ArmStation",
    "CameraModelFromConfig",
    "MovingBody",
    "PanTiltStation",
    "PdGains",
    "Quadrotor",
    "QuadrotorParams",
    "TARGET_POINTS_O",
    "VIPER850_Q_READY",
    "check_arm_target_path",
    "check_camera_path_reachable",
    "look_at",
    "solve_camera_ik",
    "solve_tool_pose_ik",
    "world_camera_config",
]
