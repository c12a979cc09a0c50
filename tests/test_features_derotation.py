"""The level virtual camera of a tilting vehicle ([71], 34.10) against the
closed form: the points it sees are those a level camera at the same centre and
yaw projects."""

import numpy as np
import pytest

from drake_vs.features.derotation import (
    derotate_points,
    level_camera_rotation,
    reduced_interaction_matrix,
    velocity_reference_from_twist,
)
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.spatial import homogeneous, inverse_pose

# The quadrotor's camera on its body: looking down, image right = −y_B.
R_BC = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
P_W = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]])


def _rpy(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


@pytest.mark.parametrize("roll, pitch, yaw", [(0.1, -0.2, 0.5), (-0.25, 0.15, -1.0),
                                              (0.0, 0.0, 2.0)])
def test_derotated_points_are_what_a_level_camera_sees(roll, pitch, yaw):
    p_WC = np.array([0.2, -0.1, 1.2])
    X_WC = homogeneous(_rpy(roll, pitch, yaw) @ R_BC, p_WC)
    X_WV = homogeneous(_rpy(0.0, 0.0, yaw) @ R_BC, p_WC)  # Level, same yaw.
    s, Z = project_points(inverse_pose(X_WC), P_W)
    s_V, Z_V = derotate_points(s, Z, level_camera_rotation(roll, pitch, R_BC))
    s_expected, Z_expected = project_points(inverse_pose(X_WV), P_W)
    np.testing.assert_allclose(s_V, s_expected, atol=1e-12)
    np.testing.assert_allclose(Z_V, Z_expected, atol=1e-12)


def test_the_reduced_matrix_commands_only_translation_and_yaw():
    s, Z = project_points(homogeneous(R_BC.T, [0.0, 0.0, 1.0]), P_W)
    L = point_interaction_matrix(s, Z)
    L4 = reduced_interaction_matrix(L)
    np.testing.assert_array_equal(L4[:, [3, 4]], 0.0)
    np.testing.assert_array_equal(L4[:, [0, 1, 2, 5]], L[:, [0, 1, 2, 5]])
    v = -np.linalg.pinv(L4) @ np.arange(8.0)
    assert v[3] == 0.0 and v[4] == 0.0


def test_the_velocity_reference_moves_the_camera_with_the_twist():
    v_c = np.array([0.1, -0.2, 0.3, 0.0, 0.0, 0.4])
    roll, pitch, yaw = 0.1, -0.15, 0.6
    # Derotated: the level virtual camera R_z(ψ) R_BC; naive: the tilted camera.
    for derotated, R_WC in ((True, _rpy(0.0, 0.0, yaw) @ R_BC),
                            (False, _rpy(roll, pitch, yaw) @ R_BC)):
        reference = velocity_reference_from_twist(v_c, (roll, pitch, yaw), R_BC,
                                                  derotated)
        np.testing.assert_allclose(reference[:3], R_WC @ v_c[:3], atol=1e-14)
        np.testing.assert_allclose(reference[3], (R_WC @ v_c[3:])[2], atol=1e-14)
    # The level camera looks down (z_V = −z_W): ω about its axis is −yaw rate.
    level = velocity_reference_from_twist(v_c, (0.0, 0.0, yaw), R_BC, True)
    assert level[3] == pytest.approx(-0.4)
    np.testing.assert_array_equal(velocity_reference_from_twist(
        [np.nan, 0, 0, 0, 0, 0], (0.0, 0.0, 0.0), R_BC, True), np.zeros(4))
