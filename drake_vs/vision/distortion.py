"""Lens distortion: OpenCV's radial-tangential (Brown–Conrady) model (layer 2).

Drake renders an ideal pinhole image. A real lens moves the normalised point
(x, y) = (X/Z, Y/Z) of 34.7 to

    x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2 x²)
    y_d = y (1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2 y²) + 2 p2 x y,   r² = x² + y²,

OpenCV's model with the coefficients in its order (k1, k2, p1, p2, k3). Points
here are in the camera model's pixel coordinates (``PinholeCamera``: the
detector's ``pixels``); an image's pixel index (i, j) is the model's
(i + pixel_offset, j + pixel_offset), ``RENDERED_PIXEL_OFFSET`` for Drake's
renderers, while OpenCV's maps and ``cv2.remap`` put pixel (i, j)'s centre at
(i, j); the offset is applied once, in ``distortion_maps``.
"""

import dataclasses

import cv2
import numpy as np

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET, PinholeCamera
from drake_vs.checks import check_range

__all__ = [
    "LensDistortion",
    "distort_image",
    "distort_points",
    "distortion_maps",
    "remap_image",
    "undistort_points",
]

# Radial coefficients beyond 1 move a point at r = 1 (a 90° field of view's
# edge) by more than its own radius: a fisheye, which this polynomial does not
# fit (cv2.fisheye's model does). Real decentering (tangential) coefficients are
# ~1e-3; 0.1 already shifts a point at r = 1 by 0.3 of its radius.
MAX_RADIAL = 1.0
MAX_TANGENTIAL = 0.1

# Iterate the inverse until its step is below 1e-10 px (or 100 iterations):
# OpenCV's default, 5 fixed iterations, leaves ~5e-3 px at the corners of a
# 320×240 image with k1 = −0.2 (measured).
_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-10)


@dataclasses.dataclass
class LensDistortion:
    """OpenCV's radial (k1, k2, k3) and tangential (p1, p2) coefficients.

    A scenario field (loaded with ``yaml_load_typed``); all zero is no
    distortion. ``Validate`` checks each coefficient and, given the camera, that
    the model is invertible over its image.
    """

    k1: float = 0.0
    k2: float = 0.0
    p1: float = 0.0
    p2: float = 0.0
    k3: float = 0.0

    def Validate(self, name="lens_distortion", camera=None):
        """Raises a one-line ValueError naming the bad field (``name``.k1, …).

        With ``camera`` (a PinholeCamera) it also refuses coefficients whose
        distorted radius r (1 + k1 r² + k2 r⁴ + k3 r⁶) stops increasing before
        it covers the image: there two ideal points share a distorted one, and
        neither the image map nor ``undistort_points`` has a unique answer.
        """
        for field in ("k1", "k2", "k3"):
            check_range(f"{name}.{field}", getattr(self, field),
                        at_least=-MAX_RADIAL, at_most=MAX_RADIAL,
                        why="a larger one is a fisheye")
        for field in ("p1", "p2"):
            check_range(f"{name}.{field}", getattr(self, field),
                        at_least=-MAX_TANGENTIAL, at_most=MAX_TANGENTIAL)
        if camera is None:
            return
        if not isinstance(camera, PinholeCamera):
            raise TypeError(f"{name}: camera must be a PinholeCamera, got "
                            f"{type(camera).__name__}")
        # The image's largest normalised radius, a pixel beyond its border. Both
        # the ideal points there (distort_points) and the ideal preimages of
        # the distorted image's corners (barrel: beyond it) must lie where the
        # radius still increases.
        u = np.array([-1.0, camera.width + 1.0])
        v = np.array([-1.0, camera.height + 1.0])
        corners = camera.pixel_to_normalized(np.stack(np.meshgrid(u, v), -1))
        r_image = float(np.linalg.norm(corners, axis=-1).max())
        r = np.linspace(0.0, 4.0 * r_image, 8001)
        r2 = r * r
        slope = (1.0 + 3.0 * self.k1 * r2 + 5.0 * self.k2 * r2 ** 2
                 + 7.0 * self.k3 * r2 ** 3)
        r_distorted = r * (1.0 + self.k1 * r2 + self.k2 * r2 ** 2
                           + self.k3 * r2 ** 3)
        needed = (r <= r_image) | (np.maximum.accumulate(r_distorted) <= r_image)
        bad = np.flatnonzero(needed & (slope <= 0.0))
        if bad.size or needed[-1]:
            at = r[bad[0]] if bad.size else r[-1]
            raise ValueError(
                f"{name}.k1: with k2 = {self.k2:g}, k3 = {self.k3:g} the distorted "
                f"radius stops increasing at r = {at:.3g}, inside the image "
                f"(normalised radius {r_image:.3g}); the model is not invertible")

    def coefficients(self):
        """(k1, k2, p1, p2, k3), OpenCV's distCoeffs."""
        return np.array([self.k1, self.k2, self.p1, self.p2, self.k3], dtype=float)

    def is_identity(self):
        return not np.any(self.coefficients())


def _intrinsic_matrix(camera):
    return np.array([[camera.focal_x, 0.0, camera.center_x],
                     [0.0, camera.focal_y, camera.center_y],
                     [0.0, 0.0, 1.0]])


def distort_points(pixels, camera, distortion):
    """Ideal pixels (..., 2) → where the lens puts them (..., 2), both in the
    camera model's coordinates (the model in this module's docstring)."""
    xy = camera.pixel_to_normalized(pixels)
    x, y = xy[..., 0], xy[..., 1]
    k1, k2, p1, p2, k3 = distortion.coefficients()
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    x_d = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
    y_d = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
    return camera.normalized_to_pixel(np.stack([x_d, y_d], axis=-1))


def undistort_points(pixels, camera, distortion):
    """Distorted pixels (..., 2) → the ideal pixels the lens put there (..., 2),
    by ``cv2.undistortPoints`` with P = K, iterated to convergence."""
    pixels = np.asarray(pixels, dtype=float)
    if pixels.size == 0:
        return pixels.copy()
    K = _intrinsic_matrix(camera)
    ideal = cv2.undistortPoints(pixels.reshape(-1, 1, 2), K,
                                distortion.coefficients(), P=K,
                                criteria=_UNDISTORT_CRITERIA)
    return ideal.reshape(pixels.shape)


def distortion_maps(camera, distortion, pixel_offset=RENDERED_PIXEL_OFFSET):
    """The ``cv2.remap`` maps of the distorted image: for its pixel index
    (i, j), the ideal image's (fractional) pixel index that the lens shows there.

    ``cv2.initUndistortRectifyMap`` gives the opposite map (ideal → distorted,
    for undistorting), and ``cv2.initInverseRectificationMap``, this one, stops
    at 5 iterations; so each pixel is undistorted here to convergence.

    Returns:
        (map_x, map_y), float32 arrays of ``camera.height`` × ``camera.width``.
    """
    j, i = np.mgrid[0:camera.height, 0:camera.width].astype(float)
    index = np.stack([i, j], axis=-1)
    ideal = undistort_points(index + pixel_offset, camera, distortion) - pixel_offset
    return (np.ascontiguousarray(ideal[..., 0], dtype=np.float32),
            np.ascontiguousarray(ideal[..., 1], dtype=np.float32))


def remap_image(image, maps, *, nearest=False, border_value=0):
    """``image`` (H × W or H × W × C, C ≤ 4) resampled at ``maps``: bilinear,
    or nearest-neighbour (for depth, where a blend of two surfaces is neither);
    pixels whose ideal point lies outside the image get ``border_value``."""
    image = np.asarray(image)
    if image.shape[:2] != maps[0].shape:
        raise ValueError(f"image: is {image.shape[1]}×{image.shape[0]}, the maps "
                         f"{maps[0].shape[1]}×{maps[0].shape[0]}")
    squeeze = image.ndim == 3 and image.shape[2] == 1
    source = image[..., 0] if squeeze else image
    channels = 1 if source.ndim == 2 else source.shape[2]
    out = cv2.remap(np.ascontiguousarray(source), maps[0], maps[1],
                    cv2.INTER_NEAREST if nearest else cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_CONSTANT,
                    borderValue=(border_value,) * channels
                    if np.isscalar(border_value) else tuple(border_value))
    return out[..., None] if squeeze else out


def distort_image(image, camera, distortion, pixel_offset=RENDERED_PIXEL_OFFSET,
                  border_value=0):
    """The image a lens with ``distortion`` gives of the ideal pinhole ``image``
    (H × W × C, bilinear; ``border_value`` outside the ideal image). Builds the
    maps each call: a system keeps ``distortion_maps`` and calls
    ``remap_image``."""
    return remap_image(image, distortion_maps(camera, distortion, pixel_offset),
                       border_value=border_value)
