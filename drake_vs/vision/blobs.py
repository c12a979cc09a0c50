"""Connected components of colour masks, found without labelling whole frames
(layer 2, OpenCV): the search behind ``drake_vs.vision.disks.detect_disks``.

Labelling connected components over a whole frame is what a detector pays for,
so one pass first masks every pixel that any colour could claim (the colours' S
and V bounds, any hue), pools that mask 4× and labels the small image; each colour
is then segmented and labelled only in the windows around what was found
(``search_windows``), and only in those where its hue occurs (``color_windows``).
That gives exactly the components whole-frame labelling gives (a test holds it
on cluttered images) at a fraction of the cost.
"""

import dataclasses
from typing import Tuple

import cv2
import numpy as np


@dataclasses.dataclass(frozen=True)
class Blob:
    """One 8-connected component of a mask: its pixel area, bounding box
    (x, y, w, h) in the image, and its mask on the box grown by _MARGIN (clipped
    to the image), whose top-left corner is ``crop_origin``."""

    area: int
    bbox: Tuple[int, int, int, int]
    crop: np.ndarray
    crop_origin: Tuple[int, int]

    def component(self):
        """The component's mask on its bounding box."""
        x, y, w, h = self.bbox
        dx, dy = x - self.crop_origin[0], y - self.crop_origin[1]
        return self.crop[dy:dy + h, dx:dx + w]


_MARGIN = 3          # the soft centroid looks 3 px around a component
_SEARCH_SCALE = 4    # blobs are first found on a 4× max-pooled mask
_POOL = np.ones((_SEARCH_SCALE, _SEARCH_SCALE), np.uint8)


def search_windows(mask):
    """Windows (x0, y0, x1, y1) that hold every component of ``mask`` whole.

    Labelling full frames is the detector's main cost, so the components are
    found on the mask pooled by _SEARCH_SCALE (a pixel of it is set if any pixel
    of its block is, so every component survives and stays connected), and each
    one's window is its block box grown by _MARGIN + 1 pixels. Any subset of
    ``mask`` (one colour's pixels) has each of its components inside a window.
    """
    H, W = mask.shape
    s = _SEARCH_SCALE
    if min(H, W) < 16 * s:
        return [(0, 0, W, H)]
    if H % s or W % s:
        mask = cv2.copyMakeBorder(mask, 0, -H % s, 0, -W % s, cv2.BORDER_CONSTANT)
    # Max-pooled: each pixel's s×s block below and right of it (a dilation anchored
    # at its corner), every s-th one kept; cheaper than INTER_AREA's block means.
    small = cv2.dilate(mask, _POOL, anchor=(0, 0))[::s, ::s].copy()
    count, _, stats, _ = cv2.connectedComponentsWithStats(
        small, connectivity=8, ltype=cv2.CV_32S)
    grow = _MARGIN + 1
    return [(max(x * s - grow, 0), max(y * s - grow, 0),
             min((x + w) * s + grow, W), min((y + h) * s + grow, H))
            for x, y, w, h in stats[1:count, :4]]


def blobs_by_area(hsv, color, windows):
    """The components of ``color``'s mask within ``windows`` (each component whole
    in some window, see search_windows), largest first (ties: top-left first)."""
    H, W = hsv.shape[:2]
    blobs = {}
    for x0, y0, x1, y1 in windows:
        x0, y0, x1, y1 = int(x0), int(y0), int(x1), int(y1)
        count, labels, stats, _ = cv2.connectedComponentsWithStats(
            color.mask(hsv[y0:y1, x0:x1]), connectivity=8, ltype=cv2.CV_32S)
        for label in range(1, count):
            x, y, w, h, a = (int(v) for v in stats[label])
            m = _MARGIN
            if ((x < m and x0 > 0) or (y < m and y0 > 0)
                    or (x + w + m > x1 - x0 and x1 < W)
                    or (y + h + m > y1 - y0 and y1 < H)):
                # Cut (or its margin cut) by this window: it lies whole, with its
                # margin, in its own window.
                continue
            key = (x + x0, y + y0, w, h, a)
            if key in blobs:                        # windows may overlap
                continue
            cx0, cy0 = max(x - _MARGIN, 0), max(y - _MARGIN, 0)
            cx1, cy1 = min(x + w + _MARGIN, x1 - x0), min(y + h + _MARGIN, y1 - y0)
            crop = (labels[cy0:cy1, cx0:cx1] == label).astype(np.uint8)
            blobs[key] = Blob(area=a, bbox=(x + x0, y + y0, w, h), crop=crop,
                               crop_origin=(cx0 + x0, cy0 + y0))
    return sorted(blobs.values(), key=lambda b: (-b.area, b.bbox[1], b.bbox[0]))


def any_color_mask(hsv, colors):
    """A superset of every colour's mask: the S and V bounds of all their boxes,
    any hue (one pass over the image instead of one per colour)."""
    lows = [lo for c in colors for lo, _ in c.hsv_ranges]
    highs = [hi for c in colors for _, hi in c.hsv_ranges]
    lo = np.array([0, min(v[1] for v in lows), min(v[2] for v in lows)], np.uint8)
    hi = np.array([179, max(v[1] for v in highs), max(v[2] for v in highs)], np.uint8)
    return cv2.inRange(hsv, lo, hi)


def color_windows(hsv, mask, windows, colors):
    """For each colour, the windows in which some pixel of ``mask`` (a superset of
    every colour's mask: ``any_color_mask``) has a hue in the colour's ranges.

    In the other windows the colour's mask is empty, so labelling it there would
    find nothing: with one disk per window, each colour is labelled in one
    window instead of all of them.
    """
    in_range = np.zeros((len(colors), 180), dtype=bool)
    for k, color in enumerate(colors):
        for (h_lo, _, _), (h_hi, _, _) in color.hsv_ranges:
            in_range[k, h_lo:h_hi + 1] = True
    out = [[] for _ in colors]
    for window in windows:
        x0, y0, x1, y1 = (int(v) for v in window)
        present = np.zeros(180, dtype=bool)
        present[hsv[y0:y1, x0:x1, 0][mask[y0:y1, x0:x1] > 0]] = True
        for k in np.flatnonzero((in_range & present).any(axis=1)):
            out[k].append(window)
    return out
