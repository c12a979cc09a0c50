"""A rendered RGB-D camera mounted on any frame: Drake's RgbdSensor, headless VTK."""

import copy

from pydrake.common.schema import Transform
from pydrake.systems.lcm import ApplyLcmBusConfig
from pydrake.systems.sensors import ApplyCameraConfig, CameraConfig

from drake_vs.camera_model import PinholeCamera
from drake_vs.scenes.arm_station import RENDERER_NAME

# ApplyCameraConfig publishes images over LCM (rendering every 1/fps whether or not
# anyone reads them) unless its bus is opted out; the library never publishes.
_OPT_OUT_BUS = "drake_vs_opt_out"


def frame_camera_config(*, name, image_size, fov_y_deg, base_frame, z_far):
    """The ``CameraConfig`` of an RGB-D camera on the frame ``base_frame``
    ("model::frame", Drake's camera axes), ``image_size`` (width, height) [px],
    the vertical ``fov_y_deg``, depth from 0.05 m to ``z_far`` [m], rendered by
    the RENDERER_NAME RenderEngineVtk every drake_vs SceneGraph has."""
    width, height = image_size
    return CameraConfig(name=name, width=width, height=height,
                        focal=CameraConfig.FovDegrees(y=fov_y_deg),
                        depth=True, z_near=0.05, z_far=z_far,
                        renderer_name=RENDERER_NAME, renderer_class="RenderEngineVtk",
                        X_PB=Transform(base_frame=base_frame))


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
