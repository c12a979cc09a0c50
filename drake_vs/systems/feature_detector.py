"""Coloured-disk feature detector: RGB(-D) images → image-point features (layer 3)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.sensors import ImageDepth32F, ImageRgba8U

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET, PinholeCamera
from drake_vs.checks import check_positive
from drake_vs.systems._ports import PackedLayout, export_split
from drake_vs.vision import disks as _disks
from drake_vs.vision.disks import DEFAULT_COLORS, DiskColor


class _Detection(LeafSystem):
    """Detects the disks in one image and computes the parts of ``layout`` packed
    (all finite); FeatureDetector names them."""

    def __init__(self, camera, colors, min_area_px, max_aspect, depth_radius_px,
                 pixel_offset, layout):
        super().__init__()
        self._camera = camera
        self._colors = colors
        self._min_area_px = min_area_px
        self._max_aspect = max_aspect
        self._depth_radius_px = depth_radius_px
        self._pixel_offset = pixel_offset
        self._layout = layout
        self._color_port = self.DeclareAbstractInputPort(
            "color_image", AbstractValue.Make(ImageRgba8U()))
        self._depth_port = self.DeclareAbstractInputPort(
            "depth_image_32f", AbstractValue.Make(ImageDepth32F()))
        self.DeclareVectorOutputPort(
            "detection", layout.size, self._Calc,
            prerequisites_of_calc={self._color_port.ticket(), self._depth_port.ticket()})

    def _Calc(self, context, output):
        image = self._color_port.Eval(context)
        cam = self._camera
        if (image.width(), image.height()) != (cam.width, cam.height):
            raise ValueError(
                f"FeatureDetector: color_image is {image.width()}×{image.height()}, "
                f"the camera model {cam.width}×{cam.height}")
        # Looked up at call time (module attribute) so tests can count calls.
        det = _disks.detect_disks(image.data, self._colors,
                                  min_area_px=self._min_area_px,
                                  max_aspect=self._max_aspect)
        found = det.found
        n = len(self._colors)
        uv = det.uv + self._pixel_offset
        pixels = np.where(found[:, None], uv, 0.0)
        features = np.where(found[:, None], cam.pixel_to_normalized(uv), 0.0)
        depths = np.zeros(n)
        depth_valid = np.zeros(n)
        if self._depth_port.HasValue(context):
            depth = self._depth_port.Eval(context)
            if (depth.width(), depth.height()) != (cam.width, cam.height):
                raise ValueError(
                    f"FeatureDetector: depth_image_32f is {depth.width()}×"
                    f"{depth.height()}, the camera model {cam.width}×{cam.height}")
            data = depth.data
            for i in np.flatnonzero(found):
                z, ok = _disks.depth_at(data, det.uv[i], self._depth_radius_px)
                if ok:
                    depths[i], depth_valid[i] = z, 1.0
        self._layout.write(
            output,
            features=np.nan_to_num(features.reshape(-1), nan=0.0, posinf=0.0,
                                   neginf=0.0),
            pixels=np.nan_to_num(pixels.reshape(-1), nan=0.0, posinf=0.0, neginf=0.0),
            visibility=found.astype(float),
            depths=depths,
            depth_valid=depth_valid,
            status=(0.0 if det.all_found else 1.0,))


class FeatureDetector(Diagram):
    """Detects the target's coloured disks and outputs them as point features.

    .. pydrake_system::

        name: FeatureDetector
        input_ports:
        - color_image
        - depth_image_32f (optional)
        output_ports:
        - features
        - pixels
        - visibility
        - depths
        - depth_valid
        - status

    Point i is the disk of ``colors[i]``, so the points keep their order (and
    never swap) wherever the disks are in the image. ``features`` is
    s = (x_1, y_1, …, x_N, y_N) in normalised coordinates, ``pixels`` the same
    centroids (u_1, v_1, …) in the camera model's image coordinates (pixel
    indices + ``pixel_offset``); both are 0 for a point that is not found.
    ``visibility`` is 1 for a found point and 0 otherwise, and ``status`` is 0
    when every point is found and 1 when some feature is lost. ``depths`` is
    the median of the valid (finite, positive) depth pixels around each
    centroid, in metres, and ``depth_valid`` 1 where that depth exists; when
    ``depth_image_32f`` is not connected, or a point is not found, its depth is
    0 and ``depth_valid`` 0 (visibility is unaffected). No output is ever NaN.

    The centroid of a disk's image is not exactly the projection of its centre
    (perspective bias, see ``drake_vs.vision.disks``); it is a fraction of a
    pixel for small disks.

    One detection per context gives all outputs at once (packed in one vector and
    split); it depends on the two image inputs only.

    Args:
        camera: the intrinsics that map pixels to normalised coordinates; the
            images must be ``camera.width`` × ``camera.height``.
        colors: the disk colours, in point order (default red, green, blue,
            yellow).
        min_area_px: smallest accepted blob area, in pixels.
        max_aspect: largest accepted ratio of a blob's principal axes.
        depth_radius_px: radius of the pixel disk whose depths are sampled.
        pixel_offset: added to pixel indices to get the camera model's image
            coordinates. The default, ``RENDERED_PIXEL_OFFSET``, is right for
            images rendered by Drake's RenderEngineVtk (and RenderEngineGl,
            whose centroids agree with VTK's); use 0 for images whose
            pixel (i, j) is centred on the model's (i, j).
    """

    def __init__(self, *, camera: PinholeCamera, colors=DEFAULT_COLORS,
                 min_area_px: float = 12.0, max_aspect: float = 6.0,
                 depth_radius_px: float = 2.0,
                 pixel_offset: float = RENDERED_PIXEL_OFFSET):
        super().__init__()
        if not isinstance(camera, PinholeCamera):
            raise TypeError(f"FeatureDetector camera must be a PinholeCamera, got "
                            f"{type(camera).__name__}")
        colors = tuple(colors)
        if not colors or not all(isinstance(c, DiskColor) for c in colors):
            raise ValueError("FeatureDetector colors must be a non-empty sequence "
                             "of DiskColor")
        min_area_px = check_positive("FeatureDetector min_area_px", min_area_px)
        max_aspect = check_positive("FeatureDetector max_aspect", max_aspect)
        depth_radius_px = check_positive("FeatureDetector depth_radius_px",
                                         depth_radius_px)
        self._camera = camera
        self._colors = colors
        self.num_points = n = len(colors)
        layout = PackedLayout([("features", 2 * n), ("pixels", 2 * n), ("visibility", n),
                               ("depths", n), ("depth_valid", n), ("status", 1)])
        builder = DiagramBuilder()
        detection = builder.AddNamedSystem("detection", _Detection(
            camera, colors, min_area_px, max_aspect, depth_radius_px,
            float(pixel_offset), layout))
        for name in ("color_image", "depth_image_32f"):
            builder.ExportInput(detection.GetInputPort(name), name)
        export_split(builder, detection.GetOutputPort("detection"), layout)
        builder.BuildInto(self)

    @property
    def colors(self):
        return self._colors

    @property
    def camera(self):
        """The PinholeCamera that maps pixels to normalised coordinates."""
        return self._camera

    @staticmethod
    def AddToBuilder(builder, sensor, *, camera=None, name="detector", **kwargs):
        """Adds a FeatureDetector fed by ``sensor`` (an RgbdSensor in ``builder``):
        its ``color_image`` and ``depth_image_32f`` are connected.

        Args:
            builder: the DiagramBuilder holding ``sensor``.
            sensor: an ``RgbdSensor``.
            camera: the PinholeCamera the detector converts pixels with; by default
                the sensor's own color intrinsics. A deliberately different model
                (a miscalibration) must still have the sensor's image size.
            name: the detector's name in the diagram.
            kwargs: the other FeatureDetector arguments.

        Returns:
            The FeatureDetector.

        Raises:
            ValueError: if ``camera``'s image size is not the sensor's (at build
                time, rather than at the first frame).
        """
        intrinsics = sensor.default_color_render_camera().core().intrinsics()
        if camera is None:
            camera = PinholeCamera.FromCameraInfo(intrinsics)
        elif (camera.width, camera.height) != (intrinsics.width(), intrinsics.height()):
            raise ValueError(
                f"FeatureDetector: the camera model is {camera.width}×{camera.height}, "
                f"the sensor renders {intrinsics.width()}×{intrinsics.height()}")
        detector = builder.AddNamedSystem(name, FeatureDetector(camera=camera, **kwargs))
        builder.Connect(sensor.GetOutputPort("color_image"),
                        detector.GetInputPort("color_image"))
        builder.Connect(sensor.GetOutputPort("depth_image_32f"),
                        detector.GetInputPort("depth_image_32f"))
        return detector
