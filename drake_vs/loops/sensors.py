"""Sensors: how a loop turns the world into ``Measurements``.

``AddPointSensor`` projects the target model exactly (no rendering: the chapter's
simulations, fast and exact); ``AddDiskCamera`` renders an RGB-D camera mounted on
a robot frame and detects the target's disks in its images.
"""

from drake_vs.camera_model import PinholeCamera
from drake_vs.loops.ports import Measurements
from drake_vs.scenes.rgbd_camera import AddRgbdCamera
from drake_vs.systems import FeatureDetector, LensDistortionStage, PointProjector

__all__ = ["AddDiskCamera", "AddPointSensor"]


def AddPointSensor(builder, *, p_OP, X_WO, camera, X_WC):
    """Adds a PointProjector of the target points ``p_OP`` (n, 3) at ``X_WO``, seen
    from the camera pose port ``X_WC``, through ``camera`` (a PinholeCamera).

    Returns:
        (PointProjector, Measurements) with the exact ``X_CO``.
    """
    projector = builder.AddNamedSystem("projector", PointProjector(
        p_OP=p_OP, X_WO=X_WO, camera=camera))
    builder.Connect(X_WC, projector.GetInputPort("X_WC"))
    return projector, Measurements(
        features=projector.GetOutputPort("features"),
        depths=projector.GetOutputPort("depths"),
        visibility=projector.GetOutputPort("visibility"),
        X_CO=projector.GetOutputPort("X_CO"))


def AddDiskCamera(builder, *, config, camera, plant, scene_graph, distortion=None):
    """Adds the RgbdSensor of ``config`` (a CameraConfig; ``X_PB.base_frame`` is
    the frame it rides on) and a FeatureDetector of the target's disks in its
    images, through the intrinsics ``camera`` (possibly miscalibrated).

    With ``distortion`` (a LensDistortion, not all zero) a LensDistortionStage
    ("lens") distorts the sensor's images with the sensor's true intrinsics, and
    the detector removes it with ``camera`` and the same coefficients.

    Returns:
        (RgbdSensor, FeatureDetector, Measurements); no pose is measured.
    """
    sensor = AddRgbdCamera(builder, config, plant=plant, scene_graph=scene_graph)
    if distortion is None or distortion.is_identity():
        detector = FeatureDetector.AddToBuilder(builder, sensor, camera=camera)
        image = sensor.GetOutputPort("color_image")
    else:
        true_camera = PinholeCamera.FromCameraInfo(
            sensor.default_color_render_camera().core().intrinsics())
        lens = builder.AddNamedSystem("lens", LensDistortionStage(true_camera,
                                                                  distortion))
        detector = builder.AddNamedSystem("detector", FeatureDetector(
            camera=camera, distortion=distortion))
        for name in ("color_image", "depth_image_32f"):
            builder.Connect(sensor.GetOutputPort(name), lens.GetInputPort(name))
            builder.Connect(lens.GetOutputPort(name), detector.GetInputPort(name))
        image = lens.GetOutputPort("color_image")
    return sensor, detector, Measurements(
        features=detector.GetOutputPort("features"),
        depths=detector.GetOutputPort("depths"),
        visibility=detector.GetOutputPort("visibility"),
        image=image)
