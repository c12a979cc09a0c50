"""Square-marker pose (IPPE_SQUARE): both planar solutions, and the choice
between them at the near-fronto-parallel configuration where they swap."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from drake_vs.estimation.square_pnp import (
    CLEAR_RATIO,
    choose_square_marker_pose,
    estimate_square_marker_poses,
    square_marker_corners,
)
from drake_vs.estimation.status import EstimationStatus
from drake_vs.features.points import project_points
from drake_vs.spatial import theta_u_from_rotation

SIZE = 0.1
FOCAL_PX = 600.0


def _marker_pose(tilt_deg, depth=0.6):
    """The marker facing the camera, tilted ``tilt_deg`` about X_O, rolled 0.3 rad."""
    return RigidTransform(RollPitchYaw(np.pi + np.radians(tilt_deg), 0.0, 0.3),
                          [0.02, -0.01, depth]).GetAsMatrix4()


def _corners(X_CO):
    s, Z = project_points(X_CO, square_marker_corners(SIZE))
    assert np.all(Z > 0.0)
    return s.reshape(4, 2)


def _angle_deg(X_A, X_B):
    return np.degrees(np.linalg.norm(theta_u_from_rotation(X_A[:3, :3].T @ X_B[:3, :3])))


def _true_branch(result, X_CO):
    """Index of the candidate on the true pose's side of the two-fold ambiguity."""
    angles = [_angle_deg(X_CO, c.X_CO) for c in result.candidates]
    return int(np.argmin(angles))


def test_exact_corners_give_the_pose_and_its_mirror_both_reprojecting():
    X_CO = _marker_pose(8.0)
    result = estimate_square_marker_poses(_corners(X_CO), SIZE)
    assert result.status == EstimationStatus.OK and len(result.candidates) == 2
    best, other = result.candidates
    np.testing.assert_allclose(best.X_CO, X_CO, atol=1e-9)
    assert best.rms < 1e-12
    # The mirror solution is tilted the other way, 13.4° from the truth, and it
    # reprojects to 0.97 px rms (the ambiguity: σ = 1 px noise hides it).
    assert 10.0 < _angle_deg(X_CO, other.X_CO) < 20.0
    assert 0.0 < other.rms * FOCAL_PX < 1.5


def test_naive_lowest_error_flips_near_face_on_and_continuity_does_not():
    """0.1 m marker 0.6 m away, tilted 8°, corners with σ = 0.5 px noise at
    f = 600 px, 400 frames of a still marker. Measured: the lowest error is on
    the wrong side in 25 frames (6 %), switching sides 48 times; continuity from
    a previous pose on the right side (here the marker's true pose, as a tracker
    that holds it would give) in 2 (0.5 %)."""
    X_CO = _marker_pose(8.0)
    s_true = _corners(X_CO)
    rng = np.random.default_rng(1)
    naive_wrong, naive_switches, continuity_wrong, previous_naive = 0, 0, 0, 0
    for _ in range(400):
        s = s_true + rng.normal(0.0, 0.5 / FOCAL_PX, s_true.shape)
        result = estimate_square_marker_poses(s, SIZE)
        truth = _true_branch(result, X_CO)
        naive_wrong += truth != 0
        naive_switches += (truth != 0) != previous_naive
        previous_naive = truth != 0
        choice = choose_square_marker_pose(result, X_CO)
        continuity_wrong += not np.array_equal(choice.X_CO,
                                               result.candidates[truth].X_CO)
    assert naive_wrong >= 0.04 * 400 and naive_switches >= 20
    assert continuity_wrong <= 0.02 * 400
    assert continuity_wrong < naive_wrong / 3


def test_a_clear_error_gap_overrides_a_stale_previous_pose():
    """Tilted 30°, the mirror's error is ≥ 7.7 × the best's (measured over 200
    frames with σ = 0.3 px), so the lower error wins even from the wrong previous
    pose."""
    X_CO = _marker_pose(30.0)
    s_true = _corners(X_CO)
    rng = np.random.default_rng(2)
    for _ in range(50):
        s = s_true + rng.normal(0.0, 0.3 / FOCAL_PX, s_true.shape)
        result = estimate_square_marker_poses(s, SIZE)
        best, other = result.candidates
        assert other.rms > CLEAR_RATIO * best.rms
        choice = choose_square_marker_pose(result, other.X_CO)
        assert choice.rule == "error" and choice.status == EstimationStatus.OK
        assert _angle_deg(choice.X_CO, X_CO) < 3.0


def test_without_a_previous_pose_an_unclear_pair_is_reported_ambiguous():
    X_CO = _marker_pose(2.0)
    s_true = _corners(X_CO)
    rng = np.random.default_rng(3)
    statuses = set()
    for _ in range(20):
        s = s_true + rng.normal(0.0, 0.5 / FOCAL_PX, s_true.shape)
        result = estimate_square_marker_poses(s, SIZE)
        choice = choose_square_marker_pose(result)
        best, other = result.candidates
        expected = ("error" if other.rms >= CLEAR_RATIO * best.rms else "ambiguous")
        assert choice.rule == expected
        np.testing.assert_array_equal(choice.X_CO, best.X_CO)
        statuses.add(choice.status)
    assert EstimationStatus.AMBIGUOUS in statuses


@pytest.mark.parametrize("s, status", [
    (np.full((4, 2), np.nan), EstimationStatus.NON_FINITE),
    (np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [0.3, 0.0]]),
     EstimationStatus.DEGENERATE),
])
def test_bad_corners_give_a_status_and_no_pose(s, status):
    result = estimate_square_marker_poses(s, SIZE)
    assert result.status == status and result.candidates == ()
    choice = choose_square_marker_pose(result, np.eye(4))
    assert choice.status == status and choice.rule == ""
    np.testing.assert_array_equal(choice.X_CO, np.eye(4))


@pytest.mark.parametrize("call, field", [
    (lambda: estimate_square_marker_poses(np.zeros((3, 2)), SIZE), "s"),
    (lambda: estimate_square_marker_poses(np.zeros((4, 2)), 0.0), "marker_size"),
    (lambda: estimate_square_marker_poses(np.zeros((4, 2)), float("inf")),
     "marker_size"),
    (lambda: choose_square_marker_pose(
        estimate_square_marker_poses(_corners(_marker_pose(8.0)), SIZE),
        clear_ratio=0.5), "clear_ratio"),
    (lambda: choose_square_marker_pose(
        estimate_square_marker_poses(_corners(_marker_pose(8.0)), SIZE),
        np.full((4, 4), np.nan)), "X_CO_previous"),
])
def test_bad_arguments_are_a_one_line_value_error(call, field):
    with pytest.raises(ValueError) as error:
        call()
    assert field in str(error.value) and "\n" not in str(error.value)
