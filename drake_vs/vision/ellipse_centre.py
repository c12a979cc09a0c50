"""The projected centres of detected disks, free of the centroid's perspective
bias (34.2.7; layer 2, numpy + OpenCV only).

``detect_disks`` measures the centroid of each disk's image, an ellipse whose
centre is not the projection of the disk's centre (the nearer half covers more
image). With the blobs' second moments (``detect_disks(..., second_moments=True)``)
each blob is an ellipse s = (x_g, y_g, n20, n11, n02), and given the normal of the
disks' plane in the camera frame (from the pose, or the (A, B, C) of the plane
through the other disks) the centre's projection is the pole of the plane's
vanishing line (``drake_vs.features.ellipse.circle_centre_projection``).
"""

import numpy as np

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET
from drake_vs.checks import check_shape
from drake_vs.features.ellipse import (
    circle_centre_projection,
    ellipse_features_from_pixel_moments,
)

__all__ = ["disk_ellipse_features", "corrected_disk_centres"]


def _second_moments(detections):
    if detections.second_moments is None:
        raise ValueError("detections: no second moments; detect with "
                         "detect_disks(..., second_moments=True)")
    return detections.second_moments


def disk_ellipse_features(detections, camera, pixel_offset=RENDERED_PIXEL_OFFSET):
    """(N, 5) ellipse features s of the detected disks (0 where not found), their
    pixels (u, v) + ``pixel_offset`` mapped through the ``PinholeCamera``."""
    mu = _second_moments(detections)
    s = np.zeros((len(detections), 5))
    for k in np.flatnonzero(detections.found):
        s[k] = ellipse_features_from_pixel_moments(
            detections.uv[k] + pixel_offset, mu[k], camera)
    return s


def corrected_disk_centres(detections, camera, normal_C,
                           pixel_offset=RENDERED_PIXEL_OFFSET):
    """(N, 2) pixel positions, in the detector's convention (those of
    ``detections.uv``), of the projected centres of the found disks (0 where not
    found), from their ellipses and the normal of their plane in C (3,) or one
    normal a disk (N, 3), any scale (the plane's (A, B, C) will do).

    Raises:
        ValueError: no second moments, a bad normal, or a blob that is no ellipse.
    """
    s = disk_ellipse_features(detections, camera, pixel_offset)
    n = len(detections)
    normals = np.asarray(normal_C, dtype=float)
    normals = check_shape("normal_C", np.broadcast_to(normals, (n, 3)) if
                          normals.shape in ((3,), (n, 3)) else normals, (n, 3))
    uv = np.zeros((n, 2))
    for k in np.flatnonzero(detections.found):
        xy = circle_centre_projection(s[k], normals[k])
        uv[k] = camera.normalized_to_pixel(xy) - pixel_offset
    return uv
