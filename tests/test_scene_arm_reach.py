"""The build-time check of a moving target's camera path against the Viper 850's
reach and joint limits (drake_vs/scenes/arm_reach.py)."""

import math
import re

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import DiagramBuilder

from drake_vs.scenes.arm import VIPER850_Q_READY, VIPER850_X_6C, viper850_forward_kinematics
from drake_vs.scenes.arm_reach import check_camera_path_reachable
from drake_vs.scenes.arm_station import AddArmStation
from drake_vs.systems.target_trajectory_source import (
    ConstantVelocityMotion,
    TargetTrajectorySource,
)
from fixtures_paths import REPO

X_WO_START = RigidTransform([0.48, 0.0, 0.005])
X_CdO = RigidTransform(RollPitchYaw(math.pi, 0.0, 0.0), [0.0, 0.0, 0.5])
FIELD = "target_motion"


@pytest.fixture(scope="module")
def station():
    return AddArmStation(DiagramBuilder(), X_WO=None, q_initial=VIPER850_Q_READY,
                         moving_target=True)


def _check(station, X_WC_path, times, **kwargs):
    return check_camera_path_reachable(
        FIELD, plant=station.plant, model_instance=station.arm,
        camera_frame=station.camera_frame, X_WC_path=X_WC_path, times=times,
        q_initial=VIPER850_Q_READY, position_lower_limits=station.position_lower_limits,
        position_upper_limits=station.position_upper_limits, **kwargs)


def _camera_path(twist, times):
    source = TargetTrajectorySource(ConstantVelocityMotion(twist), X_WO_START)
    return [source.CalcPoseAt(t).multiply(X_CdO.inverse()) for t in times]


def _turned(X_WC, angle):
    """X_WC turned by ``angle`` about the world z axis (joint 1's axis)."""
    return RigidTransform(RotationMatrix.MakeZRotation(angle)).multiply(X_WC)


def test_a_reachable_path_passes_and_its_joints_put_the_camera_on_it(station):
    times = np.linspace(0.0, 3.0, 31)
    path = _camera_path([0.05, 0.03, 0.0, 0.0, 0.0, 0.2], times)
    q = _check(station, path, times)
    assert q.shape == (31, 6)
    for q_i, X_WC in zip(q, path):
        # Independent truth: the DH forward kinematics and the camera mount.
        X = viper850_forward_kinematics(q_i) @ VIPER850_X_6C
        np.testing.assert_allclose(X, X_WC.GetAsMatrix4(), atol=1e-9)
    assert np.all(q >= station.position_lower_limits)
    assert np.all(q <= station.position_upper_limits)
    # Warm-started: one continuous branch, no joint jumps between samples.
    assert np.abs(np.diff(q, axis=0)).max() < 0.05


def test_a_pose_out_of_reach_raises_naming_the_field_and_its_time(station):
    times = np.linspace(0.0, 0.5, 6)
    path = _camera_path([0.05, 0.0, 0.0, 0.0, 0.0, 0.0], times)
    _check(station, path, times)  # Reachable as it is.
    # 3 m from the base: the arm's links add up to 1.4 m (VIPER850_DH + mount).
    far = path[:3] + [RigidTransform(RotationMatrix(RollPitchYaw(math.pi, 0, 0)),
                                     [3.0, 0.0, 0.5])] + path[4:]
    with pytest.raises(ValueError, match=r"^target_motion: the arm cannot reach the "
                       r"camera pose at t = 0\.3 s") as error:
        _check(station, far, times)
    closest = float(re.search(r"closest it gets is (\S+) m", str(error.value)).group(1))
    assert closest > 3.0 - 1.4


def test_a_pose_past_a_joint_limit_raises_naming_the_joint(station):
    # Turning the camera about the world z axis moves joint 1 alone, by the angle;
    # joint 1 stops at 170° less the station's margin.
    X_WC0 = _camera_path(np.zeros(6), [0.0])[0]
    angles = np.radians(np.arange(0.0, 181.0, 10.0))
    times = np.arange(angles.size, dtype=float)
    path = [_turned(X_WC0, a) for a in angles]
    with pytest.raises(ValueError, match=r"at t = 17 s .*; at a limit: joint1 at "):
        _check(station, path, times)
    q = _check(station, path[:17], times[:17])
    np.testing.assert_allclose(q[:, 0] - q[0, 0], angles[:17], atol=1e-9)
    np.testing.assert_allclose(q[:, 1:] - q[0, 1:], 0.0, atol=1e-9)


@pytest.mark.parametrize("speed", [5.5, 6.0])
def test_a_path_too_fast_for_a_joint_raises_naming_it(station, speed):
    # The Viper's joint 1 limit, read from the URDF text (independent of the plant).
    urdf = (REPO / "models" / "viper850.urdf").read_text()
    joint1 = re.search(r'<joint name="joint1".*?velocity="([^"]+)"', urdf, re.S)
    limit = float(joint1.group(1))
    assert limit == 5.7
    X_WC0 = _camera_path(np.zeros(6), [0.0])[0]
    times = np.arange(20) * 1e-3
    path = [_turned(X_WC0, speed * t) for t in times]  # joint 1 at `speed` rad/s.
    if speed < limit:
        _check(station, path, times)
        return
    with pytest.raises(ValueError, match=(
            r"^target_motion: at t = 0\.001 s the arm cannot keep up: joint1 needs "
            r"6 rad/s .* above its velocity limit 5\.7 rad/s")):
        _check(station, path, times)
    # An explicit limit replaces the plant's.
    _check(station, path, times, velocity_limits=[10.0] * 6)


def test_the_velocity_limits_default_to_the_plants(station):
    X_WC0 = _camera_path(np.zeros(6), [0.0])[0]
    times = np.arange(3) * 1e-3
    path = [_turned(X_WC0, 5.0 * t) for t in times]  # 5 rad/s < 5.7.
    _check(station, path, times)
    with pytest.raises(ValueError, match="joint1 needs 5 rad/s .* limit 4 rad/s"):
        _check(station, path, times, velocity_limits=[4.0] * 6)


@pytest.mark.parametrize("kwargs, match", [
    (dict(times=[0.0, 0.0]), "times: must be strictly increasing"),
    (dict(times=[0.0]), "need ≥ 1 pose and as many times"),
    (dict(X_WC_path=[np.eye(4)] * 2), r"X_WC_path\[0\]: must be a RigidTransform"),
    (dict(velocity_limits=[1.0] * 5), "velocity_limits: expected shape"),
    (dict(velocity_limits=[0.0] * 6), "velocity_limits: must be > 0"),
    (dict(position_lower_limits=[1.0] * 6, position_upper_limits=[0.0] * 6),
     "position_lower_limits: must be ≤"),
    (dict(position_tolerance=0.0), "position_tolerance"),
    (dict(q_initial=[0.0] * 5), "q_initial"),
])
def test_bad_arguments_raise(station, kwargs, match):
    X_WC = _camera_path(np.zeros(6), [0.0])[0]
    arguments = dict(plant=station.plant, model_instance=station.arm,
                     camera_frame=station.camera_frame, X_WC_path=[X_WC, X_WC],
                     times=[0.0, 1.0], q_initial=VIPER850_Q_READY)
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=match):
        check_camera_path_reachable(FIELD, **arguments)
