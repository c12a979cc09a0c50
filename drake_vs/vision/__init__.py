"""Image feature detection and matching (layer 2, OpenCV)."""
