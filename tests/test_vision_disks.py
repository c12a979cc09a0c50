"""Coloured-disk detection against synthetic images with known ground truth.

Images are drawn at 8× resolution with sub-pixel vertex coordinates (OpenCV
``shift`` bits) and reduced with INTER_AREA, which gives exact area-coverage
anti-aliasing. With pixel centres at integer coordinates in both images, a
point at u in the small image is at 8u + 3.5 in the large one.
"""

import cv2
import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.camera_model import PinholeCamera
from drake_vs.vision.disks import (
    BLUE, DEFAULT_COLORS, GREEN, RED, YELLOW, DiskColor, depth_at, detect_disks)

SCALE = 8
SHIFT = 4

#: Bright RGB of the four disks (hue: red 0, green ~62, blue ~118, yellow ~28).
DISK_RGB = {
    "red": (220, 30, 30),
    "green": (30, 200, 40),
    "blue": (30, 40, 220),
    "yellow": (230, 210, 30),
}


def shaded(rgb, value=90):
    """The same hue and saturation at a lower HSV value (an obliquely lit disk)."""
    rgb = np.asarray(rgb, float)
    return tuple(int(round(c)) for c in rgb * value / rgb.max())


def _to_fixed(uv):
    """Small-image (u, v) → fixed-point coordinates of the 8× image."""
    return np.rint((SCALE * np.asarray(uv, float) + (SCALE - 1) / 2) * 2 ** SHIFT
                   ).astype(np.int32)


def render(width, height, *, circles=(), polygons=(), background=128,
           noise=3.0, rng=None):
    """A synthetic RGB image with exactly known shapes.

    Args:
        circles: (u, v, radius_px, rgb) tuples.
        polygons: (uv (M, 2) array, rgb) tuples, filled.
        background: grey level of the background.
        noise: standard deviation of the added Gaussian noise (grey levels).
    """
    big = np.full((height * SCALE, width * SCALE, 3), background, np.uint8)
    for u, v, r, rgb in circles:
        centre = tuple(int(x) for x in _to_fixed((u, v)))
        cv2.circle(big, centre, int(round(SCALE * r * 2 ** SHIFT)),
                   tuple(int(c) for c in rgb), -1, cv2.LINE_8, SHIFT)
    for uv, rgb in polygons:
        cv2.fillPoly(big, [_to_fixed(uv).reshape(-1, 1, 2)],
                     tuple(int(c) for c in rgb), cv2.LINE_8, SHIFT)
    small = cv2.resize(big, (width, height), interpolation=cv2.INTER_AREA)
    if noise:
        rng = np.random.default_rng(0) if rng is None else rng
        small = np.clip(np.rint(small + rng.normal(0.0, noise, small.shape)),
                        0, 255).astype(np.uint8)
    return small


def four_disk_image(width, height, centres, radius, *, value=None, rng=None,
                    skip=()):
    """The four default colours at the given centres (in colour order)."""
    circles = []
    for (name, (u, v)) in zip(DISK_RGB, centres):
        if name in skip:
            continue
        rgb = DISK_RGB[name] if value is None else shaded(DISK_RGB[name], value)
        circles.append((u, v, radius, rgb))
    return render(width, height, circles=circles, rng=rng)


def test_default_colors_order():
    assert [c.name for c in DEFAULT_COLORS] == ["red", "green", "blue", "yellow"]
    assert len(RED.hsv_ranges) == 2
    with pytest.raises(ValueError):
        DiskColor("bad", (((10, 0, 0), (5, 255, 255)),))


def test_circle_centroids_are_subpixel_accurate():
    rng = np.random.default_rng(1)
    errors = []
    for trial in range(32):
        radius = rng.uniform(6.0, 30.0)
        grid = np.array([[80, 60], [240, 60], [80, 180], [240, 180]], float)
        centres = grid + rng.uniform(-8.0, 8.0, grid.shape)
        value = 90 if trial % 2 else None          # shaded variants
        image = four_disk_image(320, 240, centres, radius, value=value, rng=rng)
        det = detect_disks(image)
        assert det.found.all(), (trial, radius, det.found)
        errors.extend(np.linalg.norm(det.uv - centres, axis=1))
        npt.assert_allclose(det.area, np.pi * radius ** 2, rtol=0.05)
    errors = np.asarray(errors)
    print(f"\ncentroid error over {errors.size} disks, r = 6–30 px: "
          f"median {np.median(errors):.4f} px, max {errors.max():.4f} px")
    assert np.median(errors) < 0.05
    assert errors.max() < 0.1


def test_rgba_input_and_binary_mode():
    centres = [(60.3, 50.7), (150.5, 50.1), (60.9, 120.2), (150.1, 120.6)]
    rgb = four_disk_image(220, 170, centres, 12.0)
    rgba = np.dstack([rgb, np.full(rgb.shape[:2], 255, np.uint8)])
    soft = detect_disks(rgba)
    npt.assert_allclose(soft.uv, centres, atol=0.1)
    binary = detect_disks(rgb, soft=False)        # plain moments: coarser
    npt.assert_allclose(binary.uv, centres, atol=0.3)


def test_missing_colour_is_not_found():
    centres = [(60, 50), (150, 50), (60, 120), (150, 120)]
    image = four_disk_image(220, 170, centres, 10.0, skip=("blue",))
    det = detect_disks(image)
    npt.assert_array_equal(det.found, [True, True, False, True])
    npt.assert_array_equal(det.uv[2], [0.0, 0.0])
    assert det.area[2] == 0.0 and not det.all_found
    # A speck below min_area_px does not count either.
    image = render(220, 170, circles=[(100, 80, 1.5, DISK_RGB["blue"])])
    assert not detect_disks(image, [BLUE], min_area_px=12).found[0]


def test_blob_cut_by_border_is_not_found():
    for u, v in [(4.0, 80.0), (215.0, 80.0), (100.0, 3.0), (100.0, 167.0)]:
        image = render(220, 170, circles=[(u, v, 10.0, DISK_RGB["green"])])
        assert not detect_disks(image, [GREEN]).found[0], (u, v)
    # Two pixels of background between disk and border: found, unbiased.
    image = render(220, 170, circles=[(12.3, 80.4, 10.0, DISK_RGB["green"])])
    det = detect_disks(image, [GREEN])
    assert det.found[0]
    npt.assert_allclose(det.uv[0], [12.3, 80.4], atol=0.1)


def test_red_near_hue_0_and_180():
    for hue in (2, 177):                         # OpenCV hue, in [0, 180)
        hsv = np.array([[[hue, 220, 200]]], np.uint8)
        rgb = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0]
        image = render(160, 120, circles=[(80.4, 60.6, 9.0, rgb)])
        det = detect_disks(image, [RED, YELLOW])
        npt.assert_array_equal(det.found, [True, False])
        npt.assert_allclose(det.uv[0], [80.4, 60.6], atol=0.1)


def test_two_blobs_of_one_colour_gives_the_larger():
    image = render(220, 170, circles=[(50.2, 60.1, 6.0, DISK_RGB["yellow"]),
                                      (150.7, 100.3, 14.0, DISK_RGB["yellow"])])
    det = detect_disks(image, [YELLOW])
    assert det.found[0]
    npt.assert_allclose(det.uv[0], [150.7, 100.3], atol=0.1)


def test_elongated_blob_is_rejected():
    bar = np.array([[20, 20], [200, 20], [200, 26], [20, 26]], float)
    image = render(220, 170, polygons=[(bar, DISK_RGB["blue"])],
                   circles=[(110.6, 110.2, 8.0, DISK_RGB["blue"])])
    det = detect_disks(image, [BLUE], max_aspect=6.0)
    npt.assert_allclose(det.uv[0], [110.6, 110.2], atol=0.1)


def test_bad_image_raises():
    with pytest.raises(ValueError):
        detect_disks(np.zeros((10, 10), np.uint8))
    with pytest.raises(ValueError):
        detect_disks(np.zeros((10, 10, 3), np.float32))


def test_depth_at_ignores_invalid_pixels():
    depth = np.full((40, 50, 1), 0.8, np.float32)
    depth[20, 19:22] = 0.0                        # too close
    depth[19:22, 20] = np.inf                     # too far
    depth[21, 21] = np.nan
    depth[19, 19] = 0.9
    z, ok = depth_at(depth, (20.2, 19.9), radius_px=2.0)
    assert ok and z == pytest.approx(0.8)
    # All invalid → (0, False), never NaN.
    depth[15:26, 15:26] = 0.0
    depth[18:23, 18:23] = np.inf
    z, ok = depth_at(depth[..., 0], (20.0, 20.0), radius_px=3.0)
    assert (z, ok) == (0.0, False)
    # Outside the image or a non-finite position.
    assert depth_at(depth, (-10.0, 5.0), 2.0) == (0.0, False)
    assert depth_at(depth, (np.nan, 5.0), 2.0) == (0.0, False)
    # A median, not a mean: one outlier does not move it.
    depth = np.full((9, 9), 1.0, np.float32)
    depth[4, 4] = 50.0
    assert depth_at(depth, (4, 4), 1.5) == (1.0, True)


def _disk_outline(p_C, n_C, radius, samples=2000):
    """Points (samples, 3) on the rim of a 3-D disk with centre p_C and normal n_C."""
    n = np.asarray(n_C, float) / np.linalg.norm(n_C)
    a = np.cross(n, [0.0, 1.0, 0.0])
    if np.linalg.norm(a) < 1e-6:
        a = np.cross(n, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(n, a)
    t = np.linspace(0.0, 2.0 * np.pi, samples, endpoint=False)
    return p_C + radius * (np.cos(t)[:, None] * a + np.sin(t)[:, None] * b)


def _polygon_centroid(uv):
    x, y = uv[:, 0], uv[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    area = cross.sum() / 2.0
    return np.array([((x + x1) * cross).sum(), ((y + y1) * cross).sum()]) / (6 * area)


@pytest.mark.parametrize("distance, tilt_deg", [(0.6, 40.0), (1.0, 30.0)])
def test_perspective_disks_on_a_tilted_plate(distance, tilt_deg):
    """Four 0.02 m disks on a plate tilted about the camera's y axis."""
    camera = PinholeCamera(640, 480, 580.0, 580.0, 319.5, 239.5)
    radius = 0.02
    tilt = np.radians(tilt_deg)
    n_C = np.array([np.sin(tilt), 0.0, -np.cos(tilt)])       # towards the camera
    e1 = np.array([np.cos(tilt), 0.0, np.sin(tilt)])          # in the plate
    e2 = np.array([0.0, 1.0, 0.0])
    centre = np.array([0.013, -0.007, distance])
    offsets = [(-0.05, -0.05), (0.05, -0.05), (-0.05, 0.05), (0.05, 0.05)]
    p_C = [centre + dx * e1 + dy * e2 for dx, dy in offsets]
    polygons, projected, ellipse_centres = [], [], []
    for name, p in zip(DISK_RGB, p_C):
        rim = _disk_outline(p, n_C, radius)
        uv = camera.normalized_to_pixel(rim[:, :2] / rim[:, 2:])
        polygons.append((uv, shaded(DISK_RGB[name], 150)))
        projected.append(camera.normalized_to_pixel(p[:2] / p[2]))
        ellipse_centres.append(_polygon_centroid(uv))
    image = render(640, 480, polygons=polygons, rng=np.random.default_rng(3))
    det = detect_disks(image)
    assert det.found.all()
    projected = np.array(projected)
    ellipse_centres = np.array(ellipse_centres)
    # The detector finds the centroid of the disk's image to < 0.1 px …
    npt.assert_allclose(det.uv, ellipse_centres, atol=0.05)
    # … which is off the projected centre by the perspective bias, as predicted:
    # about f·(R/Z)²·sin θ·cos θ towards the nearer side (−u here: the plate's
    # +e1 side is farther from the camera).
    bias = det.uv - projected
    Z = np.array([p[2] for p in p_C])
    predicted = -580.0 * (radius / Z) ** 2 * np.sin(tilt) * np.cos(tilt)
    error = np.linalg.norm(det.uv - ellipse_centres, axis=1).max()
    print(f"\nperspective: max |detected − image centroid| = {error:.4f} px; "
          f"bias at Z≈{distance} m, tilt {tilt_deg}°: "
          f"|bias| = {np.round(np.linalg.norm(bias, axis=1), 3)} px "
          f"(predicted {np.round(predicted, 3)})")
    npt.assert_allclose(bias[:, 0], predicted, atol=0.05)
    assert np.all(np.abs(bias[:, 1]) < 0.05)
    assert np.all(np.linalg.norm(bias, axis=1) < 0.4)


@pytest.mark.parametrize("size", [(320, 240), (643, 481)])
def test_windowed_search_finds_the_same_components_as_whole_frame_labelling(size):
    """The detector labels only windows found on a pooled mask; on cluttered
    images (many blobs of each colour, some touching each other or the border,
    tiny specks, odd image sizes) that must give exactly the components that
    labelling the whole frame gives."""
    from drake_vs.vision import blobs

    width, height = size
    rng = np.random.default_rng(7)
    for trial in range(6):
        circles = [(rng.uniform(-5, width + 5), rng.uniform(-5, height + 5),
                    rng.uniform(0.6, 20.0), DISK_RGB[rng.choice(list(DISK_RGB))])
                   for _ in range(40)]
        rgb = render(width, height, circles=circles, rng=rng)
        hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
        candidates = blobs.any_color_mask(hsv, DEFAULT_COLORS)
        windows = blobs.search_windows(candidates)
        assert 1 < len(windows) < 60
        per_color = blobs.color_windows(hsv, candidates, windows, DEFAULT_COLORS)
        for color, color_windows in zip(DEFAULT_COLORS, per_color):
            whole = blobs.blobs_by_area(hsv, color, [(0, 0, width, height)])
            assert len(whole) > 0
            # Only the windows where the colour's hue occurs: fewer, and enough.
            assert 0 < len(color_windows) < len(windows)
            for subset in (windows, color_windows):
                found = blobs.blobs_by_area(hsv, color, subset)
                assert ([(b.area, b.bbox) for b in found]
                        == [(b.area, b.bbox) for b in whole])
                for a, b in zip(found, whole):
                    assert a.crop_origin == b.crop_origin
                    npt.assert_array_equal(a.crop, b.crop)


@pytest.mark.parametrize("n", [1, 2, 7, 50])
def test_median_matches_numpy(n):
    from drake_vs.vision.disks import sorted_median

    rng = np.random.default_rng(n)
    for dtype in (np.float32, np.float64):
        values = rng.uniform(0.1, 3.0, n).astype(dtype)
        assert sorted_median(values) == float(np.median(values.astype(np.float64)))
