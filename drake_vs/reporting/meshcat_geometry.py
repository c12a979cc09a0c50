"""Geometry drawn in Meshcat (plain numpy): a camera's viewing frustum and a tube
along a polyline."""

import numpy as np

from drake_vs.camera_model import PinholeCamera


def frustum_corners(camera: PinholeCamera, depth: float) -> np.ndarray:
    """The image corners' rays cut at Z = ``depth``, in the camera frame (3×4).

    The corners are the outer pixel borders (u = −0.5 or width − 0.5, v = −0.5 or
    height − 0.5, as in ``PinholeCamera.contains_normalized``), in the order
    top-left, top-right, bottom-right, bottom-left (+X right, +Y down).
    """
    u = (-0.5, camera.width - 0.5)
    v = (-0.5, camera.height - 0.5)
    uv = np.array([(u[0], v[0]), (u[1], v[0]), (u[1], v[1]), (u[0], v[1])])
    return depth * np.vstack([camera.pixel_to_normalized(uv).T, np.ones(4)])


def tube_mesh(points, radius, sides=8):
    """A tube of ``radius`` around the polyline ``points`` (3×N), for Meshcat, whose
    lines are drawn 1 px wide whatever their width.

    Consecutive points closer than 1e-6 m are merged. Returns (vertices 3×(sides·M),
    faces 3×(2·sides·(M−1)) int32) for the M points kept; M < 2 gives empty arrays.
    """
    points = np.asarray(points, dtype=float).reshape(3, -1).T
    keep = [0] if len(points) else []
    for i in range(1, len(points)):
        if np.linalg.norm(points[i] - points[keep[-1]]) > 1e-6:
            keep.append(i)
    points = points[keep]
    m = len(points)
    if m < 2:
        return np.zeros((3, 0)), np.zeros((3, 0), dtype=np.int32)
    segments = np.diff(points, axis=0)
    segments /= np.linalg.norm(segments, axis=1, keepdims=True)
    tangents = np.vstack([segments[:1], segments[:-1] + segments[1:], segments[-1:]])
    tangents /= np.maximum(np.linalg.norm(tangents, axis=1, keepdims=True), 1e-12)
    angles = 2 * np.pi * np.arange(sides) / sides
    rings = []
    normal = None
    for p, t in zip(points, tangents):
        # Carry the previous ring's normal along (no twist), re-orthogonalised.
        seed = normal if normal is not None else np.eye(3)[np.argmin(np.abs(t))]
        normal = seed - (seed @ t) * t
        if np.linalg.norm(normal) < 1e-9:
            normal = np.eye(3)[np.argmin(np.abs(t))] - t * t[np.argmin(np.abs(t))]
        normal /= np.linalg.norm(normal)
        binormal = np.cross(t, normal)
        rings.append(p + radius * (np.outer(np.cos(angles), normal)
                                   + np.outer(np.sin(angles), binormal)))
    vertices = np.vstack(rings).T
    i, j = np.meshgrid(np.arange(m - 1), np.arange(sides), indexing="ij")
    a, b = i * sides + j, i * sides + (j + 1) % sides
    faces = np.concatenate([np.stack([a, b, a + sides], -1).reshape(-1, 3),
                            np.stack([b, b + sides, a + sides], -1).reshape(-1, 3)])
    return vertices, faces.T.astype(np.int32)
