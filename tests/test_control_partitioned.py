"""Tests of drake_vs.control.partitioned: the partitioned IBVS of 34.4.2."""

import math

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.control.partitioned import (
    XY_COLUMNS,
    Z_COLUMNS,
    longest_segment_pair,
    partitioned_velocity,
    polygon_sigma,
    polygon_sigma_interaction,
    segment_angle,
    segment_angle_interaction,
    wrap_angle,
)
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.spatial import homogeneous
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

S_STAR, Z_STAR = project_points(X_CdO, SQUARE)


def _law(gain_vz=GAIN, gain_wz=GAIN):
    def law(X_CO):
        s, Z = project_points(X_CO, SQUARE)
        return partitioned_velocity(s, S_STAR, point_interaction_matrix(s, Z), gain=GAIN,
                                    gain_vz=gain_vz, gain_wz=gain_wz).camera_twist
    return law


@pytest.mark.parametrize("X_CO", [X_CO_INITIAL, rot_z(160) @ X_CdO])
@pytest.mark.parametrize("pair", [(0, 2), (1, 0), (3, 1)])
def test_alpha_interaction_finite_differences(X_CO, pair):
    s, Z = project_points(X_CO, SQUARE)
    L_alpha = segment_angle_interaction(s, point_interaction_matrix(s, Z), pair)
    J = fd_jacobian(lambda X: segment_angle(project_points(X, SQUARE)[0], pair), X_CO)
    npt.assert_allclose(L_alpha, J, atol=1e-8)
    # The image turns by −ω_z whatever the points: α̇ = −ω_z + (other dof).
    assert L_alpha[5] == pytest.approx(-1.0, abs=1e-14)


@pytest.mark.parametrize("X_CO", [X_CO_INITIAL, rot_z(160) @ X_CdO])
def test_sigma_interaction_finite_differences(X_CO):
    s, Z = project_points(X_CO, SQUARE)
    L_sigma = polygon_sigma_interaction(s, point_interaction_matrix(s, Z))
    J = fd_jacobian(lambda X: polygon_sigma(project_points(X, SQUARE)[0]), X_CO)
    npt.assert_allclose(L_sigma, J, atol=1e-8)
    assert abs(L_sigma[5]) < 1e-14  # The area ignores ω_z.
    assert L_sigma[2] > 0  # Moving forward enlarges the image.


def test_feature_values():
    s = np.array([0.0, 0.0, 2.0, 0.0, 2.0, 1.0, 0.0, 1.0])  # 2 × 1 rectangle
    assert polygon_sigma(s) == pytest.approx(math.sqrt(2.0))
    assert polygon_sigma(s[::-1].copy()) == pytest.approx(math.sqrt(2.0))
    assert segment_angle(s, (0, 1)) == pytest.approx(0.0)
    assert segment_angle(s, (1, 0)) == pytest.approx(math.pi)
    assert segment_angle(s, (0, 3)) == pytest.approx(math.pi / 2)
    assert segment_angle(s, (3, 0)) == pytest.approx(3 * math.pi / 2)  # in [0, 2π)
    assert longest_segment_pair(s) == (0, 2)
    assert longest_segment_pair(S_STAR) == (0, 2)  # the square's first diagonal
    assert wrap_angle(1.5 * math.pi) == pytest.approx(-0.5 * math.pi)
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)


def test_law_is_the_chapter_partition():
    s, Z = project_points(X_CO_INITIAL, SQUARE)
    L = point_interaction_matrix(s, Z)
    cmd = partitioned_velocity(s, S_STAR, L, gain=GAIN, gain_vz=0.3, gain_wz=0.7)
    v = cmd.camera_twist
    pair = (0, 2)
    alpha_error = wrap_angle(segment_angle(s, pair) - segment_angle(S_STAR, pair))
    assert cmd.pair == pair
    assert v[5] == pytest.approx(0.7 * alpha_error)
    assert v[2] == pytest.approx(0.3 * math.log(polygon_sigma(S_STAR) / polygon_sigma(s)))
    # v_xy is the least-squares solution of L_xy v_xy = −(λe + L_z v_z): the
    # residual of ṡ = −λe is orthogonal to L_xy's columns.
    s_dot = L @ v
    npt.assert_allclose(L[:, XY_COLUMNS].T @ (s_dot + GAIN * (s - S_STAR)), 0.0, atol=1e-12)
    direct = np.linalg.lstsq(L[:, XY_COLUMNS], -(GAIN * (s - S_STAR) + L[:, Z_COLUMNS]
                                                  @ v[list(Z_COLUMNS)]), rcond=None)[0]
    npt.assert_allclose(v[list(XY_COLUMNS)], direct, atol=1e-12)


def test_bad_inputs():
    s, Z = project_points(X_CO_INITIAL, SQUARE)
    L = point_interaction_matrix(s, Z)
    with pytest.raises(ValueError):
        partitioned_velocity(s[:6], S_STAR, L, gain=1, gain_vz=1, gain_wz=1)
    with pytest.raises(ValueError):
        partitioned_velocity(np.zeros(8), S_STAR, L, gain=1, gain_vz=1, gain_wz=1)
    with pytest.raises(ValueError):
        polygon_sigma(s[:4])


@pytest.mark.parametrize("gains", [(0.5, 0.5), (1.0, 0.5), (0.5, 1.0)])
def test_decoupled_optic_axis_motion(gains):
    # Start 1 m away rotated 30° about the optical axis (goal 0.75 m): by symmetry
    # v_xy = 0, and α, σ then follow their own laws, each blind to the other gain.
    gain_vz, gain_wz = gains
    X_start = rot_z(30) @ homogeneous(np.eye(3), [0, 0, 1.0])
    poses, twists = simulate_free_camera(_law(gain_vz, gain_wz), X_start, 300)
    assert np.abs(twists[:, list(XY_COLUMNS)]).max() < 1e-8
    s = project_points(poses, SQUARE)[0]
    k = np.arange(len(poses))
    # α − α* = (α_0 − α*)(1 − λ_ωz Δt)^k: ω_z is held over a period and α̇ = −ω_z.
    alpha_error = np.array([wrap_angle(segment_angle(si, (0, 2)) - math.pi / 4) for si in s])
    npt.assert_allclose(alpha_error, np.radians(30) * (1 - gain_wz * PERIOD) ** k,
                        rtol=1e-9, atol=1e-15)
    # σ = σ* Z*/Z with Z_{k+1} = Z_k − Δt λ_vz ln(σ*/σ_k), whatever λ_ωz.
    Z = np.empty(len(poses))
    Z[0] = 1.0
    for i in range(1, len(Z)):
        Z[i] = Z[i - 1] - PERIOD * gain_vz * math.log(Z[i - 1] / 0.75)
    sigma = np.array([polygon_sigma(si) for si in s])
    npt.assert_allclose(sigma, polygon_sigma(S_STAR) * 0.75 / Z, rtol=1e-9)
    assert abs(Z[-1] - 0.75) < 1e-2 * (1.0 - 0.75)


def test_converges_from_the_tutorial_pose():
    poses, _ = simulate_free_camera(_law(), X_CO_INITIAL, 600)
    s, Z = project_points(poses, SQUARE)
    assert np.linalg.norm(s[-1] - S_STAR) < 1e-4  # measured 5.5e-6
    assert Z.min() > 0.5


def test_rotation_of_160_degrees_about_the_optical_axis():
    poses, twists = simulate_free_camera(_law(), rot_z(160) @ X_CdO, 700)
    s, Z = project_points(poses, SQUARE)
    error = np.linalg.norm(s - S_STAR, axis=1)
    assert error[-1] < 1e-4  # measured: below 1e-4 from step 557 on
    # Depths stay positive and bounded (measured Z/Z* ∈ [0.73, 1.07]): the
    # symmetric pure rotation is unstable (round-off in v_xy grows ×3.5 a step
    # while |α − α*| > ~80°), so the camera leaves it, but it does not retreat.
    ratio = Z / Z_STAR
    assert 0.6 < ratio.min() and ratio.max() < 1.2
    assert np.abs(twists[:20, list(XY_COLUMNS)]).max() < 1e-3
