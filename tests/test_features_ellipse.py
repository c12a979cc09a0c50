"""Tests of drake_vs.features.ellipse: the image of a circle (34.2.7), its features
s = (x_g, y_g, n20, n11, n02), their interaction matrix and the projection of the
circle's centre. The references: moments of the densely sampled projected rim
(Green's theorem on its polygon), central differences of the closed form under
camera twists, and the projected centre."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.camera_model import PinholeCamera
from drake_vs.features.ellipse import (
    circle_centre_projection,
    circle_image_conic,
    circle_plane,
    conic_from_ellipse,
    ellipse_features,
    ellipse_features_from_conic,
    ellipse_features_from_mask,
    ellipse_features_from_contour,
    ellipse_interaction_matrix,
)
from drake_vs.features.moments import polygon_moments
from drake_vs.features.points import project_points
from fixtures_reference_math import pose_from_rpy, twist_derivative

# (X_CO, radius, centre p_OS, normal n_O): fronto-parallel on the axis, tilted 40°
# off the axis, steep (65°) and near, and a circle off O's origin in a plane
# that is not O's z = 0.
CIRCLES = [
    (pose_from_rpy([np.pi, 0.0, 0.0], [0.0, 0.0, 0.6]), 0.02, [0, 0, 0], [0, 0, 1]),
    (pose_from_rpy([np.pi + 0.7, 0.1, 0.3], [0.05, -0.03, 0.6]), 0.02, [0, 0, 0],
     [0, 0, 1]),
    (pose_from_rpy([np.pi - 1.13, -0.2, 1.0], [-0.04, 0.06, 0.35]), 0.05, [0, 0, 0],
     [0, 0, 1]),
    (pose_from_rpy([2.8, 0.3, -0.4], [0.02, 0.01, 0.8]), 0.03, [0.1, -0.1, 0.02],
     [0.2, -0.1, 1.0]),
]
IDS = ["frontal", "tilted_40", "steep_near", "off_origin"]


def _rim(X_CO, radius, p_OS, n_O, count):
    """count points of the circle, in O, and their image points."""
    n = np.asarray(n_O, float) / np.linalg.norm(n_O)
    e1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    t = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
    p_OP = np.asarray(p_OS, float) + radius * (np.outer(np.cos(t), e1)
                                               + np.outer(np.sin(t), e2))
    s, Z = project_points(X_CO, p_OP)
    assert np.all(Z > 0)
    return p_OP, s.reshape(-1, 2), Z


def _features_of_moments(m):
    x_g, y_g = m[1] / m[0], m[2] / m[0]
    return np.array([x_g, y_g, m[3] / m[0] - x_g * x_g, m[4] / m[0] - x_g * y_g,
                     m[5] / m[0] - y_g * y_g])


@pytest.mark.parametrize("circle", CIRCLES, ids=IDS)
def test_closed_form_matches_the_moments_of_the_projected_rim(circle):
    s, _ = ellipse_features(*circle)
    _, xy, _ = _rim(*circle, count=20000)
    # A 20000-gon inscribed in the ellipse: its moments differ by O(1/count²).
    reference = _features_of_moments(polygon_moments(xy.ravel()))
    npt.assert_allclose(s[:2], reference[:2], rtol=0, atol=1e-9)
    npt.assert_allclose(s[2:], reference[2:], rtol=1e-6,
                        atol=1e-6 * np.abs(reference[2:]).max())
    # Every rim point is on the conic.
    Q = circle_image_conic(*circle)
    m = np.column_stack([xy, np.ones(len(xy))])
    assert np.abs(np.einsum("ni,ij,nj->n", m, Q, m)).max() < 1e-12 * np.abs(Q).max()


@pytest.mark.parametrize("circle", CIRCLES, ids=IDS)
def test_plane_gives_the_inverse_depth_of_the_rim(circle):
    _, plane = ellipse_features(*circle)
    _, xy, Z = _rim(*circle, count=12)
    npt.assert_allclose(xy @ plane[:2] + plane[2], 1.0 / Z, rtol=1e-12)


@pytest.mark.parametrize("circle", CIRCLES, ids=IDS)
def test_fit_to_rim_points_and_the_conic_round_trip(circle):
    s, _ = ellipse_features(*circle)
    _, xy, _ = _rim(*circle, count=9)
    npt.assert_allclose(ellipse_features_from_contour(xy), s, rtol=1e-8,
                        atol=1e-12)
    npt.assert_allclose(ellipse_features_from_conic(conic_from_ellipse(s)), s,
                        rtol=1e-10, atol=1e-15)


def test_mask_moments_of_a_rasterised_ellipse():
    """The mask of the pixels whose centres are inside the ellipse: its moments
    are those of the ellipse up to the grid's digitisation (about 10⁴ px)."""
    camera = PinholeCamera(width=640, height=480, focal_x=1500.0, focal_y=1400.0,
                           center_x=320.0, center_y=240.0)
    X_CO, radius, p_OS, n_O = CIRCLES[1]
    s, _ = ellipse_features(X_CO, 0.03, p_OS, n_O)
    Q = circle_image_conic(X_CO, 0.03, p_OS, n_O)
    v, u = np.mgrid[0:480, 0:640].astype(float)
    xy = camera.pixel_to_normalized(np.stack([u, v], axis=-1))
    m = np.concatenate([xy, np.ones(xy.shape[:2] + (1,))], axis=-1)
    inside = np.einsum("hwi,ij,hwj->hw", m, Q, m) < 0.0
    assert 5000 < inside.sum() < 20000
    measured = ellipse_features_from_mask(inside.astype(np.uint8), camera)
    npt.assert_allclose(measured[:2] * [camera.focal_x, camera.focal_y],
                        s[:2] * [camera.focal_x, camera.focal_y], atol=0.02)  # px
    npt.assert_allclose(measured[2:], s[2:], rtol=0, atol=0.002 * s[2:].max())


@pytest.mark.parametrize("circle", CIRCLES, ids=IDS)
def test_interaction_matrix_matches_finite_differences(circle):
    X_CO, radius, p_OS, n_O = circle
    s, plane = ellipse_features(X_CO, radius, p_OS, n_O)
    L = ellipse_interaction_matrix(s, plane)
    assert L.shape == (5, 6)

    def features(X):
        return ellipse_features(X, radius, p_OS, n_O)[0]

    L_fd = np.column_stack([twist_derivative(features, X_CO, e) for e in np.eye(6)])
    for row, row_fd in zip(L, L_fd):
        npt.assert_allclose(row, row_fd, rtol=0, atol=1e-6 * np.abs(row_fd).max())
    # A random twist: the matrix is linear in it.
    v = np.random.default_rng(3).normal(size=6)
    npt.assert_allclose(L @ v, twist_derivative(features, X_CO, v), rtol=1e-6,
                        atol=1e-6 * np.abs(L_fd).max())


def test_small_circle_centre_moves_as_a_point():
    """R → 0: the ellipse's centre rows tend to the point's L_x of (34.12)."""
    X_CO = CIRCLES[1][0]
    s, plane = ellipse_features(X_CO, 1e-5)
    (x, y), Z = s[:2], X_CO[2, 3]
    L_point = np.array([[-1 / Z, 0, x / Z, x * y, -(1 + x * x), y],
                        [0, -1 / Z, y / Z, 1 + y * y, -x * y, -x]])
    npt.assert_allclose(ellipse_interaction_matrix(s, plane)[:2], L_point, atol=1e-8)


@pytest.mark.parametrize("circle", CIRCLES, ids=IDS)
def test_centre_projection_from_the_ellipse_and_the_plane(circle):
    X_CO, radius, p_OS, n_O = circle
    s, plane = ellipse_features(*circle)
    centre, _ = project_points(X_CO, np.array([p_OS], float))
    npt.assert_allclose(circle_centre_projection(s, plane), centre, rtol=0, atol=1e-12)
    n_C = X_CO[:3, :3] @ np.asarray(n_O, float)
    npt.assert_allclose(circle_centre_projection(s, -3.0 * n_C), centre, rtol=0,
                        atol=1e-12)


def test_centroid_bias_of_a_disk_tilted_40_degrees():
    """The disk detector's perspective bias: R = 0.02 m at Z = 0.6 m, tilted 40°
    about X_C, f = 580 px. To first order the centroid sits f (R/Z)² sin θ cos θ
    pixels from the projected centre, towards the disk's nearer half (−y here),
    with a relative error of order (R/Z)²; the correction removes it."""
    f, radius, Z, tilt = 580.0, 0.02, 0.6, np.radians(40.0)
    X_CO = pose_from_rpy([tilt, 0.0, 0.0], [0.0, 0.0, Z])
    s, plane = ellipse_features(X_CO, radius)
    predicted = f * (radius / Z) ** 2 * np.sin(tilt) * np.cos(tilt)
    bias_px = f * s[:2]  # the projected centre is (0, 0)
    assert bias_px[0] == pytest.approx(0.0, abs=1e-12)
    assert 0.3 < -bias_px[1] < 0.33
    assert abs(-bias_px[1] - predicted) < (radius / Z) ** 2 * predicted
    npt.assert_allclose(circle_centre_projection(s, plane), [0.0, 0.0], atol=1e-9 / f)


def test_bad_circles_raise_a_clear_error():
    X_front = pose_from_rpy([np.pi, 0.0, 0.0], [0.0, 0.0, 0.6])
    # The camera in the circle's plane: its image is a segment.
    edge_on = pose_from_rpy([np.pi / 2, 0.0, 0.0], [0.0, 0.0, 0.6])
    with pytest.raises(ValueError, match="edge-on"):
        ellipse_features(edge_on, 0.02)
    with pytest.raises(ValueError, match="in front of the camera"):
        ellipse_features(pose_from_rpy([np.pi, 0.0, 0.0], [0.0, 0.0, -0.6]), 0.02)
    # Straddling Z = 0: part of the circle behind the camera (a hyperbola).
    with pytest.raises(ValueError, match="in front of the camera"):
        ellipse_features(pose_from_rpy([1.2, 0.0, 0.0], [0.0, 0.0, 0.01]), 0.05)
    for radius in (0.0, -0.02, np.nan, np.inf):
        with pytest.raises(ValueError, match="radius"):
            ellipse_features(X_front, radius)
    bad_pose = X_front.copy()
    bad_pose[0, 3] = np.nan
    with pytest.raises(ValueError, match="X_CO"):
        ellipse_features(bad_pose, 0.02)
    with pytest.raises(ValueError, match="n_O"):
        ellipse_features(X_front, 0.02, n_O=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="edge-on"):
        circle_plane(edge_on)


def test_bad_features_raise_a_clear_error():
    s, plane = ellipse_features(*CIRCLES[1][:2])
    with pytest.raises(ValueError, match="not the moments of an ellipse"):
        conic_from_ellipse(s * [1, 1, -1, 1, 1])
    with pytest.raises(ValueError, match="s: values must be finite"):
        ellipse_interaction_matrix(s * [1, np.nan, 1, 1, 1], plane)
    with pytest.raises(ValueError, match="plane"):
        ellipse_interaction_matrix(s, [0.0, np.inf, 1.0])
    with pytest.raises(ValueError, match="at least 5 points"):
        ellipse_features_from_contour(np.zeros((4, 2)))
    line = np.column_stack([np.linspace(0, 1, 8), np.linspace(0, 2, 8)])
    with pytest.raises(ValueError, match="not .*ellipse"):
        ellipse_features_from_contour(line)
    with pytest.raises(ValueError, match="mask: the region is empty"):
        ellipse_features_from_mask(np.zeros((4, 4)), PinholeCamera(4, 4, 1, 1, 2, 2))
    with pytest.raises(ValueError, match="normal_C"):
        circle_centre_projection(s, [0.0, 0.0, 0.0])
