"""Lens distortion (layer 2): OpenCV's model on points and on images, with the
project's half-pixel convention checked on a synthetic image of dots."""

import cv2
import numpy as np
import pytest

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET, PinholeCamera
from drake_vs.vision.distortion import (
    LensDistortion,
    distort_image,
    distort_points,
    undistort_points,
)

# A barrel lens (k1 = −0.2) with the k2 that keeps it invertible over a 60°
# field of view (k1 alone folds over before the corners there), and a little
# decentering.
BARREL = LensDistortion(k1=-0.2, k2=0.05, p1=1e-3, p2=-5e-4, k3=0.0)
PINCUSHION = LensDistortion(k1=0.15, k2=-0.02, p1=-8e-4, p2=6e-4, k3=0.01)


def _camera(width=320, height=240, fov_y_deg=60.0):
    return PinholeCamera.FromFovY(width, height, fov_y_deg)


def _image_grid(camera, step=8.0):
    u = np.arange(-0.5, camera.width + 0.5 + 1e-9, step)
    v = np.arange(-0.5, camera.height + 0.5 + 1e-9, step)
    return np.stack(np.meshgrid(u, v), axis=-1).reshape(-1, 2)


@pytest.mark.parametrize("distortion", [BARREL, PINCUSHION])
def test_undistort_inverts_distort_over_the_image(distortion):
    camera = _camera()
    distortion.Validate(camera=camera)
    ideal = _image_grid(camera)
    distorted = distort_points(ideal, camera, distortion)
    np.testing.assert_allclose(undistort_points(distorted, camera, distortion), ideal,
                               rtol=0, atol=1e-6)
    # The other way round: every pixel of the distorted image has its ideal point.
    back = distort_points(undistort_points(ideal, camera, distortion), camera, distortion)
    np.testing.assert_allclose(back, ideal, rtol=0, atol=1e-6)
    # And the distortion is really there (≫ the tolerance) at the corners.
    assert np.abs(distorted - ideal).max() > 5.0


@pytest.mark.parametrize("distortion", [BARREL, PINCUSHION])
def test_distort_points_matches_opencv_project_points(distortion):
    camera = _camera(640, 480, 50.0)
    ideal = _image_grid(camera, step=20.0)
    xy = camera.pixel_to_normalized(ideal)
    K = np.array([[camera.focal_x, 0, camera.center_x],
                  [0, camera.focal_y, camera.center_y], [0, 0, 1.0]])
    points = np.column_stack([xy, np.ones(len(xy))]) * 0.7  # Any depth.
    expected, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), K,
                                    distortion.coefficients())
    np.testing.assert_allclose(distort_points(ideal, camera, distortion),
                               expected.reshape(-1, 2), rtol=0, atol=1e-9)


def test_no_distortion_is_the_identity():
    camera = _camera()
    ideal = _image_grid(camera)
    none = LensDistortion()
    assert none.is_identity() and not BARREL.is_identity()
    np.testing.assert_allclose(distort_points(ideal, camera, none), ideal, atol=1e-12)
    np.testing.assert_allclose(undistort_points(ideal, camera, none), ideal, atol=1e-12)


def _dot_image(camera, centers_uv, sigma=1.2):
    """Gaussian dots at ideal model coordinates; pixel index (i, j) is the model's
    (i + RENDERED_PIXEL_OFFSET, j + RENDERED_PIXEL_OFFSET), as Drake renders."""
    j, i = np.mgrid[0:camera.height, 0:camera.width].astype(float)
    u = i + RENDERED_PIXEL_OFFSET
    v = j + RENDERED_PIXEL_OFFSET
    image = np.zeros((camera.height, camera.width))
    for cu, cv in centers_uv:
        image += np.exp(-((u - cu) ** 2 + (v - cv) ** 2) / (2 * sigma ** 2))
    return np.clip(image * 250.0, 0, 255).astype(np.uint8)


def _centroids(image, guesses_uv, radius=6):
    """Intensity-weighted centroid of each dot, in model coordinates."""
    found = []
    height, width = image.shape
    j, i = np.mgrid[0:height, 0:width]
    for gu, gv in guesses_uv:
        ci, cj = gu - RENDERED_PIXEL_OFFSET, gv - RENDERED_PIXEL_OFFSET
        window = (np.abs(i - ci) <= radius) & (np.abs(j - cj) <= radius)
        w = image.astype(float) * window
        found.append([(w * i).sum() / w.sum() + RENDERED_PIXEL_OFFSET,
                      (w * j).sum() / w.sum() + RENDERED_PIXEL_OFFSET])
    return np.array(found)


@pytest.mark.parametrize("distortion", [BARREL, PINCUSHION])
def test_distorted_dots_land_where_distort_points_puts_them(distortion):
    camera = _camera()
    # Dots on a grid that reaches within ~12 px of the borders after distortion,
    # where the distortion is largest.
    u = np.linspace(24.0, camera.width - 24.0, 9)
    v = np.linspace(20.0, camera.height - 20.0, 7)
    ideal = np.stack(np.meshgrid(u, v), axis=-1).reshape(-1, 2)
    expected = distort_points(ideal, camera, distortion)
    inside = np.all((expected > 10) & (expected < [camera.width - 10,
                                                   camera.height - 10]), axis=1)
    ideal, expected = ideal[inside], expected[inside]
    assert len(ideal) >= 40
    # The undistorted image's dots are where they were drawn (the estimator).
    np.testing.assert_allclose(_centroids(_dot_image(camera, ideal), ideal), ideal,
                               rtol=0, atol=0.02)
    image = distort_image(_dot_image(camera, ideal), camera, distortion)
    error = np.linalg.norm(_centroids(image, expected) - expected, axis=1)
    assert error.max() < 0.1, error.max()
    # The bound tells the convention apart: maps built as if pixel (i, j) were
    # centred on the model's (i, j) put the dots this far off at the corners.
    shifted = distort_points(ideal + RENDERED_PIXEL_OFFSET, camera, distortion) \
        - RENDERED_PIXEL_OFFSET
    assert np.linalg.norm(shifted - expected, axis=1).max() > 0.1


def test_distort_image_keeps_channels_and_type():
    camera = _camera(64, 48)
    rgba = np.full((48, 64, 4), 200, np.uint8)
    out = distort_image(rgba, camera, BARREL)
    assert out.shape == rgba.shape and out.dtype == np.uint8
    assert out[24, 32].tolist() == [200, 200, 200, 200]  # The centre is unmoved.
    with pytest.raises(ValueError, match="image: is 32×48"):
        distort_image(rgba[:, :32], camera, BARREL)


@pytest.mark.parametrize("fields, match", [
    (dict(k1=np.nan), r"lens_distortion\.k1: must be a finite number"),
    (dict(k1="0.1"), r"lens_distortion\.k1: must be a finite number"),
    (dict(k2=1.5), r"lens_distortion\.k2: must be ≥ -1 and ≤ 1"),
    (dict(k3=-np.inf), r"lens_distortion\.k3: must be a finite number"),
    (dict(p1=0.2), r"lens_distortion\.p1: must be ≥ -0.1 and ≤ 0.1"),
    (dict(p2=np.nan), r"lens_distortion\.p2: must be a finite number"),
    # k1 = −0.2 alone folds over inside a 60° image (radius max at r = 1.29,
    # where it is 0.86 < the corners' 0.97).
    (dict(k1=-0.2), r"lens_distortion\.k1: .*stops increasing at r = 1\.29"),
    (dict(k1=-0.5, k2=-0.5), r"lens_distortion\.k1: .*not invertible"),
])
def test_bad_coefficients_are_refused_by_name(fields, match):
    with pytest.raises(ValueError, match=match) as error:
        LensDistortion(**fields).Validate(camera=_camera())
    assert "\n" not in str(error.value)


def test_folding_coefficients_pass_on_a_narrower_image():
    # The same k1 = −0.2 is invertible over a 45° image (radius 0.70).
    LensDistortion(k1=-0.2).Validate(camera=_camera(fov_y_deg=45.0))
