"""Tests of the feature families computed from measured image points and depths
(s, Z) — the ``*_from_points`` functions — against the pose-based functions, and of
``with_interaction_mode`` on functions of (s, Z)."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.features.depth_scaled import (
    depth_scaled_features_from_points,
    depth_scaled_pixel_points,
)
from drake_vs.features.feature_set import FeatureSet
from drake_vs.features.lines import (
    line_features,
    polygon_edge_line_features_from_points,
)
from drake_vs.features.moments import moment_features, moment_features_from_points
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.features.polar import polar_features, polar_features_from_points
from drake_vs.features.spherical import (
    spherical_features,
    spherical_features_from_points,
)
from drake_vs.features.stereo import stereo_features_from_points, stereo_point_features
from drake_vs.interaction.analytic import (
    PointInteractionEstimator,
    with_interaction_mode,
)
from fixtures_geometry import P_OP
from fixtures_reference_math import L_points, moved, pose_from_rpy

TOL = 1e-12
K_PIX = np.array([[800.0, 0.0, 320.0], [0.0, 780.0, 240.0], [0.0, 0.0, 1.0]])
X_LR = pose_from_rpy([0.02, -0.14, 0.03], [0.12, 0.005, 0.01])
# A planar, non-convex, anisotropic pentagon (as in test_features_moments).
P_OV = np.array([[-0.12, -0.08, 0.0], [0.15, -0.05, 0.0], [0.1, 0.09, 0.0],
                 [0.0, 0.02, 0.0], [-0.1, 0.1, 0.0]])


# family: (pose-based (X_CO, p, X_CdO), from-points (s, Z, s*, Z*), the target's
# points, whether they return (FeatureSet, flags)); keywords (invalid) pass through.
FAMILIES = {
    "polar": (polar_features, polar_features_from_points, P_OP, True),
    "spherical": (spherical_features, spherical_features_from_points, P_OP, False),
    "depth_scaled": (depth_scaled_pixel_points, depth_scaled_features_from_points,
                     P_OP, False),
    "depth_scaled_pixels": (
        lambda *a, **k: depth_scaled_pixel_points(*a, K=K_PIX, **k),
        lambda *a, **k: depth_scaled_features_from_points(*a, K=K_PIX, **k),
        P_OP, False),
    "stereo": (lambda X, p, Xd, **k: stereo_point_features(X, p, X_LR, Xd, **k),
               lambda *a, **k: stereo_features_from_points(*a, X_LR, **k), P_OP, False),
    "lines": (lambda X, p, Xd, **k: line_features(X, p, np.roll(p, -1, axis=0) - p,
                                                  Xd, **k),
              polygon_edge_line_features_from_points, P_OP, False),
    "moments": (moment_features, moment_features_from_points, P_OV, True),
}


def _random_poses(n, seed):
    """Poses with the target 0.7–1.5 m in front, any roll about the optical axis."""
    rng = np.random.default_rng(seed)
    return [pose_from_rpy([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5),
                           rng.uniform(-np.pi, np.pi)],
                          [rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15),
                           rng.uniform(0.7, 1.5)]) for _ in range(n)]


def _split(result, has_flags):
    return result if has_flags else (result, None)


def _assert_same(a, b, flags_a=None, flags_b=None, tol=TOL):
    for name in FeatureSet._fields:
        npt.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=tol,
                            err_msg=name)
    npt.assert_array_equal(flags_a, flags_b)


@pytest.mark.parametrize("family", FAMILIES)
def test_from_points_equals_the_pose_based_function(family):
    by_pose, by_points, p, has_flags = FAMILIES[family]
    poses = _random_poses(8, 11)
    for X_CO, X_CdO in zip(poses[:4], poses[4:]):
        s, Z = project_points(X_CO, p)
        s_star, Z_star = project_points(X_CdO, p)
        assert Z.min() > 0 and Z_star.min() > 0
        fs, flags = _split(by_points(s, Z, s_star, Z_star), has_flags)
        ref, ref_flags = _split(by_pose(X_CO, p, X_CdO), has_flags)
        _assert_same(fs, ref, flags, ref_flags)
        # No desired view: s* = s, as the pose-based X_CdO = None.
        fs, flags = _split(by_points(s, Z, None, None), has_flags)
        ref, ref_flags = _split(by_pose(X_CO, p, None), has_flags)
        _assert_same(fs, ref, flags, ref_flags)
        npt.assert_array_equal(fs.s_star, fs.s)


def test_from_points_match_the_geometry_of_the_pose():
    # Independent of the wrappers: the values rebuilt from (s, Z) are those of the
    # 3-D points p_C = R p_O + t themselves.
    for X_CO in _random_poses(4, 17):
        p_C = P_OP @ X_CO[:3, :3].T + X_CO[:3, 3]
        s, Z = project_points(X_CO, P_OP)
        npt.assert_allclose(depth_scaled_features_from_points(s, Z, None, None).s,
                            p_C.ravel(), rtol=0, atol=1e-15)
        npt.assert_allclose(
            depth_scaled_features_from_points(s, Z, None, None, K=K_PIX).s,
            (p_C @ K_PIX.T).ravel(), rtol=1e-14)
        npt.assert_allclose(spherical_features_from_points(s, Z, None, None).s,
                            (p_C / np.linalg.norm(p_C, axis=1)[:, None]).ravel(),
                            rtol=0, atol=1e-15)
        p_R = p_C @ np.linalg.inv(X_LR)[:3, :3].T + np.linalg.inv(X_LR)[:3, 3]
        both = np.concatenate([p_C[:, :2] / p_C[:, 2:], p_R[:, :2] / p_R[:, 2:]], 1)
        npt.assert_allclose(stereo_features_from_points(s, Z, None, None, X_LR).s,
                            both.ravel(), rtol=0, atol=1e-14)
        # Edge k's image line holds the images of vertices k and k + 1.
        fs = polygon_edge_line_features_from_points(s, Z, None, None)
        rho, theta = fs.s[0::2], fs.s[1::2]
        for shift in (0, -1):
            xy = np.roll(s.reshape(-1, 2), shift, axis=0)
            npt.assert_allclose(xy[:, 0] * np.cos(theta) + xy[:, 1] * np.sin(theta),
                                rho, rtol=0, atol=1e-14)


@pytest.mark.parametrize("family", FAMILIES)
def test_batches(family):
    by_pose, by_points, p, has_flags = FAMILIES[family]
    poses = _random_poses(5, 12)
    X, X_CdO = np.stack(poses[:4]).reshape(2, 2, 4, 4), poses[4]
    s, Z = project_points(X, p)
    s_star, Z_star = project_points(X_CdO, p)
    assert s.shape == (2, 2, 2 * len(p)) and Z.shape == (2, 2, len(p))
    fs, flags = _split(by_points(s, Z, s_star, Z_star), has_flags)
    ref, ref_flags = _split(by_pose(X, p, X_CdO), has_flags)
    _assert_same(fs, ref, flags, ref_flags)
    assert fs.s.shape[:2] == (2, 2) and fs.L.shape[:2] == (2, 2)
    assert fs.s_star.shape == fs.s.shape
    for i in range(2):
        for j in range(2):
            one, one_flags = _split(by_points(s[i, j], Z[i, j], s_star, Z_star),
                                    has_flags)
            _assert_same(FeatureSet(fs.s[i, j], fs.s_star[i, j], fs.L[i, j]), one,
                         None if flags is None else flags[i, j], one_flags, tol=1e-15)


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("bad_depth", [-0.5, 0.0, np.nan])
def test_a_point_not_measured(family, bad_depth):
    by_pose, by_points, p, has_flags = FAMILIES[family]
    X_CO, X_CdO = _random_poses(2, 13)
    s, Z = project_points(X_CO, p)
    s_star, Z_star = project_points(X_CdO, p)
    s_bad, Z_bad = s.copy(), Z.copy()
    Z_bad[2] = bad_depth
    with pytest.raises(ValueError, match="behind"):
        by_points(s_bad, Z_bad, s_star, Z_star)
    fs, flags = _split(by_points(np.stack([s, s_bad]), np.stack([Z, Z_bad]), s_star,
                                 Z_star, invalid="nan"), has_flags)
    good, good_flags = _split(by_points(s, Z, s_star, Z_star), has_flags)
    _assert_same(FeatureSet(fs.s[0], fs.s_star[0], fs.L[0]), good,
                 None if flags is None else flags[0], good_flags, tol=1e-15)
    assert np.all(np.isnan(fs.s[1])) and np.all(fs.L[1] == 0.0)
    assert np.all(np.isfinite(fs.s_star))
    # The target behind the camera: the same lost view as the pose-based function's,
    # except where that one sees points behind the image plane (the sphere, lines).
    behind = moved(X_CO, [0, 0, 1.0, 0, 0, 0], 3.0)
    s_b, Z_b = project_points(behind, p)
    assert Z_b.max() < 0
    lost, _ = _split(by_points(s_b, Z_b, s_star, Z_star, invalid="nan"), has_flags)
    ref, _ = _split(by_pose(behind, p, X_CdO, invalid="nan"), has_flags)
    assert np.all(np.isnan(lost.s)) and np.all(lost.L == 0.0)
    if family in ("spherical", "lines"):
        assert np.all(np.isfinite(ref.s)) and np.any(ref.L != 0.0)
    else:
        _assert_same(lost, ref)
    # The desired view must be measured; the policy must be one of two.
    with pytest.raises(ValueError, match="desired"):
        by_points(s, Z, s_bad, Z_bad)
    with pytest.raises(ValueError, match="invalid"):
        by_points(s, Z, s_star, Z_star, invalid="ignore")


@pytest.mark.parametrize("family", FAMILIES)
def test_bad_shapes(family):
    _, by_points, p, _ = FAMILIES[family]
    s, Z = project_points(_random_poses(1, 14)[0], p)
    with pytest.raises(ValueError, match="points"):
        by_points(s, Z[:-1], None, None)
    with pytest.raises(ValueError, match="2[Nn]"):
        by_points(s[:-1], Z, None, None)
    with pytest.raises(ValueError, match="s_star"):
        by_points(s, Z, s, None)
    with pytest.raises(ValueError, match="points"):
        by_points(s, Z, s[:-2], Z[:-1])


def test_angles_of_s_star_are_unwrapped():
    # The desired view turned by 3 rad about the optical axis: θ (polar, lines) and
    # α (moments, period π) errors are the wrapped differences.
    X_CO = _random_poses(1, 15)[0]
    X_CdO = moved(X_CO, [0, 0, 0, 0, 0, 1.0], 3.0)
    s, Z = project_points(X_CO, P_OP)
    s_star, Z_star = project_points(X_CdO, P_OP)
    fs, _ = polar_features_from_points(s, Z, s_star, Z_star)
    npt.assert_allclose(fs.error[1::2], 3.0, atol=1e-12)
    fs = polygon_edge_line_features_from_points(s, Z, s_star, Z_star)
    npt.assert_allclose(fs.error[1::2], 3.0, atol=1e-12)
    s, Z = project_points(X_CO, P_OV)
    s_star, Z_star = project_points(X_CdO, P_OV)
    fs, _ = moment_features_from_points(s, Z, s_star, Z_star)
    npt.assert_allclose(fs.error[3], 3.0 - np.pi, atol=1e-12)


def test_stereo_point_behind_the_right_camera_only():
    # A strongly verged right camera; the point is in front of the left one.
    X_LR_side = pose_from_rpy([0.0, -np.pi / 2, 0.0], [1.0, 0.0, 0.0])
    s, Z = np.array([1.5, 0.0]), np.array([1.0])
    with pytest.raises(ValueError, match="behind"):
        stereo_features_from_points(s, Z, None, None, X_LR_side)
    lost = stereo_features_from_points(s, Z, None, None, X_LR_side, invalid="nan")
    assert np.all(np.isnan(lost.s)) and np.all(lost.L == 0.0)
    with pytest.raises(ValueError, match="desired"):
        stereo_features_from_points([0.0, 0.0], [1.0], s, Z, X_LR_side)
    # Right image: X_RL · (xZ, yZ, Z).
    fs = stereo_features_from_points([0.1, -0.2], [2.0], None, None, X_LR)
    P_R = np.linalg.inv(X_LR) @ [0.2, -0.4, 2.0, 1.0]
    npt.assert_allclose(fs.s, [0.1, -0.2, P_R[0] / P_R[2], P_R[1] / P_R[2]],
                        atol=1e-15)


def test_polygon_edge_with_no_image():
    # Two coincident vertices: the edge between them has no line.
    s = np.array([0.1, 0.1, 0.1, 0.1, -0.1, 0.2])
    Z = np.array([1.0, 1.0, 1.2])
    with pytest.raises(ValueError, match="no image"):
        polygon_edge_line_features_from_points(s, Z, None, None)
    lost = polygon_edge_line_features_from_points(s, Z, None, None, invalid="nan")
    assert np.all(np.isnan(lost.s)) and np.all(lost.L == 0.0)
    good = np.array([0.1, 0.1, 0.2, -0.1, -0.1, 0.2])
    with pytest.raises(ValueError, match="desired"):
        polygon_edge_line_features_from_points(good, Z, s, Z)


def _polar_L_reference(s, Z):
    """L of (ρ, θ) by the chain rule on fixtures_reference_math's point rows (34.12):
    L_ρ = (x L_x + y L_y)/ρ, L_θ = (x L_y − y L_x)/ρ²."""
    Lx = L_points(s, Z).reshape(-1, 2, 6)
    x, y = np.asarray(s)[0::2, None], np.asarray(s)[1::2, None]
    rho2 = x * x + y * y
    rows = np.stack([(x * Lx[:, 0] + y * Lx[:, 1]) / np.sqrt(rho2),
                     (x * Lx[:, 1] - y * Lx[:, 0]) / rho2], axis=1)
    return rows.reshape(-1, 6)


@pytest.mark.parametrize("mode", ["current", "desired", "mean"])
def test_with_interaction_mode_on_functions_of_measured_points(mode):
    X_CO, X_CdO = _random_poses(2, 16)
    s, Z = project_points(X_CO, P_OP)
    s_star, Z_star = project_points(X_CdO, P_OP)

    def polar(s_, Z_):
        return polar_features_from_points(s_, Z_, s_star, Z_star)[0]

    L, L_star = _polar_L_reference(s, Z), _polar_L_reference(s_star, Z_star)
    expected = {"current": L, "desired": L_star, "mean": 0.5 * (L + L_star)}[mode]
    fs = with_interaction_mode(polar, mode, s_star, Z_star)(s, Z)
    npt.assert_allclose(fs.L, expected, rtol=0, atol=1e-12)
    npt.assert_array_equal(fs.s, polar(s, Z).s)
    npt.assert_array_equal(fs.s_star, polar(s, Z).s_star)

    # Plain image points: the (s, Z) estimator, written independently.
    def points(s_, Z_):
        return FeatureSet(s=s_, s_star=s_star, L=point_interaction_matrix(s_, Z_))

    npt.assert_allclose(with_interaction_mode(points, mode, s_star, Z_star)(s, Z).L,
                        PointInteractionEstimator(mode, s_star, Z_star)(s, Z),
                        atol=1e-15)
    # One goal argument (the desired pose) still works, keywords pass through.
    by_pose = with_interaction_mode(
        lambda X, invalid="raise": polar_features(X, P_OP, X_CdO, invalid=invalid)[0],
        mode, X_CdO)
    npt.assert_allclose(by_pose(X_CO, invalid="nan").L, expected, rtol=0, atol=1e-12)


def test_with_interaction_mode_goal_arguments():
    def points(s_, Z_):
        return FeatureSet(s=s_, s_star=s_, L=point_interaction_matrix(s_, Z_))

    assert with_interaction_mode(points, "current") is points
    for mode in ("desired", "mean"):
        with pytest.raises(ValueError, match="goal"):
            with_interaction_mode(points, mode)
    with pytest.raises(ValueError, match="interaction mode"):
        with_interaction_mode(points, "median", [0.1, 0.2], [1.0])
