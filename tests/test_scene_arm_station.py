"""The Viper 850 station (kinematic and dynamic), camera IK, the frame-pose reader
and the position-limit velocity bounds."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_vs.control.joint_limits import position_limited_velocity_bounds
from drake_vs.scenes.arm import (
    VIPER850_Q_READY,
    VIPER850_X_6C,
    viper850_forward_kinematics,
)
from drake_vs.scenes.arm_station import AddArmStation, PdGains
from drake_vs.scenes.camera_ik import solve_camera_ik
from drake_vs.systems.frame_pose import FramePoseFromPositions

X_WO = RigidTransform(RollPitchYaw(0, 0, math.pi), [0.48, 0.0, 0.005])
QDOT = np.array([0.10, -0.05, 0.08, 0.2, -0.15, 0.3])


def _station_diagram(dynamics, **kwargs):
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=X_WO, q_initial=VIPER850_Q_READY,
                            dynamics=dynamics, **kwargs)
    builder.ExportInput(station.velocity_command, "velocity_command")
    builder.ExportOutput(station.position, "position")
    builder.ExportOutput(station.desired_position, "desired_position")
    return builder.Build(), station


def _run(diagram, qdot, t):
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.GetInputPort("velocity_command").FixValue(context, qdot)
    simulator.AdvanceTo(t)
    return (diagram.GetOutputPort("position").Eval(context),
            diagram.GetOutputPort("desired_position").Eval(context))


def test_kinematic_station_integrates_the_command_exactly():
    diagram, _ = _station_diagram("kinematic")
    q, q_d = _run(diagram, QDOT, 0.5)
    np.testing.assert_allclose(q, np.array(VIPER850_Q_READY) + 0.5 * QDOT, atol=1e-12)
    np.testing.assert_array_equal(q, q_d)


def test_dynamic_station_tracks_the_integrated_command():
    diagram, station = _station_diagram("dynamic")
    assert station.dynamic_plant.time_step() == 1e-3
    q, q_d = _run(diagram, QDOT, 0.5)
    np.testing.assert_allclose(q_d, np.array(VIPER850_Q_READY) + 0.5 * QDOT, atol=1e-12)
    # PD with the velocity fed forward: the lag is well under a milliradian.
    assert np.abs(q - q_d).max() < 1e-3
    # Without a command the arm holds its pose (gravity compensated, no drift).
    q, _ = _run(diagram, np.zeros(6), 0.5)
    np.testing.assert_allclose(q, VIPER850_Q_READY, atol=1e-9)


def test_dynamic_station_holds_even_with_weak_gains_as_gravity_is_off():
    # Gains this weak could not hold the 25 kg arm against gravity (kp = 1 N·m/rad);
    # with the arm's gravity off (perfect compensation) nothing moves at all.
    diagram, station = _station_diagram("dynamic", pd_gains=PdGains(kp=[1.0], kd=[0.1]))
    assert not station.dynamic_plant.is_gravity_enabled(station.arm)
    q, _ = _run(diagram, np.zeros(6), 0.2)
    np.testing.assert_allclose(q, VIPER850_Q_READY, atol=1e-9)


def _camera_height(station, q):
    context = station.plant.CreateDefaultContext()
    station.plant.SetPositions(context, q)
    return station.plant.CalcRelativeTransform(
        context, station.plant.world_frame(), station.camera_frame).translation()[2]


def test_dynamic_arm_is_stopped_by_the_floor_the_kinematic_one_passes_through():
    # Shoulder forward at 0.6 rad/s from the ready pose for 3 s: drawn kinematically
    # the camera ends 13 cm under the floor; the dynamic plant's contact (its own
    # SceneGraph) stops the arm on it, the camera still above it and held there.
    command = np.array([0.0, 0.6, 0.0, 0.0, 0.0, 0.0])
    diagram, station = _station_diagram("kinematic")
    q, _ = _run(diagram, command, 3.0)
    assert _camera_height(station, q) < -0.1
    diagram, station = _station_diagram("dynamic", time_step=2e-3)
    q, q_d = _run(diagram, command, 3.0)
    assert q_d[1] - q[1] > 0.4                      # far behind its desired q
    assert 0.0 < _camera_height(station, q) < 0.1


@pytest.mark.parametrize("kwargs, match", [
    (dict(dynamics="floating"), "dynamics"),
    (dict(q_initial=[0.0] * 5), "q_initial"),
    (dict(q_initial=[np.nan] * 6), "q_initial"),
    (dict(dynamics="dynamic", time_step=-1e-3), "time_step"),
    (dict(dynamics="dynamic", time_step=np.inf), "time_step"),
    (dict(dynamics="dynamic", pd_gains=PdGains(kp=[np.nan] * 6)), "kp"),
    (dict(dynamics="dynamic", pd_gains=PdGains(kp=[1.0, 2.0])), "kp"),
    (dict(dynamics="dynamic", pd_gains=PdGains(kd=[-1.0])), "kd"),
])
def test_bad_station_arguments_raise(kwargs, match):
    arguments = dict(X_WO=X_WO, q_initial=VIPER850_Q_READY)
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=match):
        AddArmStation(DiagramBuilder(), **arguments)


def test_camera_ik_reaches_the_pose_by_independent_forward_kinematics():
    _, station = _station_diagram("kinematic")
    X_CO_goal = RigidTransform(RollPitchYaw(math.pi + 0.1, -0.05, 0.4), [0.02, -0.03, 0.5])
    q = solve_camera_ik(station.plant, station.arm, station.camera_frame,
                        station.plate_frame, X_CO_goal, VIPER850_Q_READY)
    X_WC = viper850_forward_kinematics(q) @ VIPER850_X_6C  # DH, not the plant.
    X_CO = np.linalg.inv(X_WC) @ X_WO.GetAsMatrix4()
    np.testing.assert_allclose(X_CO, X_CO_goal.GetAsMatrix4(), atol=1e-9)
    # FramePoseFromPositions gives the same X_CO from q.
    reader = FramePoseFromPositions(plant=station.plant, model_instance=station.arm,
                                    frame_A=station.camera_frame,
                                    frame_B=station.plate_frame, output_name="X_CO")
    context = reader.CreateDefaultContext()
    reader.get_input_port().FixValue(context, q)
    np.testing.assert_allclose(reader.GetOutputPort("X_CO").Eval(context).GetAsMatrix4(),
                               X_CO, atol=1e-9)


def test_camera_ik_raises_for_an_unreachable_pose():
    _, station = _station_diagram("kinematic")
    far = RigidTransform(RollPitchYaw(math.pi, 0, 0), [0, 0, 3.0])
    with pytest.raises(ValueError, match="did not converge"):
        solve_camera_ik(station.plant, station.arm, station.camera_frame,
                        station.plate_frame, far, VIPER850_Q_READY)


def test_position_limited_bounds():
    q_lower, q_upper = np.array([-1.0, -1.0, -np.inf]), np.array([1.0, 1.0, np.inf])
    v_lower, v_upper = np.full(3, -2.0), np.full(3, 2.0)
    tau = 0.1
    # Far from the limits: the velocity limits; 0.05 from the upper: 0.5 rad/s that way.
    lower, upper = position_limited_velocity_bounds(
        [0.0, 0.95, 5.0], q_lower, q_upper, v_lower, v_upper, tau)
    np.testing.assert_allclose(lower, [-2.0, -2.0, -2.0])
    np.testing.assert_allclose(upper, [2.0, 0.5, 2.0])
    # At (or past) a limit: no motion outward, full speed back.
    lower, upper = position_limited_velocity_bounds(
        [1.0, -1.2, 0.0], q_lower, q_upper, v_lower, v_upper, tau)
    np.testing.assert_allclose(upper, [0.0, 2.0, 2.0])
    np.testing.assert_allclose(lower, [-2.0, 0.0, -2.0])
    # Euler steps of h ≤ τ at the bound approach the limit and never cross it.
    q = np.array([0.0, 0.0, 0.0])
    for _ in range(200):
        _, upper = position_limited_velocity_bounds(q, q_lower, q_upper, v_lower,
                                                    v_upper, tau)
        q = q + (1 / 30) * upper
        assert np.all(q[:2] <= 1.0)
    assert q[0] > 1.0 - 1e-9
    with pytest.raises(ValueError, match="time_constant"):
        position_limited_velocity_bounds(q, q_lower, q_upper, v_lower, v_upper, 0.0)
