"""A rendered RGB-D camera mounted on any frame: Drake's RgbdSensor, headless VTK."""

import copy

from pydrake.systems.lcm import ApplyLcmBusConfig
from pydrake.systems.sensors import ApplyCameraConfig

from drake_vs.camera_model import PinholeCamera

# ApplyCameraConfig publishes images over LCM (rendering every 1/fps whether or not
# anyone reads them) unless its bus is opted out; the library never publishes.
_OPT_OUT_BUS = "drake_vs_opt_out"


def AddRgbdCamera(builder, config, *, plant=None, scene_graph=None):
    """Adds an ``RgbdSensor`` described by ``config`` and returns it.

    The sensor renders only when one of its image ports is evaluated (a controller
    sampling it once per period), with RenderEngineVtk, which works headless here
    (EGL); no LCM traffic is set up.

    Args:
        builder: a DiagramBuilder that holds the plant and scene graph.
        config: a ``pydrake.systems.sensors.CameraConfig``; ``X_PB.base_frame``
            names the frame it is mounted on (e.g. ``"arm::camera_optical"``). An
            empty ``renderer_class`` becomes ``"RenderEngineVtk"``.
        plant, scene_graph: default to the systems named "plant" and "scene_graph".

    Returns:
        The ``RgbdSensor`` (named ``rgbd_sensor_{config.name}``), with output
        ports ``color_image``, ``depth_image_32f``, ``depth_image_16u``,
        ``label_image``, ``body_pose_in_world``.
    """
    config = copy.copy(config)
    if not config.renderer_class:
        config.renderer_class = "RenderEngineVtk"
    config.lcm_bus = f"{_OPT_OUT_BUS}_{config.name}"  # One (empty) bus per camera.
    lcm_buses = ApplyLcmBusConfig({config.lcm_bus: None}, builder)
    ApplyCameraConfig(config=config, builder=builder, lcm_buses=lcm_buses,
                      plant=plant, scene_graph=scene_graph)
    return builder.GetSubsystemByName(f"rgbd_sensor_{config.name}")


def CameraModelFromConfig(config):
    """The PinholeCamera of a ``CameraConfig``'s color camera."""
    color, _ = config.MakeCameras()
    return PinholeCamera.FromCameraInfo(color.core().intrinsics())
