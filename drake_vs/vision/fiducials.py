"""Fiducial markers (AprilTag 36h11, ArUco): marker images and detection (layer 2).

numpy + OpenCV only (no pydrake), through ``cv2.aruco.ArucoDetector`` (OpenCV
≥ 4.7 has no free ``detectMarkers`` function). Markers are matched by their
identity (the decoded id), never by colour, so the corners of id k keep their
order wherever the marker is in the image.

Corner order: OpenCV's, the marker as printed: top-left, top-right,
bottom-right, bottom-left.

Corners. ArucoDetector refines them to sub-pixel (``CORNER_REFINE_SUBPIX``),
but cornerSubPix on a blurred or aliased convex corner lands inside the square:
on rendered tags (benchmarks/bench_fiducials.py: a 0.1 m AprilTag 0.3–0.8 m
away, tilted up to 30°) the corners sit 0.23–0.29 px inward on average, up to
0.7 px for a fronto-parallel tag, median error 0.30–0.34 px. So each of the
four sides is then located on its own (``refine_marker_edges``): at points
along its middle the step across it is found as the centroid of the intensity
gradient on a profile normal to it, a line is fitted through them, and the
corners are the adjacent lines' intersections. That brings the median error to
0.04 px at 320×240 and 0.014 px at 640×480 (max 0.41 px) with no inward bias.

Pixel convention: OpenCV puts the centre of pixel (row 0, column 0) at
(u, v) = (0, 0), the convention of ``drake_vs.vision.disks``: on a generated
marker whose black square fills pixel columns b … b + n − 1, OpenCV's
sub-pixel top-left corner is at (b − 0.5, b − 0.5) to within 0.05 px, the
edge-refined one to within 1e-4 px (tests/test_vision_fiducials.py). A Drake rendering puts the model's (u, v) at
pixel index (u − 0.5, v − 0.5), so a detector of rendered images adds
``drake_vs.camera_model.RENDERED_PIXEL_OFFSET`` to these corners, once, before
mapping them to normalised coordinates (34.7).
"""

import dataclasses
import functools
from typing import Tuple

import cv2
import numpy as np

from drake_vs.checks import check_integer

# The dictionaries a scene can name, and OpenCV's constant for each.
FIDUCIAL_DICTIONARIES = {
    "apriltag_36h11": cv2.aruco.DICT_APRILTAG_36h11,
    "aruco_4x4_50": cv2.aruco.DICT_4X4_50,
    "aruco_5x5_100": cv2.aruco.DICT_5X5_100,
    "aruco_6x6_250": cv2.aruco.DICT_6X6_250,
}


def _dictionary_id(dictionary):
    if not isinstance(dictionary, str) or dictionary not in FIDUCIAL_DICTIONARIES:
        raise ValueError(f"dictionary: unknown fiducial dictionary {dictionary!r}; "
                         f"expected one of {tuple(FIDUCIAL_DICTIONARIES)}")
    return FIDUCIAL_DICTIONARIES[dictionary]


@functools.cache
def _dictionary(dictionary):
    return cv2.aruco.getPredefinedDictionary(_dictionary_id(dictionary))


@functools.cache
def _detector(dictionary):
    parameters = cv2.aruco.DetectorParameters()
    parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    # cornerSubPix's window: 0.6 of a cell (OpenCV's default 0.3), at most 10 px.
    # On rendered tags (benchmarks/bench_fiducials.py) the median corner error
    # fell from 0.48 to 0.34 px at 320×240 (0.35 to 0.30 px at 640×480).
    parameters.relativeCornerRefinmentWinSize = 0.6
    parameters.cornerRefinementWinSize = 10
    # Iterate to 0.01 px (OpenCV's default stops at 0.1 px, which leaves
    # sub-pixel shifts up to 0.07 px short on smooth edges).
    parameters.cornerRefinementMinAccuracy = 0.01
    parameters.cornerRefinementMaxIterations = 100
    return cv2.aruco.ArucoDetector(_dictionary(dictionary), parameters)


def marker_cells(dictionary):
    """The marker's side in cells: its data bits plus the one-cell black border."""
    return int(_dictionary(dictionary).markerSize) + 2


def marker_count(dictionary):
    """How many ids ``dictionary`` holds (ids are 0 … count − 1)."""
    return int(_dictionary(dictionary).bytesList.shape[0])


def check_marker_id(dictionary, marker_id):
    """``marker_id`` as an int; raises ValueError naming it if ``dictionary`` (one of
    FIDUCIAL_DICTIONARIES) has no such id."""
    count = marker_count(dictionary)
    return check_integer(f"marker id of {dictionary}", marker_id, minimum=0,
                         maximum=count - 1)


def marker_image(dictionary, marker_id, marker_px, border_px=0):
    """The marker ``marker_id`` of ``dictionary`` as printed: a (H, W) uint8 image,
    black 0 and white 255, its black square ``marker_px`` pixels wide inside a
    white border (quiet zone) of ``border_px`` pixels on every side.

    Raises:
        ValueError: naming the argument, for an unknown dictionary, an id it does
            not hold, ``marker_px`` not a positive multiple of the marker's cells
            (so that every cell is whole pixels), or a negative ``border_px``.
    """
    marker_id = check_marker_id(dictionary, marker_id)
    cells = marker_cells(dictionary)
    marker_px = check_integer("marker_px", marker_px, minimum=cells)
    if marker_px % cells:
        raise ValueError(f"marker_px: must be a multiple of {cells} (the cells of "
                         f"{dictionary}), got {marker_px}")
    border_px = check_integer("border_px", border_px, minimum=0)
    marker = cv2.aruco.generateImageMarker(_dictionary(dictionary), marker_id,
                                           marker_px, borderBits=1)
    return cv2.copyMakeBorder(marker, border_px, border_px, border_px, border_px,
                              cv2.BORDER_CONSTANT, value=255)


@dataclasses.dataclass(frozen=True)
class MarkerDetections:
    """One detection per requested id, in the ids' order.

    Attributes:
        ids: the requested ids.
        corners: (N, 4, 2) corners (u, v) in OpenCV's pixel convention (pixel
            centres at integers), top-left, top-right, bottom-right, bottom-left
            of the marker as printed; 0 where not found.
        found: (N,) bool.
    """

    ids: Tuple[int, ...]
    corners: np.ndarray
    found: np.ndarray

    @property
    def all_found(self):
        return bool(np.all(self.found))

    @property
    def missing(self):
        """The requested ids that were not detected."""
        return tuple(i for i, f in zip(self.ids, self.found) if not f)


def _gray(image):
    image = np.asarray(image)
    if image.ndim == 2:
        gray = image
    elif image.ndim == 3 and image.shape[2] in (3, 4):
        gray = cv2.cvtColor(np.ascontiguousarray(image[..., :3]), cv2.COLOR_RGB2GRAY)
    else:
        raise ValueError(f"detect_markers expects an (H, W), (H, W, 3) or (H, W, 4) "
                         f"image, got shape {image.shape}")
    if gray.dtype != np.uint8:
        raise ValueError(f"detect_markers expects a uint8 image, got {gray.dtype}")
    return np.ascontiguousarray(gray)


def _area(quad):
    x, y = quad[:, 0], quad[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


# Where along a side its step is sampled (fractions of the side, clear of the
# corners, where the neighbouring side's step would enter the profile), how far
# the normal profile reaches either way (a fraction of a cell: inside the black
# border and the one-cell quiet zone), and its sampling step in px.
_EDGE_SPAN = (0.2, 0.8)
_EDGE_REACH_CELLS = 0.45
_EDGE_STEP_PX = 0.25
_EDGE_PASSES = 2


def _side_line(gray, a, b, outward, reach):
    """(point, unit direction) of the line through the dark-to-bright step found
    along the side a → b, or None where no step is seen."""
    length = float(np.linalg.norm(b - a))
    offsets = np.arange(-reach, reach + 1e-9, _EDGE_STEP_PX)
    base = a + np.linspace(*_EDGE_SPAN, max(8, int(length)))[:, None] * (b - a)
    points = base[:, None, :] + offsets[None, :, None] * outward
    profile = cv2.remap(gray, points[..., 0].astype(np.float32),
                        points[..., 1].astype(np.float32), cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_REPLICATE)
    # Dark inside, bright outside: the rising part of the profile is the step.
    rise = np.maximum(np.diff(profile, axis=1), 0.0)
    weight = rise.sum(axis=1)
    ok = weight > 1e-6
    if np.count_nonzero(ok) < 3:
        return None
    middle = 0.5 * (offsets[1:] + offsets[:-1])
    step = (rise[ok] @ middle) / weight[ok]
    edge = base[ok] + step[:, None] * outward
    centre = edge.mean(axis=0)
    _, _, Vt = np.linalg.svd(edge - centre)
    return centre, Vt[0]


def refine_marker_edges(gray, corners, cells):
    """The corners of one marker located from its four sides (module doc).

    Args:
        gray: (H, W) grey image.
        corners: (4, 2) first corners, in order around the square.
        cells: the marker's side in cells (``marker_cells``).

    Returns:
        (4, 2) corners, the same convention; ``corners`` unchanged where a side
        shows no step or a corner would move by more than half a cell.
    """
    image = np.asarray(gray, dtype=np.float32)
    first = np.asarray(corners, dtype=float)
    quad = first.copy()
    for _ in range(_EDGE_PASSES):
        centre = quad.mean(axis=0)
        lines = []
        for k in range(4):
            a, b = quad[k], quad[(k + 1) % 4]
            side = b - a
            length = float(np.linalg.norm(side))
            if not length > 0.0:
                return first
            outward = np.array([side[1], -side[0]]) / length
            if np.dot(outward, 0.5 * (a + b) - centre) < 0.0:
                outward = -outward
            line = _side_line(image, a, b, outward,
                              max(1.0, _EDGE_REACH_CELLS * length / cells))
            if line is None:
                return first
            lines.append(line)
        refined = np.empty_like(quad)
        for k in range(4):
            (p1, d1), (p2, d2) = lines[k - 1], lines[k]
            A = np.column_stack([d1, -d2])
            if abs(np.linalg.det(A)) < 1e-6:
                return first
            refined[k] = p1 + np.linalg.solve(A, p2 - p1)[0] * d1
        quad = refined
    cell = np.linalg.norm(first - np.roll(first, -1, axis=0), axis=1).min() / cells
    if not (np.all(np.isfinite(quad))
            and np.linalg.norm(quad - first, axis=1).max() < 0.5 * cell):
        return first
    return quad


def detect_markers(image, dictionary, ids, *, refine_edges=True):
    """Detects the markers ``ids`` of ``dictionary`` in an RGB(A) or grey image.

    Corners are OpenCV's sub-pixel ones, then (``refine_edges``) located from
    the marker's sides by ``refine_marker_edges``.

    A requested id seen more than once keeps its largest image; an id not seen
    is reported not found (``MarkerDetections.missing``), with zero corners.

    Raises:
        ValueError: for an unknown dictionary, an id it does not hold, no ids, or
            an image of the wrong shape or type.
    """
    ids = tuple(check_marker_id(dictionary, i) for i in ids)
    if not ids:
        raise ValueError("ids: at least one marker id is needed")
    gray = _gray(image)
    corners = np.zeros((len(ids), 4, 2))
    found = np.zeros(len(ids), dtype=bool)
    quads, seen, _ = _detector(dictionary).detectMarkers(gray)
    if seen is not None:
        best_area = np.zeros(len(ids))
        for quad, marker_id in zip(quads, np.ravel(seen)):
            quad = np.asarray(quad, dtype=float).reshape(4, 2)
            area = _area(quad)
            for k, wanted in enumerate(ids):
                if marker_id == wanted and area > best_area[k]:
                    corners[k], found[k], best_area[k] = quad, True, area
    if refine_edges:
        cells = marker_cells(dictionary)
        for k in np.flatnonzero(found):
            corners[k] = refine_marker_edges(gray, corners[k], cells)
    return MarkerDetections(ids=ids, corners=corners, found=found)
