"""UnicycleBase (drake_vs/systems/unicycle_base.py): the kinematic wheeled base
with a pan camera of 34.10, one system in a simulator."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_vs.control.unicycle import unicycle_step
from drake_vs.systems import UnicycleBase

PERIOD = 0.05


def _simulate(command, duration, **kwargs):
    builder = DiagramBuilder()
    base = builder.AddNamedSystem("base", UnicycleBase(period=PERIOD, **kwargs))
    source = builder.AddSystem(ConstantVectorSource(np.asarray(command, float)))
    builder.Connect(source.get_output_port(), base.get_command_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    return base, base.GetMyContextFromRoot(simulator.get_context())


def test_the_base_integrates_like_the_exact_unicycle_step():
    command = (0.4, 0.7, -0.3)
    start = (0.2, -0.1, 0.3, 0.1)
    base, context = _simulate(command, 1.0 + 1e-9, initial_state=start)
    x, y, theta, pan = start
    for _ in range(21):  # Updates at t = 0, 0.05, ..., 1.0.
        x, y, theta = unicycle_step(x, y, theta, 0.4, 0.7, PERIOD)
        pan += -0.3 * PERIOD
    state = base.GetOutputPort("state").Eval(context)
    np.testing.assert_allclose(state, [x, y, theta, pan], atol=1e-12)
    # The arc of radius v/ω = 0.571 m about the centre it started with.
    centre = np.array(start[:2]) + 0.4 / 0.7 * np.array([-math.sin(0.3),
                                                        math.cos(0.3)])
    assert np.linalg.norm(state[:2] - centre) == pytest.approx(0.4 / 0.7, abs=1e-12)
    np.testing.assert_allclose(base.GetOutputPort("applied_command").Eval(context),
                               command)


def test_a_base_without_pan_joint_takes_two_numbers():
    base, context = _simulate((0.5, 0.0), 1.0 + 1e-9, pan_joint=False,
                              initial_state=(0, 0, 0, 0.4))
    assert base.get_command_input_port().size() == 2
    np.testing.assert_allclose(base.GetOutputPort("state").Eval(context),
                               [0.5 * 1.05, 0.0, 0.0, 0.4], atol=1e-12)


def test_wheel_limits_scale_v_and_omega_uniformly():
    base = UnicycleBase(period=PERIOD, wheel_radius=0.1, axle_width=0.4,
                        max_wheel_speed=10.0, max_pan_rate=0.5)
    # Wheels at (1.0 ± 2.0·0.2)/0.1 = 14 and 6 rad/s: the faster is 1.4× the limit.
    u = base.LimitCommand([1.0, 2.0, -3.0])
    np.testing.assert_allclose(u, [1.0 / 1.4, 2.0 / 1.4, -0.5])
    assert max(abs(w) for w in base.WheelSpeeds(u[0], u[1])) == pytest.approx(10.0)
    assert u[1] / u[0] == pytest.approx(2.0)  # The curvature is kept.
    # Reversing and turning the other way: the same scale.
    np.testing.assert_allclose(base.LimitCommand([-1.0, 2.0, 0.2]),
                               [-1.0 / 1.4, 2.0 / 1.4, 0.2])
    # Within the limits: unchanged; a non-finite command: nothing applied.
    np.testing.assert_allclose(base.LimitCommand([0.5, 1.0, 0.1]), [0.5, 1.0, 0.1])
    np.testing.assert_array_equal(base.LimitCommand([np.nan, 0.0, 0.0]), np.zeros(3))
    # In the simulator the state moves with the limited command.
    base, context = _simulate((1.0, 2.0, -3.0), 0.0, wheel_radius=0.1,
                              axle_width=0.4, max_wheel_speed=10.0, max_pan_rate=0.5)
    expected = unicycle_step(0, 0, 0, 1.0 / 1.4, 2.0 / 1.4, PERIOD)
    np.testing.assert_allclose(base.GetOutputPort("state").Eval(context)[:3],
                               expected, atol=1e-14)


def test_the_poses_put_the_camera_on_the_offset_mast_looking_along_the_pan():
    d, h = 0.25, 0.7
    state = (1.0, -0.5, 0.6, -0.9)
    base = UnicycleBase(period=PERIOD, pan_offset=d, mast_height=h,
                        initial_state=state)
    context = base.CreateDefaultContext()
    X_WB = base.GetOutputPort("X_WB").Eval(context)
    X_WC = base.GetOutputPort("X_WC").Eval(context)
    np.testing.assert_allclose(X_WB.translation(), [1.0, -0.5, 0.0])
    np.testing.assert_allclose(X_WB.rotation().matrix()[:, 0],
                               [math.cos(0.6), math.sin(0.6), 0.0], atol=1e-15)
    # C in B: d ahead along x_B, at the mast's height.
    np.testing.assert_allclose(X_WB.inverse().multiply(X_WC).translation(),
                               [d, 0.0, h], atol=1e-15)
    R = X_WC.rotation().matrix()
    phi = 0.6 - 0.9
    np.testing.assert_allclose(R[:, 2], [math.cos(phi), math.sin(phi), 0.0],
                               atol=1e-15)  # z_C forward along the pan, level.
    np.testing.assert_allclose(R[:, 1], [0.0, 0.0, -1.0], atol=1e-15)  # y_C down.
    assert np.linalg.det(R) == pytest.approx(1.0)
    # The outputs depend on the state only: no feedthrough from the command.
    for name in ("X_WB", "X_WC", "state"):
        assert not base.HasDirectFeedthrough(0, base.GetOutputPort(name).get_index())


@pytest.mark.parametrize("kwargs, field", [
    (dict(wheel_radius=0.0), "wheel_radius"),
    (dict(wheel_radius=-0.1), "wheel_radius"),
    (dict(axle_width=0.0), "axle_width"),
    (dict(mast_height=-1.0), "mast_height"),
    (dict(pan_offset=math.nan), "pan_offset"),
    (dict(max_wheel_speed=0.0), "max_wheel_speed"),
    (dict(max_pan_rate=-1.0), "max_pan_rate"),
    (dict(initial_state=(0, 0, 0)), "initial_state"),
    (dict(pan_joint=1), "pan_joint"),
    (dict(period=0.0), "period"),
])
def test_bad_arguments_are_refused_naming_the_field(kwargs, field):
    kwargs.setdefault("period", PERIOD)
    with pytest.raises(ValueError, match=f"UnicycleBase {field}:"):
        UnicycleBase(**kwargs)
