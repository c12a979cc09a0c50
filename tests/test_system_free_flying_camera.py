"""Layer-3 tests of the FreeFlyingCamera system on its own: inputs fixed, outputs
evaluated.

Expected values are computed here independently (Taylor-series matrix exponential,
Drake's RigidTransform math), never copied from the code under test.
"""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import PortDataType

from drake_vs.systems import FreeFlyingCamera
from fixtures_geometry import body_twist_exp, rigid_transform

PERIOD = 0.04

X_WC0 = rigid_transform([0.3, -0.2, 0.5], [0.1, -0.3, 0.2])
TWIST = np.array([0.12, -0.05, 0.2, 0.4, -0.3, 0.7])


def _camera_context(camera, twist):
    context = camera.CreateDefaultContext()
    camera.GetInputPort("camera_twist").FixValue(context, np.asarray(twist, float))
    return context


def _X_WC(camera, context):
    return camera.GetOutputPort("X_WC").Eval(context).GetAsMatrix4()


def test_camera_ports():
    camera = FreeFlyingCamera(period=PERIOD)
    assert camera.num_input_ports() == 1
    assert camera.GetInputPort("camera_twist").size() == 6
    assert camera.GetInputPort("camera_twist").get_data_type() == PortDataType.kVectorValued
    assert camera.GetOutputPort("applied_camera_twist").size() == 6
    assert (camera.GetOutputPort("applied_camera_twist").get_data_type()
            == PortDataType.kVectorValued)
    assert camera.GetOutputPort("X_WC").get_data_type() == PortDataType.kAbstractValued
    assert sorted(camera.get_output_port(i).get_name()
                  for i in range(camera.num_output_ports())) == [
        "X_WC", "applied_camera_twist", "command_scale"]
    assert camera.GetOutputPort("command_scale").size() == 1
    context = _camera_context(camera, np.zeros(6))
    assert isinstance(camera.GetOutputPort("X_WC").Eval(context), RigidTransform)


def test_camera_initial_pose():
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, TWIST)
    npt.assert_allclose(_X_WC(camera, context), X_WC0.GetAsMatrix4(), rtol=0, atol=1e-15)


@pytest.mark.parametrize("num_periods", [1, 5, 12])
def test_camera_constant_twist_matches_exponential(num_periods):
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, TWIST)
    simulator = Simulator(camera, context)
    simulator.AdvanceTo(num_periods * PERIOD)
    expected = X_WC0.GetAsMatrix4() @ body_twist_exp(TWIST, num_periods * PERIOD)
    npt.assert_allclose(_X_WC(camera, context), expected, rtol=0, atol=1e-12)
    # Processing the update at t_N changes the state, not the pose.
    simulator.AdvancePendingEvents()
    npt.assert_allclose(_X_WC(camera, context), expected, rtol=0, atol=1e-12)


def test_camera_every_sample_matches_exponential():
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, TWIST)
    simulator = Simulator(camera, context)
    simulator.Initialize()
    for k in range(1, 8):
        simulator.AdvanceTo(k * PERIOD)
        simulator.AdvancePendingEvents()
        npt.assert_allclose(
            _X_WC(camera, context),
            X_WC0.GetAsMatrix4() @ body_twist_exp(TWIST, k * PERIOD), rtol=0, atol=1e-12)


def test_camera_pure_translation_closed_form():
    v = np.array([0.3, -0.2, 0.5])
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, np.concatenate([v, np.zeros(3)]))
    Simulator(camera, context).AdvanceTo(10 * PERIOD)
    X = camera.GetOutputPort("X_WC").Eval(context)
    # Body-frame velocity: p_WC = p0 + R_WC0 v t, R unchanged.
    npt.assert_allclose(X.translation(),
                        X_WC0.translation() + X_WC0.rotation().multiply(v * 10 * PERIOD),
                        rtol=0, atol=1e-13)
    npt.assert_allclose(X.rotation().matrix(), X_WC0.rotation().matrix(), rtol=0, atol=1e-14)


def test_camera_pure_rotation_about_z_closed_form():
    wz = 0.9
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, [0, 0, 0, 0, 0, wz])
    Simulator(camera, context).AdvanceTo(9 * PERIOD)
    X = camera.GetOutputPort("X_WC").Eval(context)
    expected = X_WC0.multiply(RigidTransform(RotationMatrix.MakeZRotation(wz * 9 * PERIOD)))
    npt.assert_allclose(X.GetAsMatrix4(), expected.GetAsMatrix4(), rtol=0, atol=1e-13)


def test_camera_piecewise_constant_twists_compose():
    twists = [TWIST, np.array([-0.3, 0.1, 0.0, 0.0, 0.5, -0.2]),
              np.array([0.0, 0.0, 0.4, -0.6, 0.0, 0.1])]
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = camera.CreateDefaultContext()
    port = camera.GetInputPort("camera_twist")
    simulator = Simulator(camera, context)
    expected = X_WC0.GetAsMatrix4()
    for k, twist in enumerate(twists):
        port.FixValue(context, twist)  # Held from t_k, after the update at t_k.
        simulator.AdvanceTo((k + 1) * PERIOD)
        simulator.AdvancePendingEvents()
        expected = expected @ body_twist_exp(twist, PERIOD)
        npt.assert_allclose(_X_WC(camera, context), expected, rtol=0, atol=1e-12)


def test_camera_pose_between_samples_depends_on_time():
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, TWIST)
    simulator = Simulator(camera, context)
    k = 3
    simulator.AdvanceTo(k * PERIOD)
    simulator.AdvancePendingEvents()
    X_k = _X_WC(camera, context)
    npt.assert_allclose(X_k, X_WC0.GetAsMatrix4() @ body_twist_exp(TWIST, k * PERIOD), rtol=0, atol=1e-12)
    context.SetTime(k * PERIOD + PERIOD / 2)
    X_mid = _X_WC(camera, context)
    npt.assert_allclose(X_mid, X_k @ body_twist_exp(TWIST, PERIOD / 2), rtol=0, atol=1e-12)
    assert np.max(np.abs(X_mid - X_k)) > 1e-3
    # The simulator gives the same pose mid-period.
    context.SetTime(k * PERIOD)
    simulator.AdvanceTo(k * PERIOD + 0.25 * PERIOD)
    npt.assert_allclose(_X_WC(camera, context),
                        X_k @ body_twist_exp(TWIST, 0.25 * PERIOD), rtol=0, atol=1e-12)


@pytest.mark.parametrize("bad", [
    [np.nan, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, np.inf], [0.1, 0.2, -np.inf, 0, 0, 0.3],
    [np.nan] * 6])
def test_camera_non_finite_command_gives_zero_twist(bad):
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0, max_linear_speed=1.0)
    context = _camera_context(camera, bad)
    applied = camera.GetOutputPort("applied_camera_twist").Eval(context)
    npt.assert_array_equal(applied, np.zeros(6))
    assert camera.GetOutputPort("command_scale").Eval(context)[0] == 0.0  # Rejected.
    simulator = Simulator(camera, context)
    simulator.AdvanceTo(5.5 * PERIOD)
    X = _X_WC(camera, context)
    assert np.all(np.isfinite(X))
    npt.assert_allclose(X, X_WC0.GetAsMatrix4(), rtol=0, atol=1e-15)


def test_camera_applied_twist_unchanged_without_limits():
    camera = FreeFlyingCamera(period=PERIOD)
    context = _camera_context(camera, TWIST * 100.0)
    npt.assert_allclose(camera.GetOutputPort("applied_camera_twist").Eval(context),
                        TWIST * 100.0, rtol=0, atol=0)
    assert camera.GetOutputPort("command_scale").Eval(context)[0] == 1.0


def test_camera_rejects_a_twist_whose_norm_overflows():
    # Each entry finite, ‖v‖² not: the camera cannot apply it, and says so.
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0)
    context = _camera_context(camera, np.full(6, 7e284))
    npt.assert_array_equal(
        camera.GetOutputPort("applied_camera_twist").Eval(context), np.zeros(6))
    assert camera.GetOutputPort("command_scale").Eval(context)[0] == 0.0


@pytest.mark.parametrize("command, max_v, max_w, active", [
    ([1.0, -2.0, 2.0, 0.1, 0.2, -0.2], 0.5, 10.0, "linear"),   # ‖v‖ = 3
    ([0.01, 0.0, 0.02, 3.0, 0.0, -4.0], 1.0, 1.0, "angular"),  # ‖ω‖ = 5
    ([3.0, 0.0, 4.0, 0.0, 6.0, 8.0], 1.0, 1.0, "angular"),     # 5 vs 10: ω wins
])
def test_camera_speed_limits_scale_uniformly(command, max_v, max_w, active):
    command = np.array(command)
    camera = FreeFlyingCamera(period=PERIOD, X_WC_initial=X_WC0,
                              max_linear_speed=max_v, max_angular_speed=max_w)
    context = _camera_context(camera, command)
    applied = camera.GetOutputPort("applied_camera_twist").Eval(context)
    lin, ang = np.linalg.norm(applied[:3]), np.linalg.norm(applied[3:])
    assert lin <= max_v * (1 + 1e-12) and ang <= max_w * (1 + 1e-12)
    if active == "linear":
        npt.assert_allclose(lin, max_v, rtol=1e-12)
    else:
        npt.assert_allclose(ang, max_w, rtol=1e-12)
    # Direction kept: applied = α · command with one α in (0, 1).
    alpha = (applied @ command) / (command @ command)
    assert 0.0 < alpha < 1.0
    npt.assert_allclose(applied, alpha * command, rtol=0, atol=1e-14)
    npt.assert_allclose(camera.GetOutputPort("command_scale").Eval(context)[0], alpha,
                        rtol=1e-12)
    # And the camera moves with the applied twist.
    Simulator(camera, context).AdvanceTo(3 * PERIOD)
    npt.assert_allclose(_X_WC(camera, context),
                        X_WC0.GetAsMatrix4() @ body_twist_exp(applied, 3 * PERIOD), rtol=0, atol=1e-12)


def test_camera_speed_limit_inactive_below_limit():
    camera = FreeFlyingCamera(period=PERIOD, max_linear_speed=10.0, max_angular_speed=10.0)
    context = _camera_context(camera, TWIST)
    npt.assert_allclose(camera.GetOutputPort("applied_camera_twist").Eval(context),
                        TWIST, rtol=1e-15)


@pytest.mark.parametrize("period", [0.0, -1.0, math.nan, math.inf])
def test_camera_bad_period(period):
    with pytest.raises(ValueError, match="period"):
        FreeFlyingCamera(period=period)


@pytest.mark.parametrize("name", ["max_linear_speed", "max_angular_speed"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, -math.inf, True, "1.0"])
def test_camera_bad_speed_limit(name, value):
    with pytest.raises(ValueError, match=name):
        FreeFlyingCamera(period=PERIOD, **{name: value})
    FreeFlyingCamera(period=PERIOD, **{name: math.inf})  # inf: no limit
