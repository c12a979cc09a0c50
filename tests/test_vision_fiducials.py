"""Fiducial marker images and detection (layer 2, synthetic images, no simulator):
identity matching, OpenCV's corner order, its pixel convention, bad input."""

import cv2
import numpy as np
import pytest

from drake_vs.vision.fiducials import (
    FIDUCIAL_DICTIONARIES,
    detect_markers,
    marker_cells,
    marker_count,
    marker_image,
)

TAG = "apriltag_36h11"


def _page(markers, size=(480, 640)):
    """A white grey image with ``markers`` [(id, marker_px, (row, col))] pasted at
    (row, col), their black squares' top-left pixels."""
    page = np.full(size, 255, np.uint8)
    for marker_id, marker_px, (row, col) in markers:
        page[row:row + marker_px, col:col + marker_px] = marker_image(TAG, marker_id,
                                                                      marker_px)
    return page


def _square_corners(row, col, marker_px):
    """The black square's outer corners with pixel centres at integers: its
    edges lie half a pixel outside the first and last pixel centres."""
    lo_u, lo_v = col - 0.5, row - 0.5
    hi_u, hi_v = col + marker_px - 0.5, row + marker_px - 0.5
    return np.array([[lo_u, lo_v], [hi_u, lo_v], [hi_u, hi_v], [lo_u, hi_v]])


def test_marker_image_is_binary_with_a_black_border_and_a_white_quiet_zone():
    cells = marker_cells(TAG)
    assert cells == 8  # 36h11: 6 × 6 data bits and the one-cell border.
    image = marker_image(TAG, 5, 8 * cells, border_px=12)
    assert image.shape == (8 * cells + 24,) * 2 and image.dtype == np.uint8
    assert set(np.unique(image)) == {0, 255}
    assert np.all(image[:12] == 255) and np.all(image[:, -12:] == 255)
    assert np.all(image[12:20, 12:-12] == 0)  # The first row of cells is black.
    assert marker_count(TAG) == 587 and marker_count("aruco_4x4_50") == 50


@pytest.mark.parametrize("dictionary", sorted(FIDUCIAL_DICTIONARIES))
def test_every_dictionary_detects_its_own_marker(dictionary):
    marker_px = marker_cells(dictionary) * 12
    page = np.full((300, 300), 255, np.uint8)
    page[50:50 + marker_px, 70:70 + marker_px] = marker_image(dictionary, 3, marker_px)
    detections = detect_markers(page, dictionary, [3])
    assert detections.all_found
    np.testing.assert_allclose(detections.corners[0], _square_corners(50, 70, marker_px),
                               atol=0.1)


def test_corners_put_pixel_centres_at_integer_coordinates():
    """OpenCV's convention: a black square filling pixel columns 40 … 135 has its
    left edge at u = 39.5; a half-pixel error would show as 0.5 here."""
    page = _page([(11, 96, (40, 60))])
    expected = _square_corners(40, 60, 96)
    opencv = detect_markers(page, TAG, [11], refine_edges=False).corners[0]
    np.testing.assert_allclose(opencv, expected, atol=0.08)  # Measured 0.043 px.
    refined = detect_markers(page, TAG, [11]).corners[0]
    np.testing.assert_allclose(refined, expected, atol=1e-3)  # Measured 5e-6 px.


@pytest.mark.parametrize("shift", [(0.3, 0.0), (0.0, 0.7), (0.25, 0.55)])
def test_a_sub_pixel_shift_moves_the_corners_by_the_shift(shift):
    """warpAffine's dst(u, v) = src(u − t_u, v − t_v), both images in the same
    convention, so the corners move by exactly t."""
    page = _page([(11, 96, (120, 200))])
    # Blurred (σ = 1.5 px) so that the shift is carried by grey levels over
    # several pixels; on a σ = 0.7 px edge cornerSubPix's bias, which depends on
    # the edge's sub-pixel phase, reaches 0.06 px.
    smooth = cv2.GaussianBlur(page, (0, 0), 1.5)
    shifted = cv2.warpAffine(smooth, np.array([[1, 0, shift[0]], [0, 1, shift[1]]]),
                             (page.shape[1], page.shape[0]), flags=cv2.INTER_LINEAR,
                             borderValue=255)
    before = detect_markers(smooth, TAG, [11]).corners[0]
    after = detect_markers(shifted, TAG, [11]).corners[0]
    np.testing.assert_allclose(after - before, np.tile(shift, (4, 1)), atol=0.05)


def test_markers_are_matched_by_identity_in_the_requested_order():
    page = _page([(4, 80, (30, 40)), (9, 96, (250, 400))])
    detections = detect_markers(page, TAG, [9, 4])
    assert detections.ids == (9, 4) and detections.all_found
    np.testing.assert_allclose(detections.corners[0], _square_corners(250, 400, 96),
                               atol=0.1)
    np.testing.assert_allclose(detections.corners[1], _square_corners(30, 40, 80),
                               atol=0.1)


def test_corner_order_follows_the_marker_as_printed_when_the_image_turns():
    """Turned 90° counter-clockwise, the printed top-left corner lands at the
    image's bottom-left, and it is still corner 0."""
    page = _page([(4, 80, (100, 100))], size=(300, 300))
    turned = np.ascontiguousarray(np.rot90(page))  # (r, c) → (299 − c, r).
    corners = detect_markers(turned, TAG, [4]).corners[0]
    # The square filled rows/columns 100 … 179, edges at 99.5 and 179.5; the turn
    # takes (u, v) to (v, 299 − u), so the printed top-left (99.5, 99.5) goes to
    # (99.5, 199.5) and top-right (179.5, 99.5) to (99.5, 119.5).
    expected = np.array([[99.5, 199.5], [99.5, 119.5], [179.5, 119.5], [179.5, 199.5]])
    np.testing.assert_allclose(corners, expected, atol=0.1)


def test_a_missing_id_is_reported_not_found_with_zero_corners():
    detections = detect_markers(_page([(4, 80, (30, 40))]), TAG, [4, 17])
    assert detections.found.tolist() == [True, False]
    assert not detections.all_found and detections.missing == (17,)
    assert np.all(detections.corners[1] == 0.0)


def test_an_all_black_frame_or_another_dictionary_finds_nothing():
    black = np.zeros((240, 320, 3), np.uint8)
    assert detect_markers(black, TAG, [0]).missing == (0,)
    # A 4×4 ArUco marker is not a 36h11 tag.
    page = np.full((300, 300), 255, np.uint8)
    page[50:110, 50:110] = marker_image("aruco_4x4_50", 3, 60)
    assert not detect_markers(page, TAG, [3]).all_found
    assert detect_markers(page, "aruco_4x4_50", [3]).all_found


def test_rgb_and_rgba_images_give_the_grey_image_corners():
    page = _page([(4, 80, (30, 40))])
    grey = detect_markers(page, TAG, [4]).corners
    rgba = np.dstack([page] * 3 + [np.full_like(page, 255)])
    np.testing.assert_array_equal(detect_markers(rgba, TAG, [4]).corners, grey)
    np.testing.assert_array_equal(detect_markers(rgba[..., :3], TAG, [4]).corners, grey)


@pytest.mark.parametrize("call, field", [
    (lambda: marker_image("apriltag_25h9", 0, 80), "apriltag_25h9"),
    (lambda: detect_markers(np.zeros((10, 10), np.uint8), "DICT_4X4", [0]), "DICT_4X4"),
    (lambda: marker_image(TAG, 587, 80), "marker id"),
    (lambda: marker_image(TAG, -1, 80), "marker id"),
    (lambda: marker_image(TAG, 1.0, 80), "marker id"),
    (lambda: marker_image(TAG, 0, 81), "marker_px"),
    (lambda: marker_image(TAG, 0, 80, border_px=-1), "border_px"),
    (lambda: detect_markers(np.zeros((10, 10), np.uint8), TAG, []), "ids"),
    (lambda: detect_markers(np.zeros((10, 10), np.uint8), "aruco_4x4_50", [50]),
     "marker id"),
    (lambda: detect_markers(np.zeros((10, 10, 2), np.uint8), TAG, [0]), "shape"),
    (lambda: detect_markers(np.zeros((10, 10), np.float32), TAG, [0]), "uint8"),
])
def test_bad_input_is_a_one_line_value_error_naming_it(call, field):
    with pytest.raises(ValueError) as error:
        call()
    message = str(error.value)
    assert field in message and "\n" not in message
