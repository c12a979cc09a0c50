"""Tests of drake_vs.features.hybrid: the 2.5-D features of 34.4.1 and the
(ᶜ*t_c, x_g, θu_z) scheme of [40], with closed loops of a free camera."""

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.control import pseudo_inverse, servo_velocity
from drake_vs.features.hybrid import (
    hybrid_25d_feature,
    hybrid_25d_feature_from_measurements,
    hybrid_25d_velocity,
    hybrid_tc_xg_feature,
    hybrid_tc_xg_feature_from_measurements,
    hybrid_tc_xg_velocity,
)
from drake_vs.features.points import project_points
from drake_vs.spatial import homogeneous, rotation_from_theta_u
from fixtures_geometry import (
    GAIN,
    PERIOD,
    SQUARE,
    X_CO_INITIAL,
    X_CdO,
    fd_jacobian,
    rot_z,
    simulate_free_camera,
)

CENTER = np.zeros(3)
X_CdO_TILTED = homogeneous(rotation_from_theta_u([0.2, 0.3, -0.4]), [0.05, 0.02, 0.75])
OFF_CENTRE = np.array([0.03, -0.02, 0.01])


def _max_off_line(path):
    """Largest distance of a path's points from the chord of its ends, and the
    chord's length."""
    chord = path[-1] - path[0]
    d = chord / np.linalg.norm(chord)
    r = path - path[0]
    return np.linalg.norm(r - np.outer(r @ d, d), axis=1).max(), np.linalg.norm(chord)


def _theta_u_reference(R):
    """θu of R by the plain formula (θ < π)."""
    theta = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    a = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return theta * a / (2 * np.sin(theta))


FEATURES = [hybrid_25d_feature, hybrid_tc_xg_feature]


@pytest.mark.parametrize("feature", FEATURES)
@pytest.mark.parametrize("X_CdO_case", [X_CdO, X_CdO_TILTED])
@pytest.mark.parametrize("point", [CENTER, OFF_CENTRE])
def test_interaction_matrix_finite_differences(feature, X_CdO_case, point):
    J = fd_jacobian(lambda X: feature(X, X_CdO_case, point).s, X_CO_INITIAL)
    f = feature(X_CO_INITIAL, X_CdO_case, point)
    assert f.L.shape == (6, 6)
    npt.assert_allclose(f.L, J, atol=1e-7)


def test_25d_structure_and_values():
    f = hybrid_25d_feature(X_CO_INITIAL, X_CdO, OFF_CENTRE)
    p = X_CO_INITIAL[:3, :3] @ OFF_CENTRE + X_CO_INITIAL[:3, 3]
    p_star = OFF_CENTRE + X_CdO[:3, 3]
    x, y, Z = p[0] / p[2], p[1] / p[2], p[2]
    npt.assert_allclose(f.s[:3], [x, y, np.log(Z / p_star[2])], atol=1e-15)
    npt.assert_allclose(f.s_star, [*(p_star[:2] / p_star[2]), 0, 0, 0, 0], atol=1e-15)
    # θu of ᶜ*R_c, and its error is the feature itself (pose.py's convention).
    R_CdC = (X_CdO @ np.linalg.inv(X_CO_INITIAL))[:3, :3]
    npt.assert_allclose(f.error[3:], _theta_u_reference(R_CdC), atol=1e-13)
    # The chapter's blocks, written out.
    L_v = np.array([[-1, 0, x], [0, -1, y], [0, 0, -1]]) / Z
    L_w = np.array([[x * y, -(1 + x * x), y], [1 + y * y, -x * y, -x], [-y, x, 0]])
    npt.assert_allclose(f.L[:3, :3], L_v, atol=1e-14)
    npt.assert_allclose(f.L[:3, 3:], L_w, atol=1e-14)
    npt.assert_array_equal(f.L[3:, :3], 0.0)


def test_tc_xg_structure_is_block_lower_triangular():
    f = hybrid_tc_xg_feature(X_CO_INITIAL, X_CdO_TILTED, OFF_CENTRE)
    X_CdC = X_CdO_TILTED @ np.linalg.inv(X_CO_INITIAL)
    npt.assert_allclose(f.s[:3], X_CdC[:3, 3], atol=1e-14)
    npt.assert_allclose(f.L[:3, :3], X_CdC[:3, :3], atol=1e-12)
    npt.assert_array_equal(f.L[:3, 3:], 0.0)
    npt.assert_array_equal(f.L[5, :3], 0.0)
    npt.assert_allclose(f.s[5], _theta_u_reference(X_CdC[:3, :3])[2], atol=1e-13)
    npt.assert_allclose(f.s_star[[0, 1, 2, 5]], 0.0)


@pytest.mark.parametrize("feature, velocity", [
    (hybrid_25d_feature, hybrid_25d_velocity),
    (hybrid_tc_xg_feature, hybrid_tc_xg_velocity)])
def test_closed_form_laws_equal_the_pseudo_inverse_law(feature, velocity):
    for X_CdO_case in (X_CdO, X_CdO_TILTED):
        f = feature(X_CO_INITIAL, X_CdO_case, OFF_CENTRE)
        L_pinv, rank, _ = pseudo_inverse(f.L)
        assert rank == 6
        npt.assert_allclose(velocity(f, GAIN), servo_velocity(L_pinv, f.error, GAIN),
                            atol=1e-12)
    f = hybrid_25d_feature(X_CO_INITIAL, X_CdO, CENTER)
    npt.assert_allclose(hybrid_25d_velocity(f, GAIN)[3:], -GAIN * f.error[3:],
                        atol=1e-15)  # (34.27)


def test_25d_from_measurements_of_a_homography():
    from drake_vs.estimation import decompose_homography, estimate_homography

    s, _ = project_points(X_CO_INITIAL, SQUARE)
    s_star, _ = project_points(X_CdO, SQUARE)
    H = estimate_homography(s.reshape(-1, 2), s_star.reshape(-1, 2))
    d = decompose_homography(H.H, n_star_hint=[0, 0, 1], s=s.reshape(-1, 2),
                             s_star=s_star.reshape(-1, 2))
    Z_star = 0.75  # The one 3-D parameter; the centroid of s* images CENTER.
    measured = hybrid_25d_feature_from_measurements(
        d.s_reference[0], d.s_reference[1], d.rho_Z_reference, d.theta_u, Z_star,
        x_star=0.0, y_star=0.0)
    truth = hybrid_25d_feature(X_CO_INITIAL, X_CdO, CENTER)
    for a, b in zip(measured, truth):
        npt.assert_allclose(a, b, atol=1e-8)
    measured = hybrid_tc_xg_feature_from_measurements(
        Z_star * d.p_CdC_over_d, d.theta_u, d.s_reference[0], d.s_reference[1],
        d.rho_Z_reference * Z_star, x_star=0.0, y_star=0.0)
    truth = hybrid_tc_xg_feature(X_CO_INITIAL, X_CdO, CENTER)
    for a, b in zip(measured, truth):
        npt.assert_allclose(a, b, atol=1e-8)


def test_batched_poses():
    X = np.stack([X_CO_INITIAL, X_CdO_TILTED])
    for feature in FEATURES:
        f = feature(X, X_CdO, OFF_CENTRE)
        assert f.L.shape == (2, 6, 6)
        for i in range(2):
            fi = feature(X[i], X_CdO, OFF_CENTRE)
            npt.assert_allclose(f.s[i], fi.s, atol=1e-15)
            npt.assert_allclose(f.L[i], fi.L, atol=1e-15)


def _25d_errors(period, steps):
    law = lambda X: hybrid_25d_velocity(hybrid_25d_feature(X, X_CdO, CENTER), GAIN)
    poses, _ = simulate_free_camera(law, X_CO_INITIAL, steps, period)
    return hybrid_25d_feature(poses, X_CdO, CENTER).error


def test_25d_loop_straight_image_line_and_exponential_decay():
    e = _25d_errors(PERIOD, 500)
    assert np.abs(e[-1]).max() < 1e-4
    # ė = −λe in continuous time: e_k ≈ (1 − λΔt)^k e_0 component by component.
    k = np.arange(len(e))[:, None]
    predicted = (1 - GAIN * PERIOD) ** k * e[0]
    deviation = np.abs(e - predicted).max(axis=0) / np.abs(e[0])
    assert np.all(deviation[:3] < 6e-3)  # measured 5.4e-4, 4.3e-3, 6.4e-4
    # ω = −λθu keeps the axis: θ shrinks by exactly (1 − λΔt) each period.
    assert np.all(deviation[3:] < 1e-12)
    # The reference point goes straight to x* in the image, up to the bowing of
    # the twist held over each period (measured 1.7e-3 of the path length).
    off, length = _max_off_line(e[:, :2])
    assert off < 2.5e-3 * length
    fine_off, _ = _max_off_line(_25d_errors(PERIOD / 4, 2000)[:, :2])
    assert 3.0 < off / fine_off < 5.0  # First order in the period.


def test_tc_xg_loop_straight_camera_path_and_straight_image_line():
    law = lambda X: hybrid_tc_xg_velocity(hybrid_tc_xg_feature(X, X_CdO, CENTER), GAIN)
    poses, _ = simulate_free_camera(law, X_CO_INITIAL, 500)
    e = hybrid_tc_xg_feature(poses, X_CdO, CENTER).error
    assert np.abs(e[-1]).max() < 1e-4
    # The camera origin in C* (a fixed frame: the target does not move).
    off, length = _max_off_line(e[:, :3])
    assert off < 2e-3 * length  # measured 1.15e-3
    # v = −λ ᶜ*R_cᵀ ᶜ*t_c: ᶜ*t_c shrinks by (1 − λΔt) exactly only in the limit.
    k = np.arange(len(e))[:, None]
    predicted = (1 - GAIN * PERIOD) ** k * e[0]
    assert np.abs(e - predicted).max() < 1e-3 * np.abs(e[0]).max()
    off, length = _max_off_line(e[:, 3:5])
    assert off < 2.5e-3 * length  # measured 1.6e-3
    x_path = hybrid_tc_xg_feature(poses, X_CdO, CENTER).s[:, 3:5]
    npt.assert_allclose(x_path[0], project_points(X_CO_INITIAL, [CENTER])[0])


def test_25d_pure_rotation_of_160_degrees_about_the_optical_axis():
    X_start = rot_z(160) @ X_CdO
    law = lambda X: hybrid_25d_velocity(hybrid_25d_feature(X, X_CdO, CENTER), GAIN)
    poses, _ = simulate_free_camera(law, X_start, 700)
    _, Z = project_points(poses, SQUARE)
    s, _ = project_points(poses[-1], SQUARE)
    npt.assert_allclose(s, project_points(X_CdO, SQUARE)[0], atol=1e-6)
    # x = x* = 0 and θu ∥ z: a pure rotation, the depth never changes, and the
    # angle shrinks geometrically: θ_k = θ_0 (1 − λΔt)^k.
    npt.assert_allclose(Z, 0.75, atol=1e-12)
    theta = np.linalg.norm(hybrid_25d_feature(poses, X_CdO, CENTER).s[:, 3:], axis=1)
    k = np.arange(len(poses))
    npt.assert_allclose(theta, np.radians(160) * (1 - GAIN * PERIOD) ** k,
                        rtol=1e-10, atol=1e-15)


def test_homography_reference_centroid_depth_and_normal_away_from_the_camera():
    from drake_vs.features.hybrid import homography_reference
    from drake_vs.features.points import project_points

    # A square parallel to the image plane at Z = 0.6, off-centre.
    p_OP = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])
    X_CdO = np.eye(4)
    X_CdO[:3, 3] = [0.05, -0.02, 0.6]
    s_star, Z_star = project_points(X_CdO, p_OP)
    for sign in (1.0, -1.0):  # The hint's sign does not matter: it is oriented.
        ref = homography_reference(s_star, Z_star, sign * np.array([0.0, 0.0, 1.0]))
        np.testing.assert_allclose([ref.x_star, ref.y_star], [0.05 / 0.6, -0.02 / 0.6],
                                   atol=1e-15)
        assert ref.Z_star == pytest.approx(0.6, abs=1e-15)
        # Away from the camera: n · (ray to the reference point) > 0.
        assert ref.n_star_hint @ [ref.x_star, ref.y_star, 1.0] > 0
        np.testing.assert_array_equal(ref.n_star_hint, [0.0, 0.0, 1.0])
