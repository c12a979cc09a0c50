"""Tests of drake_vs.features.lines: image lines (ρ, θ) and segments."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.features.lines import (
    line_features,
    line_from_planes,
    line_interaction_matrix,
    line_plane,
    lines_in_camera,
    project_lines,
    segment_features,
    segment_from_endpoints,
    segment_interaction_matrix,
)
from drake_vs.features.points import project_points
from fixtures_geometry import POSES, TWISTS
from fixtures_reference_math import moved, pose_from_rpy, twist_derivative

# Lines in the object frame: point and direction. The edges of a box, roughly.
P_OL = np.array([[0.0, -0.1, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.05],
                 [-0.1, 0.0, 0.0], [0.05, 0.05, 0.1]])
U_OL = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.2, 0.0],
                 [0.1, -1.0, 0.3], [0.3, 0.4, -1.0]])


def _wrapped(d, index, period):
    d = d.copy()
    d[..., index::period] = (d[..., index::period] + np.pi) % (2 * np.pi) - np.pi
    return d


def _lines(X_CO):
    s, ok = project_lines(*lines_in_camera(X_CO, P_OL, U_OL))
    assert ok.all()
    return s


def test_line_interaction_matrix_finite_differences():
    for X_CO in POSES:
        fs = line_features(X_CO, P_OL, U_OL)
        for v_c in TWISTS:
            d = twist_derivative(_lines, X_CO, v_c,
                                 difference=lambda a, b: _wrapped(a - b, 1, 2))
            npt.assert_allclose(d, fs.L @ v_c, rtol=1e-6, atol=1e-7)


def test_image_line_contains_the_projected_points():
    X_CO = POSES[1]
    s = _lines(X_CO)
    for i, (p, u) in enumerate(zip(P_OL, U_OL)):
        xy, _ = project_points(X_CO, np.array([p, p + 0.3 * u, p - 0.2 * u]))
        rho, theta = s[2 * i], s[2 * i + 1]
        npt.assert_allclose(xy[0::2] * np.cos(theta) + xy[1::2] * np.sin(theta), rho,
                            atol=1e-14)


def test_any_plane_through_the_line_gives_the_same_L():
    p_C, u_C = lines_in_camera(POSES[0], P_OL, U_OL)
    s, _ = project_lines(p_C, u_C)
    L = line_interaction_matrix(s, line_plane(p_C, u_C))
    # Another plane: normal ⊥ u, through p, not through the centre.
    m = np.cross(u_C, [0.3, -0.5, 0.8])
    other = np.concatenate([m, -(m * p_C).sum(-1, keepdims=True)], axis=-1)
    npt.assert_allclose(line_interaction_matrix(s, other), L, atol=1e-12)
    # line_from_planes recovers the line from those two planes.
    p, u = line_from_planes(line_plane(p_C, u_C), other)
    npt.assert_allclose(np.cross(u, u_C), 0.0, atol=1e-12)
    npt.assert_allclose(np.cross(p - p_C, u_C), 0.0, atol=1e-12)
    s2, _ = project_lines(p, u * np.sign((u * u_C).sum(-1, keepdims=True)))
    npt.assert_allclose(s2, s, atol=1e-12)


def test_orientation_and_rotation_about_optical_axis():
    p_C, u_C = lines_in_camera(POSES[0], P_OL, U_OL)
    s, _ = project_lines(p_C, u_C)
    r, _ = project_lines(p_C, -u_C)
    npt.assert_allclose(r[0::2], -s[0::2], atol=1e-15)
    npt.assert_allclose(_wrapped(r - s, 1, 2)[1::2], np.pi * np.sign(_wrapped(r - s, 1, 2)
                                                                      [1::2]), atol=1e-14)
    # ω_z: θ̇ = −ω_z, ρ̇ = 0, exactly, for any rotation.
    d = _wrapped(_lines(moved(POSES[0], [0, 0, 0, 0, 0, 1.0], 0.7)) - _lines(POSES[0]),
                 1, 2)
    npt.assert_allclose(d[0::2], 0.0, atol=1e-13)
    npt.assert_allclose(d[1::2], -0.7, atol=1e-13)


def test_line_features_wrap_batch_and_degenerate():
    X_CdO = moved(POSES[0], [0, 0, 0, 0, 0, 1.0], 3.0)
    fs = line_features(POSES[0], P_OL, U_OL, X_CdO)
    npt.assert_allclose(fs.error[1::2], 3.0, atol=1e-12)
    fb = line_features(np.stack(POSES), P_OL, U_OL, X_CdO)
    assert fb.L.shape == (3, 10, 6)
    npt.assert_allclose(fb.L[0], fs.L, atol=1e-15)
    npt.assert_allclose(fb.error[0], fs.error, atol=1e-15)
    # A line through the centre: no image.
    through = np.array([[0.2, 0.4, 2.0]]), np.array([[0.1, 0.2, 1.0]])
    s, ok = project_lines(*through)
    assert not ok[0] and np.all(np.isfinite(s))
    with pytest.raises(ValueError, match="no image"):
        line_features(np.eye(4), *through)
    lost = line_features(np.eye(4), *through, invalid="nan")
    assert np.all(np.isnan(lost.s)) and np.all(lost.L == 0.0)
    # A line in the plane Z = 0 projects to the line at infinity.
    assert not project_lines([[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])[1][0]


def test_line_bad_input():
    with pytest.raises(ValueError, match="D != 0"):
        line_interaction_matrix([0.1, 0.2], [[1.0, 0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="planes"):
        line_interaction_matrix([0.1, 0.2], [1.0, 0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="parallel"):
        line_from_planes([0, 0, 1.0, -1.0], [0, 0, 2.0, -3.0])
    with pytest.raises(ValueError, match="centre"):
        line_plane([0.0, 0.0, 2.0], [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="expected"):
        lines_in_camera(np.eye(4), P_OL, U_OL[:2])


P_OA = P_OL - 0.1 * U_OL
P_OB = P_OL + 0.15 * U_OL


def _segments(X_CO):
    ends, _ = project_points(X_CO, np.stack([P_OA, P_OB], axis=1).reshape(-1, 3))
    return segment_from_endpoints(ends)


def test_segment_interaction_matrix_finite_differences():
    for X_CO in POSES:
        fs = segment_features(X_CO, P_OA, P_OB)
        assert fs.L.shape == (20, 6)
        for v_c in TWISTS:
            d = twist_derivative(_segments, X_CO, v_c,
                                 difference=lambda a, b: _wrapped(a - b, 3, 4))
            npt.assert_allclose(d, fs.L @ v_c, rtol=1e-6, atol=1e-7)


def test_segment_values_and_properties():
    f = segment_from_endpoints([0.0, 0.0, 0.3, 0.4, 0.1, 0.1, -0.1, 0.1])
    npt.assert_allclose(f, [0.15, 0.2, 0.5, np.arctan2(0.4, 0.3), 0.0, 0.1, 0.2, np.pi],
                        atol=1e-15)
    # ω_z turns α by −ω_z t and keeps the length.
    s0 = _segments(POSES[1])
    d = _wrapped(_segments(moved(POSES[1], [0, 0, 0, 0, 0, 1.0], 0.5)) - s0, 3, 4)
    npt.assert_allclose(d[2::4], 0.0, atol=1e-13)
    npt.assert_allclose(d[3::4], -0.5, atol=1e-13)
    # Wrap-around of α in the error.
    fs = segment_features(POSES[1], P_OA, P_OB,
                          moved(POSES[1], [0, 0, 0, 0, 0, 1.0], -3.0))
    npt.assert_allclose(fs.error[3::4], -3.0, atol=1e-12)


def test_segment_bad_input():
    with pytest.raises(ValueError, match="zero length"):
        segment_interaction_matrix([0.1, 0.1, 0.1, 0.1], 1.0)
    with pytest.raises(ValueError, match="Z"):
        segment_interaction_matrix([0.1, 0.1, 0.2, 0.1], [1.0, -1.0])
    with pytest.raises(ValueError, match="4N"):
        segment_from_endpoints([0.1, 0.1, 0.2])
    behind = pose_from_rpy([0, 0, 0], [0, 0, -1.0])
    with pytest.raises(ValueError, match="behind"):
        segment_features(behind, P_OA, P_OB)
    lost = segment_features(np.stack([POSES[0], behind]), P_OA, P_OB, invalid="nan")
    assert np.all(np.isfinite(lost.s[0])) and np.all(np.isnan(lost.s[1]))
