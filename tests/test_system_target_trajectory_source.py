"""TargetTrajectorySource and the target motion configs, against independent truth:
a Taylor-series matrix exponential, the closed form of the sinusoid, finite
differences of the pose, and the waypoints themselves."""

import dataclasses
import math
import typing

import numpy as np
import pytest
from pydrake.common.schema import Rotation, Transform
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import DiagramBuilder

from drake_vs.loops.target_configs import (
    ConstantVelocity,
    Fixed,
    Sinusoid,
    Waypoints,
)
from drake_vs.systems.target_trajectory_source import TargetTrajectorySource
from fixtures_reference_math import expm_taylor, twist_matrix

X_WO_INITIAL = RigidTransform(RollPitchYaw(0.2, -0.3, 0.5), [0.1, -0.2, 1.0])
# Central differences of the pose: truncation ~ h²/6 |d³X/dt³| ≈ h²/6 (2πf)² |V|
# ≈ 1e-10 / 6 · 57 · 1.7 ≈ 2e-9 for the sinusoid (the fastest motion here), rounding
# ~ ε / h ≈ 2e-11; a frame error (world for body) is ≳ 0.1. Hence 1e-8.
H = 1e-5
FD_TOL = 1e-8


def _outputs(source, t):
    context = source.CreateDefaultContext()
    context.SetTime(t)
    X = source.GetOutputPort("X_WO").Eval(context).GetAsMatrix4()
    return X, source.GetOutputPort("V_WO").Eval(context)


def _body_twist_fd(source, t, h=H):
    """(v, ω) in O from X⁻¹ dX/dt, dX/dt by central differences of X_WO."""
    X = _outputs(source, t)[0]
    dX = (_outputs(source, t + h)[0] - _outputs(source, t - h)[0]) / (2 * h)
    M = np.linalg.inv(X) @ dX  # [[ [ω]×, v ], [0, 0]]
    return np.concatenate([M[:3, 3], [M[2, 1], M[0, 2], M[1, 0]]])


def _source(config, X_WO_initial=X_WO_INITIAL):
    config.Validate()
    return TargetTrajectorySource(config.MakeMotion(), X_WO_initial=X_WO_initial)


def test_fixed_holds_the_initial_pose():
    source = _source(Fixed())
    for t in (0.0, 1.0, 100.0):
        X, V = _outputs(source, t)
        np.testing.assert_array_equal(X, X_WO_INITIAL.GetAsMatrix4())
        np.testing.assert_array_equal(V, np.zeros(6))


def test_source_has_its_ports_and_no_state():
    source = _source(Fixed())
    assert [source.get_output_port(i).get_name()
            for i in range(source.num_output_ports())] == ["X_WO", "V_WO", "target_pose"]
    assert source.num_input_ports() == 0
    context = source.CreateDefaultContext()
    assert context.num_total_states() == 0
    builder = DiagramBuilder()
    builder.AddSystem(source)
    builder.Build()


@pytest.mark.parametrize("t", [0.0, 0.3, 1.7])
def test_constant_velocity_pose_is_the_exponential_of_the_twist(t):
    twist = [0.05, -0.02, 0.1, 0.3, -0.2, 0.4]
    source = _source(ConstantVelocity(twist=twist))
    X, V = _outputs(source, t)
    expected = X_WO_INITIAL.GetAsMatrix4() @ expm_taylor(twist_matrix(twist) * t)
    np.testing.assert_allclose(X, expected, atol=1e-12)
    np.testing.assert_allclose(V, twist, atol=0)
    np.testing.assert_allclose(_body_twist_fd(source, t), twist, atol=FD_TOL)


SINUSOID = Sinusoid(amplitude=[0.02, 0.0, -0.03, 0.1, 0.05, -0.2], frequency_hz=1.2,
                    phase_deg=30.0)


@pytest.mark.parametrize("t", [0.0, 0.11, 0.5, 2.3])
def test_sinusoid_pose_is_its_closed_form_and_velocity_its_derivative(t):
    source = _source(SINUSOID)
    X, V = _outputs(source, t)
    A = np.array(SINUSOID.amplitude)
    sigma = math.sin(2 * math.pi * SINUSOID.frequency_hz * t + math.radians(30.0))
    expected = X_WO_INITIAL.GetAsMatrix4() @ expm_taylor(twist_matrix(A) * sigma)
    np.testing.assert_allclose(X, expected, atol=1e-12)
    np.testing.assert_allclose(V, _body_twist_fd(source, t), atol=FD_TOL)


def test_sinusoid_is_periodic_and_centred_on_the_initial_pose():
    config = dataclasses.replace(SINUSOID, phase_deg=0.0)
    source = _source(config)
    period = 1.0 / config.frequency_hz
    for t in (0.0, 0.5 * period, period):
        np.testing.assert_allclose(_outputs(source, t)[0], X_WO_INITIAL.GetAsMatrix4(),
                                   atol=1e-12)


def _transform(rpy_deg, p):
    return Transform(rotation=Rotation.Rpy(deg=rpy_deg), translation=p)


WAYPOINTS = Waypoints(
    times=[0.0, 0.8, 2.0, 3.0],
    poses=[_transform([0, 0, 0], [0, 0, 0]), _transform([10, 0, 20], [0.05, 0.0, 0.0]),
           _transform([-5, 15, 40], [0.1, 0.05, -0.02]),
           _transform([0, 0, 10], [0.0, 0.1, 0.0])])


def test_waypoints_pass_through_each_pose_at_its_time():
    source = _source(WAYPOINTS)
    for t, pose in zip(WAYPOINTS.times, WAYPOINTS.poses):
        expected = X_WO_INITIAL.multiply(pose.GetDeterministicValue()).GetAsMatrix4()
        np.testing.assert_allclose(_outputs(source, t)[0], expected, atol=1e-12)
    # Held before the first and after the last, at rest.
    X_end, V_end = _outputs(source, 10.0)
    np.testing.assert_allclose(X_end, _outputs(source, 3.0)[0], atol=1e-15)
    np.testing.assert_array_equal(V_end, np.zeros(6))
    np.testing.assert_array_equal(_outputs(source, -1.0)[1], np.zeros(6))


# Away from the waypoints: slerp turns at a constant ω a segment, so ω jumps there
# (the position is C¹ and its velocity does not).
@pytest.mark.parametrize("t", [0.1, 0.5, 1.3, 2.2, 2.9])
def test_waypoint_velocity_is_the_derivative_of_its_pose(t):
    source = _source(WAYPOINTS)
    V = _outputs(source, t)[1]
    np.testing.assert_allclose(V, _body_twist_fd(source, t), atol=FD_TOL)
    assert np.linalg.norm(V[3:]) > 1e-3  # It turns: the frames are exercised.


def test_waypoints_start_and_end_at_rest_in_translation():
    source = _source(WAYPOINTS)
    for t in (0.0, 3.0):
        np.testing.assert_allclose(_outputs(source, t)[1][:3], np.zeros(3), atol=1e-12)


@pytest.mark.parametrize("config, field", [
    (ConstantVelocity(twist=[0, 0, 0, 0, 0]), "target.twist"),
    (ConstantVelocity(twist=[0, 0, float("nan"), 0, 0, 0]), "target.twist[2]"),
    (ConstantVelocity(twist=[20.0, 0, 0, 0, 0, 0]), "target.twist"),
    (ConstantVelocity(twist=[0, 0, 0, 0, 0, 11.0]), "target.twist"),
    (Sinusoid(amplitude=[0, 0, 2.0, 0, 0, 0]), "target.amplitude[2]"),
    (Sinusoid(amplitude=[0, 0, 0, 0, 0, 3.2]), "target.amplitude"),
    (Sinusoid(amplitude=[0, 0, float("inf"), 0, 0, 0]), "target.amplitude[2]"),
    (Sinusoid(frequency_hz=0.0), "target.frequency_hz"),
    (Sinusoid(frequency_hz=50.0), "target.frequency_hz"),
    (Sinusoid(phase_deg=float("nan")), "target.phase_deg"),
    (Waypoints(times=[0.0], poses=[Transform()]), "target.times"),
    (Waypoints(times=[0.0, 1.0, 2.0], poses=[Transform()] * 2), "target.poses"),
    (Waypoints(times=[0.0, 1.0, 1.0], poses=[Transform()] * 3), "target.times[2]"),
    (Waypoints(times=[0.0, float("nan")], poses=[Transform()] * 2), "target.times[1]"),
    (Waypoints(times=[-1.0, 1.0], poses=[Transform()] * 2), "target.times[0]"),
    (Waypoints(poses=[Transform(), Transform(translation=[1e4, 0, 0])]),
     "target.poses[1].translation"),
])
def test_bad_configs_are_refused_naming_the_field(config, field):
    with pytest.raises(ValueError) as info:
        config.Validate("target")
    message = str(info.value)
    assert message.startswith(field + ":") and "\n" not in message, message


def test_source_refuses_what_is_not_a_motion():
    with pytest.raises(ValueError, match="motion"):
        TargetTrajectorySource(Fixed())
    with pytest.raises(ValueError, match="X_WO_initial"):
        TargetTrajectorySource(Fixed().MakeMotion(), X_WO_initial=np.eye(4))


@dataclasses.dataclass
class _Scenario:
    target: typing.Union[Fixed, ConstantVelocity, Sinusoid, Waypoints] = (
        dataclasses.field(default_factory=Fixed))


@pytest.mark.parametrize("text, expected", [
    ("{}", Fixed()),
    ("target: !Fixed {}", Fixed()),
    ("target: !ConstantVelocity {twist: [0.1, 0, 0, 0, 0, 0.2]}",
     ConstantVelocity(twist=[0.1, 0, 0, 0, 0, 0.2])),
    ("target: !Sinusoid {amplitude: [0, 0, 0.01, 0, 0, 0], frequency_hz: 1.5, "
     "phase_deg: 90}",
     Sinusoid(amplitude=[0, 0, 0.01, 0, 0, 0], frequency_hz=1.5, phase_deg=90.0)),
])
def test_yaml_picks_each_tag(text, expected):
    loaded = yaml_load_typed(schema=_Scenario, data=text).target
    assert loaded == expected
    loaded.Validate()


def test_yaml_loads_waypoints():
    text = """
target: !Waypoints
  times: [0, 1.5]
  poses:
  - {}
  - translation: [0.1, 0, 0]
    rotation: !Rpy {deg: [0, 0, 30]}
"""
    loaded = yaml_load_typed(schema=_Scenario, data=text).target
    assert isinstance(loaded, Waypoints)
    loaded.Validate()
    assert loaded.times == [0.0, 1.5]
    source = TargetTrajectorySource(loaded.MakeMotion())
    expected = RigidTransform(RollPitchYaw(0, 0, math.radians(30)), [0.1, 0, 0])
    np.testing.assert_allclose(_outputs(source, 1.5)[0], expected.GetAsMatrix4(),
                               atol=1e-12)


@pytest.mark.parametrize("t", [0.0, 0.4, 1.3])
def test_target_pose_is_the_translation_and_theta_u_of_X_WO(t):
    source = _source(Sinusoid(amplitude=[0.01, -0.02, 0.03, 0.2, -0.1, 0.3],
                              frequency_hz=0.7))
    context = source.CreateDefaultContext()
    context.SetTime(t)
    pose = source.GetOutputPort("target_pose").Eval(context)
    X_WO = source.CalcPoseAt(t)
    np.testing.assert_allclose(pose[:3], X_WO.translation(), atol=1e-15)
    # θu back to R by Rodrigues' formula (independent of the θu extraction).
    theta = np.linalg.norm(pose[3:])
    u = pose[3:] / theta
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    R = np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K
    np.testing.assert_allclose(R, X_WO.rotation().matrix(), atol=1e-12)
