"""The disk colours as HSV boxes (layer 2, OpenCV's 8-bit HSV: H in [0, 180), S
and V in [0, 255]), and the target's four.

Segmentation is done in HSV, not by RGB thresholds: VTK's default camera
headlight renders obliquely seen surfaces darker, and a dark red (value ~ 90/255)
must still be red: the shading lowers V and leaves the hue H as it was.
"""

import dataclasses
import functools
from typing import Tuple

import cv2
import numpy as np

HsvRange = Tuple[Tuple[int, int, int], Tuple[int, int, int]]


@dataclasses.dataclass(frozen=True)
class DiskColor:
    """A named colour class as one or more inclusive HSV boxes (OpenCV 8-bit HSV).

    Attributes:
        name: the colour's name (used in messages and reports).
        hsv_ranges: ((h_lo, s_lo, v_lo), (h_hi, s_hi, v_hi)) boxes, inclusive,
            whose union is the colour; red needs two (hue near 0 and near 180).
    """

    name: str
    hsv_ranges: Tuple[HsvRange, ...]

    def __post_init__(self):
        ranges = tuple(
            (tuple(int(x) for x in lo), tuple(int(x) for x in hi))
            for lo, hi in self.hsv_ranges)
        if not ranges:
            raise ValueError(f"DiskColor {self.name!r} needs at least one HSV range")
        for lo, hi in ranges:
            if len(lo) != 3 or len(hi) != 3:
                raise ValueError(f"DiskColor {self.name!r}: HSV bounds need 3 values")
            if not (0 <= lo[0] <= hi[0] <= 179):
                raise ValueError(f"DiskColor {self.name!r}: hue bounds must satisfy "
                                 f"0 <= lo <= hi <= 179, got {lo[0]}, {hi[0]}")
            for k in (1, 2):
                if not (0 <= lo[k] <= hi[k] <= 255):
                    raise ValueError(f"DiskColor {self.name!r}: S/V bounds must "
                                     f"satisfy 0 <= lo <= hi <= 255")
        object.__setattr__(self, "hsv_ranges", ranges)

    def mask(self, hsv):
        """uint8 mask (255 = this colour) of an (H, W, 3) uint8 HSV image."""
        out = None
        for lo, hi in self.hsv_ranges:
            m = cv2.inRange(hsv, np.array(lo, np.uint8), np.array(hi, np.uint8))
            out = m if out is None else cv2.bitwise_or(out, m)
        return out

    def hue_mask(self, hsv, margin=4):
        """Mask (255 = in) of the pixels whose hue alone lies in this colour's
        ranges ± margin (wrapping around hue 0 / 180), whatever their S and V.

        Mixing with a grey background leaves the hue unchanged, so the
        anti-aliased rim of a disk keeps its hue while losing saturation.
        """
        out = None
        for lo, hi in _hue_boxes(self.hsv_ranges, margin):
            m = cv2.inRange(hsv, lo, hi)
            out = m if out is None else cv2.bitwise_or(out, m)
        return out


@functools.lru_cache(maxsize=64)
def _hue_boxes(hsv_ranges, margin):
    """HSV boxes (any S and V) of the hues in ``hsv_ranges`` ± margin, the
    wrap-around split into boxes of their own."""
    boxes = []
    for (h_lo, _, _), (h_hi, _, _) in hsv_ranges:
        lo, hi = h_lo - margin, h_hi + margin
        boxes.append((max(lo, 0), min(hi, 179)))
        if lo < 0:
            boxes.append((180 + lo, 179))
        if hi > 179:
            boxes.append((0, hi - 180))
    return tuple((np.array([a, 0, 0], np.uint8), np.array([b, 255, 255], np.uint8))
                 for a, b in boxes)


# S ≥ 100 and V ≥ 50 keep shaded (value ~ 90/255) disks and reject the grey plate.
RED = DiskColor("red", (((0, 100, 50), (10, 255, 255)),
                        ((170, 100, 50), (179, 255, 255))))
GREEN = DiskColor("green", (((45, 100, 50), (85, 255, 255)),))
BLUE = DiskColor("blue", (((100, 100, 50), (135, 255, 255)),))
YELLOW = DiskColor("yellow", (((20, 100, 50), (35, 255, 255)),))

#: The target's four disks, in point order 0..3.
DEFAULT_COLORS = (RED, GREEN, BLUE, YELLOW)
