"""Coloured-disk detection: sub-pixel blob centroids and depth look-up (layer 2).

numpy + OpenCV only (no pydrake). Pixel coordinates follow Drake's convention:
the centre of pixel (row 0, column 0) is at (u, v) = (0, 0), u to the right and
v down, so the image covers −0.5 ≤ u ≤ width − 0.5 (see ``PinholeCamera``).

Segmentation is done in HSV, by the colours' boxes (``drake_vs.vision.colors``).

Search. Each colour's components are labelled only in the windows, found on one
pooled mask of all colours, where its hue occurs (``drake_vs.vision.blobs``): the
same components as labelling whole frames, at a fraction of the cost. A whole
detection of four disks takes 1.2 ms on a 640×480 frame here, 0.6 ms at 320×240
(warm caches; about 1.6 and 0.9 ms inside the rendered loop).

Centroid. The binary mask of the largest acceptable connected component gives
the blob; its centroid is then refined with a *soft* weight: for a pixel that
mixes a disk colour with a grey (achromatic) background, the chroma
max(R, G, B) − min(R, G, B) is linear in the covered fraction α, so
w = clip(chroma / chroma_interior, 0, 1) estimates α on the anti-aliased rim
(and is 1 inside). Weighted moments m10/m00, m01/m00 of w over the component
grown by two pixels are then unbiased to a few hundredths of a pixel even for
radius-6 disks, where the purely binary moments of the digitised mask err by
up to ~0.15 px. On an image without anti-aliasing (every pixel inside or out)
the soft weight reduces to the binary moments.

Perspective bias. The centroid of the *image* of a disk (an ellipse) is not the
projection of the disk's centre: the nearer half of the disk covers more image
area, so the centroid is shifted towards the nearer side by about
f·(R/Z)²·sin θ·cos θ pixels (disk radius R, depth Z, tilt θ of the disk's
normal from the line of sight). For R = 0.02 m, f = 580 px, θ = 40° that is
0.32 px at Z = 0.6 m and 0.11 px at 1.0 m; it vanishes for a fronto-parallel
disk and shrinks as (R/Z)², so it is small for small (or distant) disks. It is
a smooth, consistent offset, so a visual-servoing loop that learns its desired
features s* from an image taken at the goal pose sees no error from it at
convergence; ``drake_vs.vision.ellipse_centre.corrected_disk_centres`` removes it
from each blob's ellipse (``second_moments=True``) and the disks' plane normal.
"""

import dataclasses
from typing import Optional, Sequence, Tuple

import cv2
import numpy as np

from drake_vs.vision.blobs import any_color_mask, blobs_by_area, color_windows, search_windows
from drake_vs.vision.colors import (  # noqa: F401 (re-exported: disks.RED, …)
    BLUE, DEFAULT_COLORS, GREEN, RED, YELLOW, DiskColor)


@dataclasses.dataclass(frozen=True)
class DiskDetections:
    """One detection per requested colour, in the colours' order.

    Attributes:
        names: the colours' names.
        uv: (N, 2) sub-pixel centroids (u, v) in Drake's pixel convention; 0 where
            not found.
        area: (N,) blob areas in pixels (the soft weight's sum); 0 where not found.
        found: (N,) bool.
        second_moments: (N, 3) the blob's centred moments (μ20, μ11, μ02) / area
            in px² (of the same weight as uv; 0 where not found), for the
            ellipse features of ``drake_vs.vision.ellipse_centre``; None unless
            ``detect_disks(..., second_moments=True)``.
    """

    names: Tuple[str, ...]
    uv: np.ndarray
    area: np.ndarray
    found: np.ndarray
    second_moments: Optional[np.ndarray] = None

    def __len__(self):
        return len(self.names)

    @property
    def all_found(self):
        return bool(np.all(self.found))


def _checked_image(rgb):
    """The image, checked and contiguous; RGBA stays RGBA (OpenCV's RGB2HSV reads
    3 or 4 channels, and dropping alpha first cost 0.45 ms a 640×480 frame)."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] not in (3, 4):
        raise ValueError(f"detect_disks expects an (H, W, 3|4) image, got {rgb.shape}")
    if rgb.dtype != np.uint8:
        raise ValueError(f"detect_disks expects uint8 pixels, got {rgb.dtype}")
    return np.ascontiguousarray(rgb)


def _aspect(stats_mask):
    """Ratio of the principal axes of a binary mask (1 for a disk)."""
    m = cv2.moments(stats_mask, binaryImage=True)
    if m["m00"] <= 0:
        return np.inf
    a, b, c = m["mu20"], m["mu11"], m["mu02"]
    root = np.sqrt(max((a - c) ** 2 + 4.0 * b * b, 0.0))
    lam_max, lam_min = 0.5 * (a + c + root), 0.5 * (a + c - root)
    if lam_min <= 0:
        return np.inf
    return float(np.sqrt(lam_max / lam_min))


def sorted_median(values):
    """np.median of a non-empty 1-D array, as a float (computed in float64); a
    sort and a pick, for the small arrays here (np.median's generality costs
    ~25 µs a call)."""
    v = np.sort(values)
    n = v.size
    return 0.5 * (float(v[(n - 1) // 2]) + float(v[n // 2]))


_GROW = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))   # 2-px rim
_SHRINK = np.ones((3, 3), np.uint8)                             # 1-px core


def _soft_centroid(rgb, hsv, color, blob):
    """Chroma-weighted centroid of one component (see the module docstring).

    OpenCV calls on the small crop throughout: numpy's per-pixel reductions over
    the colour axis cost more than the rest together.
    """
    comp, (x0, y0) = blob.crop, blob.crop_origin
    y1, x1 = y0 + comp.shape[0], x0 + comp.shape[1]
    r, g, b = cv2.split(rgb[y0:y1, x0:x1])[:3]
    chroma = cv2.subtract(cv2.max(cv2.max(r, g), b), cv2.min(cv2.min(r, g), b))
    core = cv2.erode(comp, _SHRINK)
    inside = chroma[core > 0] if cv2.countNonZero(core) else chroma[comp > 0]
    c_ref = sorted_median(inside) if inside.size else 0.0
    if c_ref <= 0.0:
        weight = comp.astype(np.float32)
    else:
        weight = np.minimum(chroma.astype(np.float32) / np.float32(c_ref), 1.0,
                            dtype=np.float32)
        # The rim counts only where its hue matches; the core always counts fully.
        rim = cv2.bitwise_and(cv2.dilate(comp, _GROW),
                              color.hue_mask(hsv[y0:y1, x0:x1]))
        weight[cv2.bitwise_or(comp, rim) == 0] = 0.0
        weight[core > 0] = 1.0
    m = cv2.moments(weight, binaryImage=False)
    if m["m00"] <= 0:
        return None, 0.0, m
    # Pixel (row i, column j) has its centre at (u, v) = (j, i): no half-pixel
    # offset, which is exactly what OpenCV's moments use.
    uv = np.array([x0 + m["m10"] / m["m00"], y0 + m["m01"] / m["m00"]])
    return uv, float(m["m00"]), m


def detect_disks(rgb, colors: Sequence[DiskColor] = DEFAULT_COLORS, *,
                 min_area_px: float = 12.0, max_aspect: float = 6.0,
                 soft: bool = True, second_moments: bool = False) -> DiskDetections:
    """Finds one disk per colour and its sub-pixel centroid.

    For each colour, the HSV mask is split into 8-connected components; those
    smaller than ``min_area_px`` or more elongated than ``max_aspect`` (ratio
    of principal axes; a disk seen at 80° from its normal gives ~5.8) are
    discarded, and the largest remaining one is the disk. If it touches the
    image border it is reported as not found, because its centroid would be
    biased towards the image centre.

    Args:
        rgb: (H, W, 3) RGB or (H, W, 4) RGBA uint8 image (``ImageRgba8U.data``).
        colors: the colours to find, in the output order.
        min_area_px: smallest accepted blob area, in pixels.
        max_aspect: largest accepted ratio of the blob's principal axes.
        soft: refine with the chroma-weighted (anti-aliasing aware) centroid;
            False gives the plain binary moments of the component.
        second_moments: also return each blob's centred second moments
            (``DiskDetections.second_moments``); uv, area and found are the same.

    Returns:
        DiskDetections, in the order of ``colors``; never NaN.
    """
    rgb = _checked_image(rgb)
    colors = tuple(colors)
    H, W = rgb.shape[:2]
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    n = len(colors)
    uv = np.zeros((n, 2))
    area = np.zeros(n)
    found = np.zeros(n, dtype=bool)
    mu = np.zeros((n, 3))
    candidates = any_color_mask(hsv, colors)
    windows = color_windows(hsv, candidates, search_windows(candidates), colors)
    for k, color in enumerate(colors):
        for blob in blobs_by_area(hsv, color, windows[k]):
            if blob.area < min_area_px:
                break
            x, y, w, h = blob.bbox
            if _aspect(blob.component()) > max_aspect:
                continue
            if x <= 0 or y <= 0 or x + w >= W or y + h >= H:
                break                               # cut by the border: lost
            if soft:
                centre, a, m = _soft_centroid(rgb, hsv, color, blob)
            else:
                m = cv2.moments(blob.component(), binaryImage=True)
                centre = np.array([x + m["m10"] / m["m00"], y + m["m01"] / m["m00"]])
                a = float(m["m00"])
            if centre is not None and np.all(np.isfinite(centre)):
                uv[k], area[k], found[k] = centre, a, True
                if second_moments:
                    mu[k] = (m["mu20"] / a, m["mu11"] / a, m["mu02"] / a)
            break
    return DiskDetections(names=tuple(c.name for c in colors), uv=uv, area=area,
                          found=found, second_moments=mu if second_moments else None)


def depth_at(depth_image, uv, radius_px: float = 2.0):
    """Median depth of the valid pixels in a small disk around a pixel position.

    Args:
        depth_image: (H, W) or (H, W, 1) float depth image in metres, where 0
            (too close) and +inf (too far) mark invalid pixels, as in Drake's
            ``depth_image_32f``; NaN is treated as invalid too.
        uv: (u, v) in Drake's pixel convention.
        radius_px: radius of the disk of pixels, around uv, that is sampled.

    Returns:
        (depth, valid): the median of the finite, positive depths in the disk,
        and True; or (0.0, False) when there is none (never NaN).
    """
    depth = np.asarray(depth_image)
    if depth.ndim == 3 and depth.shape[2] == 1:
        depth = depth[..., 0]
    if depth.ndim != 2:
        raise ValueError(f"depth_at expects an (H, W) or (H, W, 1) image, got {depth.shape}")
    u, v = (float(x) for x in np.asarray(uv, dtype=float).reshape(2))
    if not (np.isfinite(u) and np.isfinite(v) and np.isfinite(radius_px)):
        return 0.0, False
    r = max(float(radius_px), 0.0)
    H, W = depth.shape
    j0, j1 = max(int(np.floor(u - r)), 0), min(int(np.ceil(u + r)), W - 1)
    i0, i1 = max(int(np.floor(v - r)), 0), min(int(np.ceil(v + r)), H - 1)
    if j0 > j1 or i0 > i1:
        return 0.0, False
    jj, ii = np.arange(j0, j1 + 1), np.arange(i0, i1 + 1)[:, None]
    near = (jj - u) ** 2 + (ii - v) ** 2 <= r * r
    if not np.any(near):            # r < distance to every pixel centre: nearest one
        near = (np.abs(jj - np.rint(u)) < 0.5) & (np.abs(ii - np.rint(v)) < 0.5)
    values = depth[i0:i1 + 1, j0:j1 + 1][near].astype(float)
    values = values[np.isfinite(values) & (values > 0.0)]
    if values.size == 0:
        return 0.0, False
    return sorted_median(values), True
