"""Layer-2 tests of drake_vs.estimation.hand_eye (hand–eye calibration, 34.9).

Synthetic data from known poses: random flange poses X_0N(i) with diverse
rotations (a fixed seed), a known camera X_0C and marker X_NM (eye-to-hand) or a
known camera mount X_NC and target X_0O (eye-in-hand); the measured poses are
composed from them here, exactly or with Gaussian noise.
"""

import math

import cv2
import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.estimation.hand_eye import (
    HAND_EYE_METHODS,
    ROBOT_WORLD_METHODS,
    calibrate_eye_in_hand,
    calibrate_eye_to_hand,
    rotation_axis_spread,
)
from drake_vs.spatial import (
    homogeneous,
    inverse_pose,
    pose_error,
    rotation_from_theta_u,
)

# The true calibration: a camera 1.2 m from the base looking back at the arm,
# a marker 6 cm in front of the flange, a wrist camera 5 cm off the flange.
X_0C = homogeneous(rotation_from_theta_u([2.0, 0.4, -0.3]), [1.2, 0.3, 0.9])
X_C0 = inverse_pose(X_0C)
X_NM = homogeneous(rotation_from_theta_u([0.1, -0.2, 0.3]), [0.01, -0.02, 0.06])
X_NC = homogeneous(rotation_from_theta_u([0.05, 0.1, -1.5]), [0.03, 0.0, 0.05])
X_0O = homogeneous(rotation_from_theta_u([3.0, 0.0, 0.2]), [0.6, -0.1, 0.0])

SIGMA_T = 0.5e-3  # [m]
SIGMA_R = math.radians(0.1)


def _flange_poses(count, rng):
    """Flange poses in a 0.4 m box around (0.5, 0, 0.5), rotated up to ~50° about
    random axes from a mean orientation (diverse, non-parallel axes)."""
    R_mean = rotation_from_theta_u([math.pi, 0.0, 0.0])
    poses = []
    for _ in range(count):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        R = R_mean @ rotation_from_theta_u(rng.uniform(0.2, 0.9) * axis)
        poses.append(homogeneous(R, [0.5, 0.0, 0.5] + rng.uniform(-0.2, 0.2, 3)))
    return np.array(poses)


def _noisy(X, rng):
    """X perturbed on the right by a random small motion: rotation σ = 0.1° and
    translation σ = 0.5 mm per axis (what a PnP of a marker gives)."""
    dX = homogeneous(rotation_from_theta_u(rng.normal(scale=SIGMA_R, size=3)),
                     rng.normal(scale=SIGMA_T, size=3))
    return X @ dX


def _eye_to_hand_data(count, seed, noise=False):
    rng = np.random.default_rng(seed)
    X_0N = _flange_poses(count, rng)
    X_CM = np.array([X_C0 @ X @ X_NM for X in X_0N])
    if noise:
        X_CM = np.array([_noisy(X, rng) for X in X_CM])
    return X_0N, X_CM


def _eye_in_hand_data(count, seed, noise=False):
    rng = np.random.default_rng(seed)
    X_0N = _flange_poses(count, rng)
    X_CO = np.array([inverse_pose(X @ X_NC) @ X_0O for X in X_0N])
    if noise:
        X_CO = np.array([_noisy(X, rng) for X in X_CO])
    return X_0N, X_CO


# ------------------------------------------------------------------ exact data


@pytest.mark.parametrize("method", sorted(ROBOT_WORLD_METHODS))
def test_eye_to_hand_recovers_the_extrinsic_and_the_marker_exactly(method):
    """The convention, proved: from exact X_0N(i), X_CM(i) = X_C0 X_0N(i) X_NM
    the function returns X_C0 (not X_0C) and X_NM (not X_MN), to 1e-6 m and
    1e-6 rad; in fact to round-off (≈1e-15), asserted at 1e-9."""
    X_0N, X_CM = _eye_to_hand_data(12, seed=1)
    found = calibrate_eye_to_hand(X_0N, X_CM, method=method)
    for got, want in ((found.X_C0, X_C0), (found.X_NM, X_NM)):
        distance, angle = pose_error(got, want)
        assert distance < 1e-9 and angle < 1e-9, (distance, angle)
    npt.assert_allclose(found.X_C0[3], [0, 0, 0, 1])
    npt.assert_allclose(found.X_C0[:3, :3] @ found.X_C0[:3, :3].T, np.eye(3),
                        atol=1e-12)


def test_eye_to_hand_naive_opencv_reading_is_wrong():
    """Why the roles are renamed: passing the flange poses as OpenCV's
    "base2gripper" in the naive reading (ᵍT_b = X_N0, the camera as "cam", the
    marker as "world") solves X_CM X_M? = X_C? X_N0 — not our chain — and the
    result is not X_C0 (nor X_NM). Exact data, so any error is the convention."""
    X_0N, X_CM = _eye_to_hand_data(12, seed=1)
    X_N0 = np.array([inverse_pose(X) for X in X_0N])
    R_X, t_X, R_Z, t_Z = cv2.calibrateRobotWorldHandEye(
        [X[:3, :3] for X in X_CM], [X[:3, 3:] for X in X_CM],
        [X[:3, :3] for X in X_N0], [X[:3, 3:] for X in X_N0])
    distance, angle = pose_error(homogeneous(R_Z, t_Z.ravel()), X_C0)
    assert distance > 0.1 and angle > 0.5, (distance, angle)  # 0.5 m, 160° here.
    distance, angle = pose_error(inverse_pose(homogeneous(R_X, t_X.ravel())), X_NM)
    assert distance > 0.1 and angle > 0.5, (distance, angle)


@pytest.mark.parametrize("method", sorted(HAND_EYE_METHODS))
def test_eye_in_hand_recovers_the_camera_mount_exactly(method):
    """From exact X_0N(i) and X_CO(i) = (X_0N(i) X_NC)⁻¹ X_0O the function returns
    X_NC (the camera in the flange, not X_CN), to 1e-6 m and 1e-6 rad (in fact
    to round-off, asserted at 1e-9), with each of OpenCV's five solvers."""
    X_0N, X_CO = _eye_in_hand_data(12, seed=2)
    found = calibrate_eye_in_hand(X_0N, X_CO, method=method)
    distance, angle = pose_error(found, X_NC)
    assert distance < 1e-9 and angle < 1e-9, (distance, angle)


def test_three_poses_are_enough_with_exact_data():
    X_0N, X_CM = _eye_to_hand_data(3, seed=3)
    found = calibrate_eye_to_hand(X_0N, X_CM)
    assert max(pose_error(found.X_C0, X_C0)) < 1e-6
    X_0N, X_CO = _eye_in_hand_data(3, seed=3)
    assert max(pose_error(calibrate_eye_in_hand(X_0N, X_CO), X_NC)) < 1e-6


# ------------------------------------------------------------------ noise

TRIALS = 20


def _mean_errors(calibrate, data, pick, want, count):
    """Mean over TRIALS fixed seeds of (translation [m], rotation [rad]) errors."""
    errors = [pose_error(pick(calibrate(*data(count, seed=100 + seed, noise=True))),
                         want) for seed in range(TRIALS)]
    return np.mean(errors, axis=0)


@pytest.mark.parametrize("calibrate, data, pick, want", [
    (calibrate_eye_to_hand, _eye_to_hand_data, lambda f: f.X_C0, X_C0),
    (calibrate_eye_to_hand, _eye_to_hand_data, lambda f: f.X_NM, X_NM),
    (calibrate_eye_in_hand, _eye_in_hand_data, lambda f: f, X_NC),
], ids=["eye_to_hand-X_C0", "eye_to_hand-X_NM", "eye_in_hand-X_NC"])
def test_noise_error_is_small_and_shrinks_with_more_poses(calibrate, data, pick,
                                                          want):
    """Gaussian noise on the measured poses (0.5 mm, 0.1° per axis): over 20
    fixed-seed trials the mean error is a few mm / a few tenths of a degree with
    10 poses, and with 40 poses it is at most 0.75 × that (the estimate
    averages more independent measurements; ≈ 1/√4 is expected), for both the
    translation and the rotation."""
    t10, r10 = _mean_errors(calibrate, data, pick, want, 10)
    t40, r40 = _mean_errors(calibrate, data, pick, want, 40)
    assert t10 < 5e-3 and r10 < math.radians(0.5), (t10, math.degrees(r10))
    assert t40 < 0.75 * t10, (t40, t10)
    assert r40 < 0.75 * r10, (r40, r10)


# ------------------------------------------------------------------ bad input


def test_rotation_axis_spread():
    about_z = [rotation_from_theta_u([0, 0, a]) for a in (0.0, 0.3, 0.7, 1.2)]
    spread, used = rotation_axis_spread(about_z)
    assert used == 6 and spread < 1e-6
    two = [np.eye(3), rotation_from_theta_u([0.5, 0, 0]), rotation_from_theta_u(
        [0, 0.5, 0])]
    spread, _ = rotation_axis_spread(two)
    assert spread > 30.0
    assert rotation_axis_spread([np.eye(3)] * 3) == (0.0, 0)


@pytest.mark.parametrize("calibrate, data", [
    (calibrate_eye_to_hand, _eye_to_hand_data),
    (calibrate_eye_in_hand, _eye_in_hand_data),
])
def test_bad_inputs_raise_one_line_errors(calibrate, data):
    X_0N, X_meas = data(6, seed=4)
    second = "X_CM_list" if calibrate is calibrate_eye_to_hand else "X_CO_list"

    def raises(pattern, *args, **kwargs):
        with pytest.raises(ValueError, match=pattern) as info:
            calibrate(*args, **kwargs)
        assert "\n" not in str(info.value)
        return str(info.value)

    raises("X_0N_list: needs at least 3 poses", X_0N[:2], X_meas[:2])
    raises(f"{second}: has 5 poses, X_0N_list has 6", X_0N, X_meas[:5])
    bad = X_0N.copy()
    bad[2, 0, 3] = np.nan
    raises(r"X_0N_list\[2\]: values must be finite", bad, X_meas)
    bad = X_meas.copy()
    bad[4, 1, 1] = np.inf
    raises(rf"{second}\[4\]: values must be finite", X_0N, bad)
    bad = X_0N.copy()
    bad[1, :3, :3] *= 1.1
    raises(r"X_0N_list\[1\]: not a rigid transform", bad, X_meas)
    raises("X_0N_list: expected a sequence of 4×4 poses", X_0N[:, :3], X_meas)
    raises("method: unknown 'bogus'", X_0N, X_meas, method="bogus")

    # Degenerate motions: every flange rotation about the base's z axis (a
    # turntable), the positions still varied.
    rng = np.random.default_rng(5)
    R0 = rotation_from_theta_u([math.pi, 0.0, 0.0])
    X_0N = np.array([homogeneous(rotation_from_theta_u([0, 0, a]) @ R0,
                                 rng.uniform(-0.3, 0.3, 3) + [0.5, 0, 0.5])
                     for a in np.linspace(-1.0, 1.0, 8)])
    if calibrate is calibrate_eye_to_hand:
        X_meas = np.array([X_C0 @ X @ X_NM for X in X_0N])
    else:
        X_meas = np.array([inverse_pose(X @ X_NC) @ X_0O for X in X_0N])
    message = raises("X_0N_list: the flange poses rotate about parallel axes only",
                     X_0N, X_meas)
    assert "not unique" in message
    # Pure translations: no relative rotation at all.
    X_0N = np.array([homogeneous(R0, [0.5, 0, 0.5] + rng.uniform(-0.3, 0.3, 3))
                     for _ in range(5)])
    raises("X_0N_list: the flange poses all have the same orientation",
           X_0N, X_meas[:5])
