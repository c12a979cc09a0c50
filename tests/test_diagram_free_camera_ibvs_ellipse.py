"""IBVS on the ellipse of a circle (34.2.7) on the free camera
(diagrams/free_camera_ibvs_ellipse.yaml): five features control five dof, the
circle's centre and normal; the rotation about its normal is not seen. The
references: the final pose itself, and the rank of L* from its closed form."""

import numpy as np
import pytest

from drake_vs.diagrams.free_camera import load_scenario, resolve, simulate
from drake_vs.features.ellipse import ellipse_features, ellipse_interaction_matrix
from drake_vs.features.points import project_points
from drake_vs.spatial import homogeneous, rotation_from_theta_u
from fixtures_paths import DIAGRAMS

SCENARIO = DIAGRAMS / "free_camera_ibvs_ellipse.yaml"
POSE = ["X_CO_x", "X_CO_y", "X_CO_z", "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]
RADIUS = 0.05  # the YAML's rim points


@pytest.fixture(scope="module")
def run():
    scenario = load_scenario(filename=SCENARIO)
    result = simulate(scenario)
    row = result.trace[POSE][-1]
    X_CO = homogeneous(rotation_from_theta_u(row[3:]), row[:3])
    return result.summary, X_CO, resolve(scenario)


def test_the_rim_points_lie_on_the_circle(run):
    _, _, setup = run
    np.testing.assert_allclose(np.linalg.norm(setup.p_OP[:, :2], axis=1), RADIUS,
                               atol=1e-9)
    assert np.all(setup.p_OP[:, 2] == 0.0)


def test_ellipse_servo_reaches_the_circle_but_not_its_turn(run):
    summary, X_CO, setup = run
    assert summary["status"] == "converged", summary
    X_CdO = setup.X_CdO.GetAsMatrix4()
    # The circle's centre and normal where the goal has them …
    assert np.linalg.norm(X_CO[:3, 3] - X_CdO[:3, 3]) < 1e-5
    tilt = np.arccos(np.clip(X_CO[:3, 2] @ X_CdO[:3, 2], -1.0, 1.0))
    assert tilt < 1e-5
    # … but the start's turn about the normal is kept (it is not a feature): the
    # rim points are still far from their goal images.
    R_rel = X_CdO[:3, :3].T @ X_CO[:3, :3]
    turn = np.degrees(np.arctan2(R_rel[1, 0], R_rel[0, 0]))
    assert abs(turn) > 10.0
    s, _ = project_points(X_CO, setup.p_OP)
    s_star, _ = project_points(X_CdO, setup.p_OP)
    assert np.abs(s - s_star).max() * setup.camera.focal_x > 10.0  # px


def _null_twist(X_CO):
    """The camera's twist (v, ω) turning about the circle's normal n through its
    centre c (both in C): ω = n, v = −ω × c keeps c fixed."""
    n, c = X_CO[:3, 2], X_CO[:3, 3]
    return np.concatenate([-np.cross(n, c), n])


def test_five_features_control_five_dof_at_the_tilted_goal(run):
    _, _, setup = run
    X_CdO = setup.X_CdO.GetAsMatrix4()
    L = ellipse_interaction_matrix(*ellipse_features(X_CdO, RADIUS))
    sigma = np.linalg.svd(L, compute_uv=False)
    assert sigma[4] > 1e-4 * sigma[0]
    assert np.abs(L @ _null_twist(X_CdO)).max() < 1e-12 * sigma[0]


def test_a_fronto_parallel_goal_sees_no_tilt_to_first_order():
    """At a circle centred and parallel to the image, its ellipse changes with the
    tilt only to second order: L has rank 3 (x_g, y_g and the size)."""
    X_CO = homogeneous(np.eye(3), [0.0, 0.0, 0.5])
    L = ellipse_interaction_matrix(*ellipse_features(X_CO, RADIUS))
    sigma = np.linalg.svd(L, compute_uv=False)
    assert sigma[2] > 1e-4 * sigma[0] and sigma[3] < 1e-15 * sigma[0]
