"""Tests of drake_vs.camera_model.PinholeCamera against Drake's CameraInfo and the
pinhole model."""

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.systems.sensors import CameraInfo

from drake_vs.camera_model import PinholeCamera

FOV_Y_DEG = 45.0


def _camera():
    return PinholeCamera.FromFovY(640, 480, FOV_Y_DEG)


def test_from_fov_y_matches_drake_camera_info():
    cam = _camera()
    info = CameraInfo(640, 480, np.radians(FOV_Y_DEG))
    assert (cam.width, cam.height) == (info.width(), info.height()) == (640, 480)
    npt.assert_allclose(cam.focal_x, info.focal_x(), rtol=1e-15)
    npt.assert_allclose(cam.focal_y, info.focal_y(), rtol=1e-15)
    npt.assert_allclose(cam.center_x, info.center_x(), rtol=1e-15)
    npt.assert_allclose(cam.center_y, info.center_y(), rtol=1e-15)
    # Closed form: the image's half height subtends half the field of view.
    npt.assert_allclose(cam.focal_y, 240.0 / np.tan(np.radians(FOV_Y_DEG / 2)), rtol=1e-14)
    npt.assert_allclose(cam.focal_x, cam.focal_y, rtol=1e-15)


def test_to_camera_info_round_trip():
    cam = PinholeCamera(320, 200, 300.0, 310.0, 161.0, 97.5)
    info = cam.ToCameraInfo()
    assert (info.width(), info.height()) == (320, 200)
    assert (info.focal_x(), info.focal_y()) == (300.0, 310.0)
    assert (info.center_x(), info.center_y()) == (161.0, 97.5)
    assert PinholeCamera.FromCameraInfo(info) == cam


def test_pixel_normalized_inverse_batched():
    cam = PinholeCamera(320, 200, 300.0, 310.0, 161.0, 97.5)
    rng = np.random.default_rng(0)
    uv = rng.uniform(-50.0, 400.0, size=(4, 5, 2))
    xy = cam.pixel_to_normalized(uv)
    assert xy.shape == (4, 5, 2)
    npt.assert_allclose(cam.normalized_to_pixel(xy), uv, atol=1e-12)
    xy2 = rng.normal(size=(7, 2))
    npt.assert_allclose(cam.pixel_to_normalized(cam.normalized_to_pixel(xy2)), xy2, atol=1e-14)


def test_known_points():
    cam = PinholeCamera(320, 200, 300.0, 310.0, 161.0, 97.5)
    npt.assert_array_equal(cam.pixel_to_normalized([161.0, 97.5]), [0.0, 0.0])
    npt.assert_array_equal(cam.normalized_to_pixel([0.0, 0.0]), [161.0, 97.5])
    # A 3-D point p_C projected with K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]].
    p_C = np.array([0.2, -0.1, 2.0])
    K = np.array([[300.0, 0.0, 161.0], [0.0, 310.0, 97.5], [0.0, 0.0, 1.0]])
    h = K @ p_C
    uv = h[:2] / h[2]
    npt.assert_allclose(cam.pixel_to_normalized(uv), p_C[:2] / p_C[2], atol=1e-15)
    # +x right, +y down: a pixel right of and below the centre has x > 0, y > 0.
    assert np.all(cam.pixel_to_normalized([200.0, 150.0]) > 0)


def test_contains_normalized_clear_cases():
    cam = _camera()
    t = np.tan(np.radians(FOV_Y_DEG / 2))
    t_x = t * 640 / 480
    inside = np.array([[0.0, 0.0], [0.9 * t_x, 0.9 * t], [-0.9 * t_x, -0.9 * t],
                       [0.9 * t_x, -0.9 * t]])
    outside = np.array([[1.1 * t_x, 0.0], [0.0, -1.1 * t], [-1.1 * t_x, 1.1 * t],
                        [5.0, 5.0]])
    npt.assert_array_equal(cam.contains_normalized(inside), [True] * 4)
    npt.assert_array_equal(cam.contains_normalized(outside), [False] * 4)
    assert cam.contains_normalized(np.zeros((2, 3, 2))).shape == (2, 3)


def test_contains_normalized_at_the_borders():
    # Drake puts the *centre* of pixel (0, 0) at (u, v) = (0, 0) (CameraInfo docs,
    # "image frame"), which is why CameraInfo(w, h, fov_y) has c = (w/2 − 0.5,
    # h/2 − 0.5): the image covers u ∈ [−0.5, w − 0.5], v ∈ [−0.5, h − 0.5], i.e.
    # exactly ±tan(fov_y/2) vertically. A test of [0, w] × [0, h] is half a pixel
    # off and fails here.
    cam = _camera()
    t = np.tan(np.radians(FOV_Y_DEG / 2))  # The top/bottom border, in y.
    t_x = t * 640 / 480  # The left/right border, in x (square pixels).
    eps = 1e-3  # 0.24 pixel: well inside the half-pixel discrepancy.
    just_inside = np.array([
        [0.0, -(1 - eps) * t], [0.0, (1 - eps) * t],
        [-(1 - eps) * t_x, 0.0], [(1 - eps) * t_x, 0.0],
    ])
    just_outside = np.array([
        [0.0, -(1 + eps) * t], [0.0, (1 + eps) * t],
        [-(1 + eps) * t_x, 0.0], [(1 + eps) * t_x, 0.0],
    ])
    npt.assert_array_equal(cam.contains_normalized(just_inside), [True] * 4)
    npt.assert_array_equal(cam.contains_normalized(just_outside), [False] * 4)


@pytest.mark.parametrize("kwargs", [
    dict(width=0), dict(height=-3), dict(focal_x=-1.0), dict(focal_y=0.0),
    dict(focal_x=np.nan), dict(focal_y=np.inf), dict(center_x=np.nan), dict(center_y=np.inf),
    dict(width=640.5), dict(height=True), dict(focal_x="500"), dict(center_x=None),
])
def test_invalid_parameters(kwargs):
    params = dict(width=640, height=480, focal_x=500.0, focal_y=500.0,
                  center_x=319.5, center_y=239.5)
    params.update(kwargs)
    with pytest.raises(ValueError):
        PinholeCamera(**params)


@pytest.mark.parametrize("fov", [0.0, 180.0, -10.0, 200.0])
def test_invalid_fov(fov):
    with pytest.raises(ValueError):
        PinholeCamera.FromFovY(640, 480, fov)


def test_invalid_size_from_fov():
    # A zero width must be our ValueError, not Drake's RuntimeError from CameraInfo.
    with pytest.raises(ValueError):
        PinholeCamera.FromFovY(0, 480, 45.0)
