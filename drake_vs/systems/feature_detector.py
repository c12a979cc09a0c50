"""Coloured-disk feature detector: RGB(-D) images → image-point features (layer 3)."""

from pydrake.systems.framework import Diagram

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET, PinholeCamera
from drake_vs.checks import check_positive
from drake_vs.systems.point_detection import (
    PointDetection,
    add_point_detector,
    build_point_detector,
    check_detector_camera,
    check_detector_distortion,
)
from drake_vs.vision import disks as _disks
from drake_vs.vision.disks import DEFAULT_COLORS, DiskColor
from drake_vs.vision.distortion import LensDistortion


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
        distortion: the lens's calibrated LensDistortion, or None (an ideal
            pinhole image). Given, each centroid is undistorted before it is
            normalised, and ``pixels`` are the ideal (undistorted) pixels.
    """

    def __init__(self, *, camera: PinholeCamera, colors=DEFAULT_COLORS,
                 min_area_px: float = 12.0, max_aspect: float = 6.0,
                 depth_radius_px: float = 2.0,
                 pixel_offset: float = RENDERED_PIXEL_OFFSET,
                 distortion: LensDistortion | None = None):
        super().__init__()
        check_detector_camera("FeatureDetector", camera)
        colors = tuple(colors)
        if not colors or not all(isinstance(c, DiskColor) for c in colors):
            raise ValueError("FeatureDetector colors must be a non-empty sequence "
                             "of DiskColor")
        min_area_px = check_positive("FeatureDetector min_area_px", min_area_px)
        max_aspect = check_positive("FeatureDetector max_aspect", max_aspect)
        depth_radius_px = check_positive("FeatureDetector depth_radius_px",
                                         depth_radius_px)
        check_detector_distortion("FeatureDetector", distortion, camera)
        self._camera = camera
        self._colors = colors
        self.num_points = len(colors)

        def detect(rgb):
            # Looked up at call time (module attribute) so tests can count calls.
            found = _disks.detect_disks(rgb, colors, min_area_px=min_area_px,
                                        max_aspect=max_aspect)
            return found.uv, found.found

        build_point_detector(self, PointDetection(
            name="FeatureDetector", camera=camera, detect=detect,
            num_points=self.num_points, depth_radius_px=depth_radius_px,
            pixel_offset=pixel_offset, distortion=distortion))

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
        return add_point_detector(
            builder, sensor, lambda camera: FeatureDetector(camera=camera, **kwargs),
            camera=camera, name=name, label="FeatureDetector")
