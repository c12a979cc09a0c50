"""The image centroid of n points as a k = 2 feature (gaze control, Handbook ch. 34,
Fig. 34.16): s_g = (x̄, ȳ), the mean of the points' normalised coordinates.

Being the mean of the points, its interaction matrix is the mean of theirs:
L_g = (1/n) Σ_i L_{x_i} with L_{x_i} the 2×6 matrix of (34.12) at the point's
(x_i, y_i, Z_i), columns in (v, ω) order. (This is the point-set centroid, not
the first-order moments of a region, whose L has the same x̄, ȳ but other terms.)
Both functions broadcast over leading batch axes.
"""

import numpy as np

from drake_vs.features.points import point_interaction_matrix

__all__ = ["centroid_feature", "centroid_interaction_matrix"]


def _points(s):
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] < 2 or s.shape[-1] % 2 != 0:
        raise ValueError(f"s: expected shape (..., 2n), n ≥ 1, got {s.shape}")
    if not np.all(np.isfinite(s)):
        raise ValueError("s: values must be finite")
    return s


def centroid_feature(s):
    """Returns (x̄, ȳ), the centroid of the points s = (x_1, y_1, …, x_n, y_n).

    Args:
        s: (..., 2n) normalised coordinates of n ≥ 1 points.

    Returns:
        (..., 2) the mean of the points' (x, y).

    Raises:
        ValueError: ``s`` not of shape (..., 2n) or not finite.
    """
    s = _points(s)
    return s.reshape(s.shape[:-1] + (-1, 2)).mean(axis=-2)


def centroid_interaction_matrix(s, depths):
    """Returns L of (x̄, ȳ): (..., 2, 6), the mean of the points' L_x (34.12).

    ṡ_g = L v_c for a camera twist v_c = (v, ω) in the camera frame and a static
    scene.

    Args:
        s: (..., 2n) normalised coordinates of n ≥ 1 points.
        depths: (..., n) their depths Z > 0 in the camera frame (or a scalar, or
            anything that broadcasts to (..., n)).

    Raises:
        ValueError: ``s`` not of shape (..., 2n) or not finite; ``depths`` not
            broadcasting to n values per point set, not finite or not > 0.
    """
    s = _points(s)
    n = s.shape[-1] // 2
    Z = np.asarray(depths, dtype=float)
    try:
        shape = np.broadcast_shapes(s.shape[:-1] + (n,), Z.shape)
    except ValueError:
        shape = None
    if shape is None or shape[-1] != n:
        raise ValueError(f"depths: shape {Z.shape} does not match the {n} points of s")
    if not np.all(np.isfinite(Z)) or not np.all(Z > 0.0):
        raise ValueError("depths: values must be finite and > 0")
    s = np.broadcast_to(s, shape[:-1] + (2 * n,))
    Z = np.broadcast_to(Z, shape)
    L = point_interaction_matrix(s, Z)
    return L.reshape(shape[:-1] + (n, 2, 6)).mean(axis=-3)
