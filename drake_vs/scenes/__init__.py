"""Scene builders (layer 4): the arm, the target, the cameras, added to a builder."""

from drake_vs.scenes.arm import TARGET_POINTS_O, VIPER850_Q_READY
from drake_vs.scenes.arm_station import ARM_DYNAMICS, AddArmStation, ArmStation, PdGains
from drake_vs.scenes.camera_ik import solve_camera_ik
from drake_vs.scenes.rgbd_camera import AddRgbdCamera, CameraModelFromConfig

__all__ = [
    "ARM_DYNAMICS",
    "AddArmStation",
    "AddRgbdCamera",
    "ArmStation",
    "CameraModelFromConfig",
    "PdGains",
    "TARGET_POINTS_O",
    "VIPER850_Q_READY",
    "solve_camera_ik",
]
