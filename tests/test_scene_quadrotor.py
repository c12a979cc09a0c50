"""The quadrotor scene and its velocity-tracking LQR (layer 4, issue 13, 34.10):
the model's forces against Newton–Euler by hand, hover as an equilibrium, the
linearisation, the closed loop (regulation, velocity and yaw-rate tracking,
thrust limits), the parameter checks and the down-looking camera."""

import time

import numpy as np
import pytest
from pydrake.common.schema import Transform
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Linearize, VectorLogSink
from pydrake.systems.sensors import CameraConfig

from drake_vs.features.points import project_points
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.scenes.quadrotor import (
    AddQuadrotor,
    MakeQuadrotorDynamics,
    QuadrotorParams,
    hover_thrust,
)
from drake_vs.scenes.quadrotor_control import AddQuadrotorVelocityController
from drake_vs.scenes.rgbd_camera import AddRgbdCamera, CameraModelFromConfig
from drake_vs.systems import FeatureDetector

G = 9.81
M, L, I = 0.775, 0.15, np.array([0.0015, 0.0025, 0.0035])
KM = 0.0245
HOVER_Z = 1.5


def _derivatives(command, rpy=(0.0, 0.0, 0.0)):
    """The plant's state derivative [q̇; v̇] at rest at (rpy, p = (0, 0, 1.5))."""
    builder = DiagramBuilder()
    quad = AddQuadrotor(builder, X_WB_initial=RigidTransform(RollPitchYaw(rpy),
                                                             [0.0, 0.0, HOVER_Z]))
    source = builder.AddSystem(ConstantVectorSource(np.asarray(command, float)))
    builder.Connect(source.get_output_port(), quad.rotor_command)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = quad.plant.GetMyContextFromRoot(context)
    return quad.plant.EvalTimeDerivatives(plant_context).CopyToVector()


def test_free_fall_without_thrust_accelerates_at_minus_g():
    xdot = _derivatives(np.zeros(4))
    np.testing.assert_allclose(xdot[9:12], [0.0, 0.0, -G], atol=1e-9)
    np.testing.assert_allclose(xdot[6:9], 0.0, atol=1e-9)


def test_hover_thrust_is_an_equilibrium():
    assert hover_thrust(QuadrotorParams()) == pytest.approx(M * G / 4)
    xdot = _derivatives(np.full(4, M * G / 4))
    np.testing.assert_allclose(xdot, 0.0, atol=1e-9)
    # A commanded negative thrust is clipped to 0: free fall, not a push down.
    xdot = _derivatives(np.full(4, -5.0))
    np.testing.assert_allclose(xdot[9:12], [0.0, 0.0, -G], atol=1e-9)


def test_rotor_layout_and_moments_match_newton_euler_by_hand():
    """'+' layout: rotor 0 at (L, 0), 1 at (0, L), 2 at (−L, 0), 3 at (0, −L);
    reaction moments +kM, −kM, +kM, −kM about +z_B."""
    u0, du = M * G / 4, 0.2
    xdot = _derivatives(np.array([u0 + du, u0, u0, u0]))    # front pushes up
    np.testing.assert_allclose(xdot[6:9], [0.0, -L * du / I[1], KM * du / I[2]],
                               rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(xdot[11], du / M, rtol=1e-9)
    xdot = _derivatives(np.array([u0, u0 + du, u0, u0]))    # left pushes up
    np.testing.assert_allclose(xdot[6:9], [L * du / I[0], 0.0, -KM * du / I[2]],
                               rtol=1e-9, atol=1e-9)
    # Rolled by φ about +x: z_B = (0, −sin φ, cos φ) in W, so the hover thrust
    # m g along z_B gives a = g z_B − g z_W.
    roll = 0.1
    xdot = _derivatives(np.full(4, u0), rpy=(roll, 0.0, 0.0))
    np.testing.assert_allclose(xdot[9:12], [0.0, -G * np.sin(roll),
                                            G * (np.cos(roll) - 1.0)], atol=1e-9)


def test_linearisation_about_hover_has_12_controllable_states():
    dynamics, _ = MakeQuadrotorDynamics()
    context = dynamics.CreateDefaultContext()
    dynamics.get_input_port().FixValue(context, np.full(4, M * G / 4))
    context.SetContinuousState(np.r_[np.zeros(5), HOVER_Z, np.zeros(6)])
    linear = Linearize(dynamics, context)
    A, B = linear.A(), linear.B()
    assert A.shape == (12, 12) and B.shape == (12, 4)
    controllability = np.hstack([np.linalg.matrix_power(A, i) @ B for i in range(12)])
    assert np.linalg.matrix_rank(controllability) == 12
    # The hand linearisation: v̇_x = g θ, v̇_y = −g φ, v̇_z = Σu / m.
    assert A[9, 1] == pytest.approx(G) and A[10, 0] == pytest.approx(-G)
    np.testing.assert_allclose(B[11], 1.0 / M)


def _fly(velocity_reference, duration, *, X_WB_initial, reference_initial=None,
         params=None):
    builder = DiagramBuilder()
    quad = AddQuadrotor(builder, params=params, X_WB_initial=X_WB_initial)
    controller = AddQuadrotorVelocityController(
        builder, quad, reference_initial=reference_initial)
    source = builder.AddSystem(ConstantVectorSource(np.asarray(velocity_reference,
                                                               float)))
    builder.Connect(source.get_output_port(),
                    controller.GetInputPort("velocity_reference"))
    logs = {}
    for name, port, size in (("x", quad.state, 12), ("u", quad.applied_thrust, 4),
                             ("command", controller.GetOutputPort("rotor_command"),
                              4)):
        logs[name] = builder.AddSystem(VectorLogSink(size))
        builder.Connect(port, logs[name].get_input_port())
    simulator = Simulator(builder.Build())
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    wall = time.perf_counter() - start
    context = simulator.get_context()
    t = logs["x"].FindLog(context).sample_times()
    return (t, logs["x"].FindLog(context).data(), logs["u"].FindLog(context).data(),
            logs["command"].FindLog(context).data(), wall, quad.params)


def test_lqr_returns_from_a_03_m_offset_and_stays():
    """Settles (position error < 1 cm for good) within 2 s; measured ≈ 1.5 s."""
    t, x, u, _, wall, params = _fly(
        np.zeros(4), 6.0, X_WB_initial=RigidTransform([0.3, 0.0, HOVER_Z]),
        reference_initial=[0.0, 0.0, HOVER_Z, 0.0])
    error = np.linalg.norm(x[3:6] - np.array([[0.0], [0.0], [HOVER_Z]]), axis=0)
    assert error[0] == pytest.approx(0.3)
    assert error[t >= 2.0].max() < 0.01
    assert error[-1] < 1e-4
    assert np.abs(x[0:2]).max() < 0.3  # modest tilt on the way
    assert u.min() >= 0.0 and u.max() <= params.max_thrust
    print(f"\nquadrotor LQR: 6 s simulated in {wall:.3f} s wall "
          f"({6.0 / wall:.0f}x real time)")


def test_a_constant_velocity_command_is_tracked():
    v_ref = np.array([0.5, -0.2, 0.1])
    t, x, u, _, _, params = _fly(np.r_[v_ref, 0.0], 6.0,
                                 X_WB_initial=RigidTransform([0.0, 0.0, HOVER_Z]))
    late = t >= 4.0
    assert np.abs(x[9:12, late] - v_ref[:, None]).max() < 1e-3
    # And it follows the integrated reference: p(t) ≈ p0 + v_ref t.
    np.testing.assert_allclose(x[3:6, -1], np.r_[0.0, 0.0, HOVER_Z] + 6.0 * v_ref,
                               atol=1e-2)
    assert u.min() >= 0.0 and u.max() <= params.max_thrust


def test_a_yaw_rate_command_turns_it_and_velocity_tracks_at_any_heading():
    rate, v_x = 0.5, 0.4
    t, x, _, _, _, _ = _fly([v_x, 0.0, 0.0, rate], 8.0,
                            X_WB_initial=RigidTransform([0.0, 0.0, HOVER_Z]))
    late = t >= 4.0
    np.testing.assert_allclose(x[8, late], rate, atol=1e-3)      # ω_z
    assert x[2, -1] == pytest.approx(rate * 8.0, abs=0.02)      # 4 rad: past 180°
    velocity_error = x[9:12, late] - np.array([[v_x], [0.0], [0.0]])
    assert np.abs(velocity_error).max() < 2e-3


def test_thrust_is_clipped_to_its_limits_when_the_controller_asks_too_much():
    """A tight limit (1.5 × hover) and a start 1 m off and turned by 1 rad."""
    params = QuadrotorParams(max_thrust=1.5 * M * G / 4)
    t, x, u, command, _, _ = _fly(
        np.zeros(4), 8.0, params=params,
        X_WB_initial=RigidTransform([1.0, 0.0, HOVER_Z + 1.0]),
        reference_initial=[0.0, 0.0, HOVER_Z, 1.0])
    assert command.max() > params.max_thrust   # it asked for more ...
    assert u.min() >= 0.0 and u.max() <= params.max_thrust + 1e-12  # ... got this
    np.testing.assert_allclose(x[3:6, -1], [0.0, 0.0, HOVER_Z], atol=0.01)
    assert x[2, -1] == pytest.approx(1.0, abs=0.01)


def test_a_motor_lag_still_settles():
    params = QuadrotorParams(motor_time_constant=0.02)
    t, x, u, _, _, _ = _fly(np.zeros(4), 6.0, params=params,
                            X_WB_initial=RigidTransform([0.3, 0.0, HOVER_Z]),
                            reference_initial=[0.0, 0.0, HOVER_Z, 0.0])
    error = np.linalg.norm(x[3:6] - np.array([[0.0], [0.0], [HOVER_Z]]), axis=0)
    assert error[t >= 3.0].max() < 0.01
    assert u.min() >= 0.0


@pytest.mark.parametrize("change, field", [
    ({"mass": 0.0}, "quadrotor.mass"),
    ({"mass": -1.0}, "quadrotor.mass"),
    ({"inertia": [0.0015, 0.0, 0.0035]}, "quadrotor.inertia"),
    ({"inertia": [0.0015, 0.0025]}, "quadrotor.inertia"),
    ({"inertia": [0.001, 0.001, 0.01]}, "quadrotor.inertia"),
    ({"max_thrust": 1.5}, "quadrotor.max_thrust"),        # 4 × 1.5 < 0.775 g
    ({"motor_time_constant": -0.01}, "quadrotor.motor_time_constant"),
    ({"arm_length": 0.0}, "quadrotor.arm_length"),
    ({"kF": float("nan")}, "quadrotor.kF"),
])
def test_bad_params_are_refused_naming_the_field(change, field):
    params = QuadrotorParams(**change)
    with pytest.raises(ValueError, match=f"^{field}:") as info:
        params.Validate()
    assert "\n" not in str(info.value)
    with pytest.raises(ValueError, match=field):
        AddQuadrotor(DiagramBuilder(), params=params)


def test_default_params_are_valid_and_the_model_has_them():
    QuadrotorParams().Validate()
    params = QuadrotorParams(mass=1.0, arm_length=0.2, inertia=[0.002, 0.003, 0.004])
    builder = DiagramBuilder()
    quad = AddQuadrotor(builder, params=params)
    context = quad.plant.CreateDefaultContext()
    assert quad.plant.CalcTotalMass(context, [quad.instance]) == pytest.approx(1.0)
    inertia = quad.body.CalcSpatialInertiaInBodyFrame(context).CalcRotationalInertia()
    np.testing.assert_allclose(np.diag(inertia.CopyToFullMatrix3()),
                               [0.002, 0.003, 0.004])
    assert quad.plant.num_positions() == 6 and quad.plant.num_velocities() == 6


@pytest.mark.parametrize("tilt", [0.0, 0.3])
def test_the_camera_looks_down_with_the_image_top_forward(tilt):
    builder = DiagramBuilder()
    quad = AddQuadrotor(builder, camera_tilt=tilt)
    context = quad.plant.CreateDefaultContext()
    R_WC = quad.plant.CalcRelativeTransform(
        context, quad.plant.world_frame(), quad.camera_frame).rotation().matrix()
    np.testing.assert_allclose(R_WC[:, 2], [np.sin(tilt), 0.0, -np.cos(tilt)],
                               atol=1e-12)                       # optical axis
    np.testing.assert_allclose(R_WC[:, 0], [0.0, -1.0, 0.0], atol=1e-12)  # right


def test_a_rendered_frame_from_15_m_sees_the_four_disks():
    builder = DiagramBuilder()
    quad = AddQuadrotor(builder, X_WB_initial=RigidTransform(
        RollPitchYaw(0.0, 0.0, 0.4), [0.03, -0.02, HOVER_Z]))
    config = CameraConfig(name="down", width=320, height=240,
                          focal=CameraConfig.FovDegrees(y=30), depth=True,
                          z_near=0.05, z_far=5.0)
    config.X_PB = Transform(base_frame="quadrotor::camera_optical")
    sensor = AddRgbdCamera(builder, config)
    camera = CameraModelFromConfig(config)
    detector = builder.AddSystem(FeatureDetector(camera=camera))
    builder.Connect(sensor.GetOutputPort("color_image"),
                    detector.GetInputPort("color_image"))
    builder.Connect(sensor.GetOutputPort("depth_image_32f"),
                    detector.GetInputPort("depth_image_32f"))
    source = builder.AddSystem(ConstantVectorSource(np.full(4, M * G / 4)))
    builder.Connect(source.get_output_port(), quad.rotor_command)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = quad.plant.GetMyContextFromRoot(context)
    X_CO = quad.plant.CalcRelativeTransform(plant_context, quad.camera_frame,
                                            quad.plate_frame)
    detector_context = detector.GetMyContextFromRoot(context)
    status = detector.GetOutputPort("status").Eval(detector_context)
    features = detector.GetOutputPort("features").Eval(detector_context)
    depths = detector.GetOutputPort("depths").Eval(detector_context)
    assert status[0] == 0
    assert np.all(detector.GetOutputPort("visibility").Eval(detector_context) == 1)
    s_true, Z_true = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    pixel_error = (features - s_true).reshape(-1, 2) * [camera.focal_x, camera.focal_y]
    assert np.abs(pixel_error).max() < 0.5
    np.testing.assert_allclose(depths, Z_true, atol=5e-3)
    assert Z_true == pytest.approx(np.full(4, HOVER_Z - 0.03 - 0.005), abs=1e-9)
