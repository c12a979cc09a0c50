"""Tests of drake_vs.features.moments: polygon image moments (a, x_g, y_g, α)."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.features.moments import (
    moment_features,
    polygon_moment_features,
    polygon_moments,
    wrap_orientation,
)
from drake_vs.features.points import project_points
from fixtures_geometry import POSES, SQUARE, TWISTS
from fixtures_reference_math import H, moved, pose_from_rpy

# A planar, non-convex, anisotropic pentagon in the plane z = 0 of O.
P_OV = np.array([[-0.12, -0.08, 0.0], [0.15, -0.05, 0.0], [0.1, 0.09, 0.0],
                 [0.0, 0.02, 0.0], [-0.1, 0.1, 0.0]])


def _f(X_CO, p=P_OV):
    s, Z = project_points(X_CO, p)
    return polygon_moment_features(s, Z)[0]


def test_rectangle_moments_in_closed_form():
    x0, x1, y0, y1 = -0.2, 0.5, 0.1, 0.4
    s = np.array([x0, y0, x1, y0, x1, y1, x0, y1])
    m = polygon_moments(s)
    npt.assert_allclose(m, [
        (x1 - x0) * (y1 - y0), (x1**2 - x0**2) / 2 * (y1 - y0),
        (x1 - x0) * (y1**2 - y0**2) / 2, (x1**3 - x0**3) / 3 * (y1 - y0),
        (x1**2 - x0**2) * (y1**2 - y0**2) / 4, (x1 - x0) * (y1**3 - y0**3) / 3],
        atol=1e-15)
    # Clockwise order: the same moments.
    npt.assert_allclose(polygon_moments(s.reshape(4, 2)[::-1].ravel()), m, atol=1e-15)


def test_orientation_of_a_rotated_rectangle():
    base = np.array([[-0.3, -0.1], [0.3, -0.1], [0.3, 0.1], [-0.3, 0.1]])
    for phi in [0.0, 0.4, 1.2, -1.0, 1.5]:
        R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
        s = (base @ R.T + [0.05, -0.02]).ravel()
        f, _, defined = polygon_moment_features(s, 1.0)
        assert defined
        npt.assert_allclose(f, [0.05, -0.02, 0.6 * 0.2, phi], atol=1e-14)


def test_interaction_matrix_finite_differences():
    for X_CO in POSES:
        fs, defined = moment_features(X_CO, P_OV)
        assert defined and fs.L.shape == (4, 6)
        for v_c in TWISTS:
            d = _f(moved(X_CO, v_c, H)) - _f(moved(X_CO, v_c, -H))
            d[3] = wrap_orientation(d[3])
            npt.assert_allclose(d / (2 * H), fs.L @ v_c, rtol=1e-6, atol=1e-8)


def test_matches_the_planar_moment_formulas_of_ref_21():
    # Chaumette's closed forms for a planar object at 1/Z = A x + B y + C.
    for X_CO in POSES:
        s, Z = project_points(X_CO, P_OV)
        f, L, _ = polygon_moment_features(s, Z)
        n_C, t = X_CO[:3, 2], X_CO[:3, 3]
        A, B, C = n_C / (n_C @ t)
        npt.assert_allclose(1 / Z, A * s[0::2] + B * s[1::2] + C, atol=1e-12)
        m00, m10, m01, m20, m11, m02 = polygon_moments(s)
        a, xg, yg = m00, m10 / m00, m01 / m00
        n20, n02 = m20 / a - xg**2, m02 / a - yg**2
        n11 = m11 / a - xg * yg
        izg = A * xg + B * yg + C
        npt.assert_allclose(L[2], [-a * A, -a * B, a * (3 * izg - C), 3 * a * yg,
                                   -3 * a * xg, 0.0], atol=1e-12)
        npt.assert_allclose(L[0], [-izg, 0.0, xg * izg + 4 * (A * n20 + B * n11),
                                   xg * yg + 4 * n11, -(1 + xg**2 + 4 * n20), yg],
                            atol=1e-12)
        npt.assert_allclose(L[1], [0.0, -izg, yg * izg + 4 * (A * n11 + B * n02),
                                   1 + yg**2 + 4 * n02, -xg * yg - 4 * n11, -xg],
                            atol=1e-12)


def test_rotation_about_the_optical_axis():
    f0 = _f(POSES[1])
    f1 = _f(moved(POSES[1], [0, 0, 0, 0, 0, 1.0], 0.6))
    npt.assert_allclose(f1[2], f0[2], rtol=1e-13)  # The area is unchanged,
    npt.assert_allclose(np.hypot(*f1[:2]), np.hypot(*f0[:2]), rtol=1e-13)
    npt.assert_allclose(wrap_orientation(f1[3] - f0[3]), -0.6, atol=1e-13)  # α̇ = −ω_z.
    _, L, _ = polygon_moment_features(*project_points(POSES[1], P_OV))
    npt.assert_allclose(L[:, 5], [f0[1], -f0[0], 0.0, -1.0], atol=1e-12)


def test_isotropic_shape_flags_alpha():
    with np.errstate(all="raise"):
        fs, defined = moment_features(pose_from_rpy([0, 0, 0.3], [0, 0, 1.0]), SQUARE)
    assert not defined
    assert fs.s[3] == 0.0 and np.all(np.isfinite(fs.L))
    npt.assert_array_equal(fs.L[3], [0, 0, 0, 0, 0, -1])
    # Tilted, the square's image is no longer isotropic.
    assert moment_features(POSES[0], SQUARE)[1]


def test_wrap_batch_and_bad_input():
    X_CdO = moved(POSES[0], [0, 0, 0, 0, 0, 1.0], 1.4)
    fs, defined = moment_features(POSES[0], P_OV, X_CdO)
    npt.assert_allclose(fs.error[3], 1.4, atol=1e-12)
    behind = pose_from_rpy([0, 0, 0], [0, 0, -1.0])
    fb, db = moment_features(np.stack([POSES[0], behind]), P_OV, X_CdO, invalid="nan")
    npt.assert_allclose(fb.s[0], fs.s, atol=1e-15)
    npt.assert_allclose(fb.L[0], fs.L, atol=1e-15)
    assert np.all(np.isnan(fb.s[1])) and np.all(fb.L[1] == 0.0)
    npt.assert_array_equal(db, [True, False])
    with pytest.raises(ValueError, match="behind"):
        moment_features(behind, P_OV)
    with pytest.raises(ValueError, match="n ≥ 3"):
        polygon_moments([0.0, 0.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="zero area"):
        polygon_moment_features([0, 0, 0.1, 0.1, 0.2, 0.2], 1.0)
    with pytest.raises(ValueError, match="Z"):
        polygon_moment_features([0, 0, 0.1, 0, 0, 0.1], [1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="vertices"):
        polygon_moment_features([0, 0, 0.1, 0, 0, 0.1], [1.0, 1.0])
