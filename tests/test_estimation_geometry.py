"""Synthetic ground truth for the drake_vs.estimation tests: random camera poses
looking at a target, plain pinhole projection, plane parameters, rotation errors.

Written independently of the library (only numpy); the tests at the bottom check
these helpers themselves.
"""

import numpy as np
import numpy.testing as npt

from drake_vs.features.points import project_points
from drake_vs.scenes.arm import TARGET_POINTS_O

F_PX = 580.0  # A typical focal length, to convert pixels to normalised units.


def rotation_from_quaternion(q):
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def random_rotation(rng):
    return rotation_from_quaternion(rng.normal(size=4))


def axis_angle(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return rotation_from_quaternion(np.concatenate([[np.cos(angle / 2)],
                                                    np.sin(angle / 2) * axis]))


def pose(R, p):
    X = np.eye(4)
    X[:3, :3] = R
    X[:3, 3] = p
    return X


def inverse(X):
    return pose(X[:3, :3].T, -X[:3, :3].T @ X[:3, 3])


def look_at(rng, *, distance=(0.5, 1.0), max_tilt_deg=60.0, aim_spread=0.03):
    """X_CO of a camera on the +z side of O, at a random distance from O's
    origin, its view direction tilted up to max_tilt from −z_O, aimed near the
    origin, rolled by any angle about its optical axis."""
    tilt = np.radians(max_tilt_deg) * np.sqrt(rng.uniform())
    azimuth = rng.uniform(-np.pi, np.pi)
    direction = np.array([np.sin(tilt) * np.cos(azimuth),
                          np.sin(tilt) * np.sin(azimuth), np.cos(tilt)])
    p_OC = rng.uniform(*distance) * direction
    aim = rng.uniform(-aim_spread, aim_spread, 3) * [1, 1, 0]
    z = (aim - p_OC) / np.linalg.norm(aim - p_OC)
    x = np.cross(z, rng.normal(size=3))
    x /= np.linalg.norm(x)
    R_OC = np.column_stack([x, np.cross(z, x), z])
    return inverse(pose(R_OC, p_OC))


def project(X_CO, p_OP):
    """Returns (s (n, 2), Z (n,)) of the points p_OP seen from X_CO."""
    p_CP = p_OP @ X_CO[:3, :3].T + X_CO[:3, 3]
    return p_CP[:, :2] / p_CP[:, 2:], p_CP[:, 2]


def rotation_error_deg(R_a, R_b):
    """The angle of R_aᵀ R_b, from ‖R_a − R_b‖_F = 2√2 sin(θ/2) (arccos of the
    trace would lose the small angles)."""
    half = np.linalg.norm(R_a - R_b) / (2.0 * np.sqrt(2.0))
    return float(np.degrees(2.0 * np.arcsin(min(half, 1.0))))


def plane_in_camera(X_CO, q_O, m_O):
    """(n, d) of the plane through q_O with normal m_O, in the camera frame,
    oriented so that nᵀ p = d > 0 on the plane."""
    n = X_CO[:3, :3] @ m_O
    d = n @ (X_CO[:3, :3] @ q_O + X_CO[:3, 3])
    return (n, d) if d > 0 else (-n, -d)


def planar_points(rng, count, *, half_size=0.12):
    """``count`` random points of a plane through O, tilted up to ~35° from z=0;
    returns (points, a point of the plane, its normal), all in O."""
    m = np.array([0.0, 0.0, 1.0]) + rng.uniform(-0.5, 0.5, 3) * [1, 1, 0]
    m /= np.linalg.norm(m)
    u = np.cross(m, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(m, u)
    ab = rng.uniform(-half_size, half_size, (count, 2))
    return ab[:, :1] * u + ab[:, 1:] * v, np.zeros(3), m


def box_points(rng, count, *, half_size=0.12):
    return rng.uniform(-half_size, half_size, (count, 3))


def test_project_matches_library_projection():
    rng = np.random.default_rng(1)
    for _ in range(5):
        X_CO = look_at(rng)
        s, Z = project(X_CO, TARGET_POINTS_O)
        s_lib, Z_lib = project_points(X_CO, TARGET_POINTS_O)
        npt.assert_allclose(s.ravel(), s_lib, atol=1e-14)
        npt.assert_allclose(Z, Z_lib, atol=1e-14)


def test_look_at_poses_see_the_target():
    rng = np.random.default_rng(2)
    for _ in range(50):
        X_CO = look_at(rng)
        npt.assert_allclose(X_CO[:3, :3] @ X_CO[:3, :3].T, np.eye(3), atol=1e-12)
        assert np.linalg.det(X_CO[:3, :3]) > 0.0
        s, Z = project(X_CO, TARGET_POINTS_O)
        assert np.all(Z > 0.3) and np.all(np.abs(s) < 0.6)


def test_plane_in_camera_contains_the_points():
    rng = np.random.default_rng(3)
    points, q, m = planar_points(rng, 8)
    X_CO = look_at(rng)
    n, d = plane_in_camera(X_CO, q, m)
    p_CP = points @ X_CO[:3, :3].T + X_CO[:3, 3]
    npt.assert_allclose(p_CP @ n, d, atol=1e-14)
    assert d > 0.0 and abs(np.linalg.norm(n) - 1.0) < 1e-14


def test_rotation_error_is_the_angle_between_rotations():
    R = axis_angle([1.0, -2.0, 0.5], 0.3)
    for angle in (1e-9, 0.7, 3.0):
        R_b = R @ axis_angle([0.2, 0.1, 1.0], angle)
        assert abs(rotation_error_deg(R, R_b) - np.degrees(angle)) < 1e-9
    npt.assert_allclose(random_rotation(np.random.default_rng(4)).T
                        @ random_rotation(np.random.default_rng(4)), np.eye(3),
                        atol=1e-14)
