"""Fiducial marker detector: RGB(-D) images → the markers' corners as image-point
features (layer 3), the outputs of FeatureDetector."""

import numpy as np
from pydrake.systems.framework import Diagram

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET, PinholeCamera
from drake_vs.checks import check_positive
from drake_vs.systems.point_detection import (
    PointDetection,
    add_point_detector,
    build_point_detector,
    check_detector_camera,
)
from drake_vs.vision import fiducials as _fiducials
from drake_vs.vision.fiducials import check_marker_id, marker_cells


class FiducialDetector(Diagram):
    """Detects fiducial markers by identity and outputs their corners as point
    features, with FeatureDetector's outputs.

    .. pydrake_system::

        name: FiducialDetector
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

    Points 4k … 4k + 3 are the corners of marker ``ids[k]`` (top-left,
    top-right, bottom-right, bottom-left as printed, the order of
    ``drake_vs.estimation.square_marker_corners``), so the points keep their
    order wherever the markers are. ``features`` is s = (x_1, y_1, …) in
    normalised coordinates, ``pixels`` the same corners in the camera model's
    image coordinates (pixel indices + ``pixel_offset``); both 0 for the
    corners of a marker not found. ``visibility`` is 1 for a found corner,
    ``status`` 0 when every marker is found and 1 otherwise. ``depths`` is the
    median of the valid depth pixels around each corner, ``depth_valid`` 1 where
    that exists. No output is ever NaN.

    Args:
        camera: the intrinsics that map pixels to normalised coordinates; the
            images must be ``camera.width`` × ``camera.height``.
        dictionary: one of ``drake_vs.vision.fiducials.FIDUCIAL_DICTIONARIES``.
        ids: the marker ids, in point order (at least one, no repeats).
        depth_radius_px: radius of the pixel disk whose depths are sampled.
        pixel_offset: added to OpenCV's pixel indices to get the camera model's
            coordinates; ``RENDERED_PIXEL_OFFSET`` for Drake's renderings, 0 for
            images whose pixel (i, j) is centred on the model's (i, j).
    """

    def __init__(self, *, camera: PinholeCamera, dictionary="apriltag_36h11",
                 ids=(0,), depth_radius_px: float = 2.0,
                 pixel_offset: float = RENDERED_PIXEL_OFFSET):
        super().__init__()
        check_detector_camera("FiducialDetector", camera)
        marker_cells(dictionary)  # Raises ValueError naming an unknown dictionary.
        ids = tuple(check_marker_id(dictionary, i) for i in ids)
        if not ids or len(set(ids)) != len(ids):
            raise ValueError(f"FiducialDetector ids: must be distinct and at least "
                             f"one, got {ids}")
        depth_radius_px = check_positive("FiducialDetector depth_radius_px",
                                         depth_radius_px)
        self._camera = camera
        self._ids = ids
        self.num_points = 4 * len(ids)

        def detect(rgb):
            # OpenCV's corner pixel indices, four a marker.
            found = _fiducials.detect_markers(rgb, dictionary, ids)
            return found.corners.reshape(-1, 2), np.repeat(found.found, 4)

        build_point_detector(self, PointDetection(
            name="FiducialDetector", camera=camera, detect=detect,
            num_points=self.num_points, depth_radius_px=depth_radius_px,
            pixel_offset=pixel_offset))

    @property
    def ids(self):
        return self._ids

    @property
    def camera(self):
        """The PinholeCamera that maps pixels to normalised coordinates."""
        return self._camera

    @staticmethod
    def AddToBuilder(builder, sensor, *, camera=None, name="fiducial_detector",
                     **kwargs):
        """Adds a FiducialDetector fed by ``sensor`` (an RgbdSensor in
        ``builder``), its two images connected; ``camera`` defaults to the
        sensor's color intrinsics. Returns the FiducialDetector.

        Raises:
            ValueError: if ``camera``'s image size is not the sensor's.
        """
        return add_point_detector(
            builder, sensor, lambda camera: FiducialDetector(camera=camera, **kwargs),
            camera=camera, name=name, label="FiducialDetector")
