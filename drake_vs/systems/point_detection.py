"""What every image-point detector system shares (FeatureDetector's disks,
FiducialDetector's marker corners): from the points found in the colour image,
the packed outputs — normalised features, pixels, visibility, depths and status —
never NaN, and the wiring into a Diagram and onto an RgbdSensor."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.sensors import ImageDepth32F, ImageRgba8U

from drake_vs.camera_model import PinholeCamera
from drake_vs.systems._ports import PackedLayout, export_split
from drake_vs.vision.disks import depth_at
from drake_vs.vision.distortion import LensDistortion, undistort_points

__all__ = ["PointDetection", "add_point_detector", "build_point_detector",
           "check_detector_camera", "check_detector_distortion", "check_image_size"]


class PointDetection(LeafSystem):
    """Runs ``detect(rgb) -> (uv (n, 2) pixel indices, found (n,) bools)`` on the
    colour image once per context and packs the detector's outputs: the pixels
    (indices + ``pixel_offset``, undistorted with ``distortion`` where one is
    given), their normalised features (34.7), visibility, the median depth
    around each found point and status (0 when all are found). ``name`` is the
    detector's, for its error messages."""

    def __init__(self, *, name, camera, detect, num_points, depth_radius_px,
                 pixel_offset, distortion=None):
        super().__init__()
        self._name, self._camera, self._detect = name, camera, detect
        self._depth_radius_px = depth_radius_px
        self._pixel_offset = float(pixel_offset)
        self._distortion = distortion
        n = num_points
        self.layout = PackedLayout([("features", 2 * n), ("pixels", 2 * n),
                                    ("visibility", n), ("depths", n),
                                    ("depth_valid", n), ("status", 1)])
        self._color_port = self.DeclareAbstractInputPort(
            "color_image", AbstractValue.Make(ImageRgba8U()))
        self._depth_port = self.DeclareAbstractInputPort(
            "depth_image_32f", AbstractValue.Make(ImageDepth32F()))
        self.DeclareVectorOutputPort(
            "detection", self.layout.size, self._Calc,
            prerequisites_of_calc={self._color_port.ticket(), self._depth_port.ticket()})

    def _Calc(self, context, output):
        image = self._color_port.Eval(context)
        check_image_size(self._name, "color_image", image, self._camera)
        index_uv, found = self._detect(image.data)
        cam = self._camera
        uv = index_uv + self._pixel_offset
        if self._distortion is not None and found.any():
            # The lens moved each point; the model's normalising (34.7) is of
            # ideal pinhole pixels.
            uv = uv.copy()
            uv[found] = undistort_points(uv[found], cam, self._distortion)
        pixels = np.where(found[:, None], uv, 0.0)
        features = np.where(found[:, None], cam.pixel_to_normalized(uv), 0.0)
        depths = np.zeros(len(found))
        depth_valid = np.zeros(len(found))
        if self._depth_port.HasValue(context):
            depth = self._depth_port.Eval(context)
            check_image_size(self._name, "depth_image_32f", depth, self._camera)
            for i in np.flatnonzero(found):  # Read where the point is in the image.
                z, ok = depth_at(depth.data, index_uv[i], self._depth_radius_px)
                if ok:
                    depths[i], depth_valid[i] = z, 1.0
        self.layout.write(
            output,
            features=np.nan_to_num(features.reshape(-1), nan=0.0, posinf=0.0,
                                   neginf=0.0),
            pixels=np.nan_to_num(pixels.reshape(-1), nan=0.0, posinf=0.0, neginf=0.0),
            visibility=found.astype(float),
            depths=depths,
            depth_valid=depth_valid,
            status=(0.0 if found.all() else 1.0,))


def check_image_size(name, port, image, camera):
    """A Drake image read from ``port`` of system ``name`` has ``camera``'s size."""
    if (image.width(), image.height()) != (camera.width, camera.height):
        raise ValueError(
            f"{name}: {port} is {image.width()}×{image.height()}, the camera model "
            f"{camera.width}×{camera.height}")


def check_detector_camera(name, camera):
    if not isinstance(camera, PinholeCamera):
        raise TypeError(f"{name} camera must be a PinholeCamera, got "
                        f"{type(camera).__name__}")


def check_detector_distortion(name, distortion, camera):
    """``distortion`` is None or a LensDistortion valid for ``camera``."""
    if distortion is None:
        return
    if not isinstance(distortion, LensDistortion):
        raise TypeError(f"{name} distortion must be a LensDistortion or None, got "
                        f"{type(distortion).__name__}")
    distortion.Validate(f"{name} distortion", camera)


def build_point_detector(diagram, detection):
    """Builds ``diagram`` (a Diagram being constructed) around the
    PointDetection ``detection``: its two image inputs exported, its packed
    output split into the named outputs."""
    builder = DiagramBuilder()
    builder.AddNamedSystem("detection", detection)
    for name in ("color_image", "depth_image_32f"):
        builder.ExportInput(detection.GetInputPort(name), name)
    export_split(builder, detection.GetOutputPort("detection"), detection.layout)
    builder.BuildInto(diagram)


def add_point_detector(builder, sensor, make, *, camera, name, label):
    """Adds ``make(camera)`` (a detector Diagram) named ``name`` to ``builder``,
    fed by ``sensor`` (an RgbdSensor): its ``color_image`` and
    ``depth_image_32f`` are connected. ``camera`` defaults to the sensor's
    colour intrinsics; a different model (a miscalibration) must still have the
    sensor's image size, checked here at build time (``label`` names the
    detector in the error). Returns the detector."""
    intrinsics = sensor.default_color_render_camera().core().intrinsics()
    if camera is None:
        camera = PinholeCamera.FromCameraInfo(intrinsics)
    elif (camera.width, camera.height) != (intrinsics.width(), intrinsics.height()):
        raise ValueError(
            f"{label}: the camera model is {camera.width}×{camera.height}, "
            f"the sensor renders {intrinsics.width()}×{intrinsics.height()}")
    detector = builder.AddNamedSystem(name, make(camera))
    builder.Connect(sensor.GetOutputPort("color_image"),
                    detector.GetInputPort("color_image"))
    builder.Connect(sensor.GetOutputPort("depth_image_32f"),
                    detector.GetInputPort("depth_image_32f"))
    return detector
