"""Image-point features: values and the interaction matrix L_x of (34.12).

A set of N points is the feature vector s = (x_1, y_1, …, x_N, y_N) in normalised
coordinates, and L_x stacks the 2×6 matrices of the points row pair by row pair,
the order ViSP uses. Everything broadcasts over leading batch axes.

``measured_points``, ``desired_points`` and ``points_from_image`` take measured
points and depths (s, Z), as a detector gives them: every feature family's
``*_from_points`` function starts from them.
"""

import numpy as np


def project_points(X_CO, p_OP):
    """Projects the target points through a perspective camera.

    Args:
        X_CO: (..., 4, 4) pose of the object frame O in the camera frame C.
        p_OP: (N, 3) points of the target, in O.

    Returns:
        s: (..., 2N) normalised coordinates (x_1, y_1, …), x = X/Z, y = Y/Z.
        Z: (..., N) depth of each point in C. Where Z ≤ 0 the point is behind the
        camera and its s entries are set to 0 (never inf or NaN); test Z.
    """
    X_CO = np.asarray(X_CO, dtype=float)
    p_OP = np.asarray(p_OP, dtype=float)
    if X_CO.ndim == 2:  # Unbatched: the same products, without the batch indexing.
        p_CP = p_OP @ X_CO[:3, :3].T + X_CO[:3, 3]
        Z = p_CP[:, 2]
        if Z.min() > 0.0:  # All in front: the common case.
            return (p_CP[:, :2] / Z[:, None]).ravel(), Z
    else:
        p_CP = p_OP @ np.swapaxes(X_CO[..., :3, :3], -1, -2) + X_CO[..., None, :3, 3]
        Z = p_CP[..., 2]
    in_front = Z > 0.0
    safe_Z = np.where(in_front, Z, 1.0)
    xy = np.where(in_front[..., None], p_CP[..., :2] / safe_Z[..., None], 0.0)
    return xy.reshape(xy.shape[:-2] + (-1,)), Z


def point_interaction_matrix(s, Z):
    """Returns L_x (34.12) stacked for N points: shape (..., 2N, 6).

    Args:
        s: (..., 2N) normalised coordinates (x_1, y_1, …).
        Z: (..., N) depths, or a scalar used for every point.

    Rows 2i and 2i+1 are
    [−1/Z, 0, x/Z, xy, −(1 + x²), y] and [0, −1/Z, y/Z, 1 + y², −xy, −x].
    """
    s = np.asarray(s, dtype=float)
    if s.ndim == 1:  # Unbatched fast path: the same rows, in scalars.
        n = s.size // 2
        depths = [float(Z)] * n if np.ndim(Z) == 0 else np.asarray(Z, dtype=float).tolist()
        values = s.tolist()
        entries = []  # Row-major, flat: numpy converts one flat list fastest.
        for i in range(n):
            x, y, iz = values[2 * i], values[2 * i + 1], 1.0 / depths[i]
            entries += (-iz, 0.0, x * iz, x * y, -(1.0 + x * x), y,
                        0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x)
        return np.array(entries).reshape(2 * n, 6)
    xy = s.reshape(s.shape[:-1] + (-1, 2))
    x = xy[..., 0]
    y = xy[..., 1]
    inv_Z = 1.0 / np.broadcast_to(np.asarray(Z, dtype=float), x.shape)
    L = np.zeros(x.shape + (2, 6))
    L[..., 0, 0] = -inv_Z
    L[..., 0, 2] = x * inv_Z
    L[..., 0, 3] = x * y
    L[..., 0, 4] = -(1.0 + x * x)
    L[..., 0, 5] = y
    L[..., 1, 1] = -inv_Z
    L[..., 1, 2] = y * inv_Z
    L[..., 1, 3] = 1.0 + y * y
    L[..., 1, 4] = -x * y
    L[..., 1, 5] = -x
    return L.reshape(x.shape[:-1] + (-1, 6))


def measured_points(s, Z):
    """Checks measured image points and their depths, as a detector gives them.

    Args:
        s: (..., 2N) normalised coordinates (x_1, y_1, …), N ≥ 1.
        Z: (..., N) depths (or anything that broadcasts to it).

    Returns:
        s: (..., 2N) and Z: (..., N), broadcast to one batch shape, with stand-ins
        s = 0, Z = 1 where a point is not measured (which keep every feature's
        arithmetic finite; the feature functions mark those views lost).
        seen: (..., N) bool, True where the point is measured: Z > 0, and x, y and
        Z finite.

    Raises:
        ValueError: a bad shape.
    """
    s = np.asarray(s, dtype=float)
    if s.ndim < 1 or s.shape[-1] % 2 != 0 or s.shape[-1] == 0:
        raise ValueError(f"s must have shape (..., 2N), N ≥ 1, got {s.shape}")
    n = s.shape[-1] // 2
    Z = np.asarray(Z, dtype=float)
    if s.ndim == 1 and Z.shape == (n,) and Z.min() > 0.0 and np.isfinite(
            s.sum() + Z.sum()):  # Unbatched, all measured: the common case.
        return s, Z, np.ones(n, dtype=bool)
    try:
        shape = np.broadcast_shapes(s.shape[:-1] + (n,), Z.shape)
    except ValueError:
        shape = None
    if shape is None or shape[-1] != n:
        raise ValueError(f"Z of shape {Z.shape} does not match {n} points") from None
    xy = np.broadcast_to(s.reshape(s.shape[:-1] + (n, 2)), shape + (2,))
    Z = np.broadcast_to(Z, shape)
    seen = np.isfinite(Z) & (Z > 0.0) & np.all(np.isfinite(xy), axis=-1)
    xy = np.where(seen[..., None], xy, 0.0)
    return xy.reshape(shape[:-1] + (2 * n,)), np.where(seen, Z, 1.0), seen


def desired_points(s_star, Z_star, n, message):
    """Checks the desired view's points (s*, Z*): (..., 2n) and (..., n), every
    point measured (Z* > 0, finite); raises ValueError(``message``) otherwise."""
    if s_star is None or Z_star is None:
        raise ValueError("give both s_star and Z_star (or neither: s* = s)")
    s_star, Z_star, seen = measured_points(s_star, Z_star)
    if s_star.shape[-1] != 2 * n:
        raise ValueError(f"s_star has {s_star.shape[-1] // 2} points, s has {n}")
    if not np.all(seen):
        raise ValueError(message)
    return s_star, Z_star


def points_from_image(s, Z):
    """Returns the points P = (xZ, yZ, Z) in the camera frame, shape (..., N, 3),
    of image points s (..., 2N) at depths Z (..., N)."""
    s = np.asarray(s, dtype=float)
    Z = np.asarray(Z, dtype=float)
    xy = s.reshape(s.shape[:-1] + (-1, 2))
    return np.concatenate([xy * Z[..., None], Z[..., None]], axis=-1)
