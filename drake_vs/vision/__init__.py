"""Image feature detection and matching (layer 2, OpenCV)."""

from drake_vs.vision.disks import DEFAULT_COLORS, DiskColor, depth_at, detect_disks

__all__ = [
    "DEFAULT_COLORS",
    "DiskColor",
    "depth_at",
    "detect_disks",
]
