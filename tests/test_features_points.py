"""Tests of drake_vs.features.points: projection and L_x (34.12)."""

import numpy as np
import numpy.testing as npt

from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.spatial import inverse_pose, se3_exp
from fixtures_geometry import P_OP
from fixtures_geometry import POSES as FEATURE_POSES
from fixtures_reference_math import pose_from_rpy

# The feature tests' poses, and one facing the target square on.
POSES = [
    *FEATURE_POSES[:2],
    pose_from_rpy([0.0, 0.0, 0.0], [0.0, 0.0, 0.5]),
    FEATURE_POSES[2],
]


def _project_reference(X_CO, p_OP):
    s = []
    Z = []
    for p in p_OP:
        R = X_CO[:3, :3]
        t = X_CO[:3, 3]
        X, Y, Zi = [sum(R[i, j] * p[j] for j in range(3)) + t[i] for i in range(3)]
        s += [X / Zi, Y / Zi]
        Z.append(Zi)
    return np.array(s), np.array(Z)


def test_project_points_against_explicit_loop_batched():
    X = np.stack(POSES)
    s, Z = project_points(X, P_OP)
    assert s.shape == (len(POSES), 2 * len(P_OP))
    assert Z.shape == (len(POSES), len(P_OP))
    for i, X_CO in enumerate(POSES):
        s_ref, Z_ref = _project_reference(X_CO, P_OP)
        npt.assert_allclose(s[i], s_ref, atol=1e-14)
        npt.assert_allclose(Z[i], Z_ref, atol=1e-14)
        s1, Z1 = project_points(X_CO, P_OP)
        npt.assert_allclose(s1, s_ref, atol=1e-14)
    # (2, 2, 4, 4) batches too.
    s4, _ = project_points(X.reshape(2, 2, 4, 4), P_OP)
    npt.assert_allclose(s4.reshape(s.shape), s, atol=0)


def _moved(X_CO, v_c, dt):
    """X_CO after the camera moves with body twist v_c for dt."""
    return inverse_pose(se3_exp(v_c, dt)) @ X_CO


def test_point_interaction_matrix_finite_differences():
    h = 1e-6
    rng = np.random.default_rng(0)
    for X_CO in POSES:
        s, Z = project_points(X_CO, P_OP)
        assert np.all(Z > 0)
        L = point_interaction_matrix(s, Z)
        assert L.shape == (2 * len(P_OP), 6)
        twists = list(np.eye(6)) + [rng.normal(size=6)]
        for v_c in twists:
            s_plus, _ = project_points(_moved(X_CO, v_c, h), P_OP)
            s_minus, _ = project_points(_moved(X_CO, v_c, -h), P_OP)
            npt.assert_allclose((s_plus - s_minus) / (2 * h), L @ v_c, atol=1e-6)


def test_point_interaction_matrix_known_rows():
    # A point on the optical axis at depth 2: x = y = 0.
    L = point_interaction_matrix(np.zeros(2), 2.0)
    npt.assert_allclose(L, [[-0.5, 0, 0, 0, -1, 0], [0, -0.5, 0, 1, 0, 0]], atol=0)


def test_point_interaction_matrix_shapes_and_broadcast():
    rng = np.random.default_rng(1)
    s = rng.normal(scale=0.3, size=(3, 8))
    Z = rng.uniform(0.5, 2.0, size=(3, 4))
    L = point_interaction_matrix(s, Z)
    assert L.shape == (3, 8, 6)
    for b in range(3):
        npt.assert_array_equal(L[b], point_interaction_matrix(s[b], Z[b]))
    # Scalar depth broadcast to every point.
    L_scalar = point_interaction_matrix(s, 1.5)
    npt.assert_array_equal(L_scalar, point_interaction_matrix(s, np.full((3, 4), 1.5)))
    # Each point's row pair depends only on that point.
    s2 = s.copy()
    s2[:, 2:4] += 0.1
    L2 = point_interaction_matrix(s2, Z)
    npt.assert_array_equal(L2[:, :2], L[:, :2])
    npt.assert_array_equal(L2[:, 4:], L[:, 4:])
    assert not np.allclose(L2[:, 2:4], L[:, 2:4])


def test_points_behind_camera():
    X_CO = pose_from_rpy([0.0, 0.0, 0.0], [0.0, 0.0, -1.0])
    with np.errstate(all="raise"):
        s, Z = project_points(X_CO, P_OP)
    assert np.all(Z <= 0)
    assert np.all(np.isfinite(s))
    npt.assert_array_equal(s, 0.0)
    # Mixed: a point exactly at Z = 0, one behind, one in front.
    p = np.array([[0.1, 0.2, 0.0], [0.1, 0.2, -0.5], [0.1, 0.2, 0.5]])
    s, Z = project_points(np.eye(4), p)
    npt.assert_array_equal(Z, [0.0, -0.5, 0.5])
    npt.assert_array_equal(s[:4], 0.0)
    npt.assert_allclose(s[4:], [0.2, 0.4], atol=1e-15)
