"""TargetMotionEstimator in a diagram, sampled as the loops sample it: read at
t_k before the events there (what the controller's update reads), against the
layer-2 estimates applied by hand to the same inputs."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from drake_vs.control.tracking import ConstantVelocityKalman, known_error_rate
from drake_vs.systems import TargetMotionEstimator

K, DT = 4, 0.04
RNG = np.random.default_rng(11)
L = RNG.normal(size=(K, 6))
B = np.array([0.02, -0.01, 0.03, 0.0])
X_CO = RigidTransform(RollPitchYaw(0.1, -0.2, 0.3), [0.05, 0.02, 0.7])
V_WO = np.array([0.02, 0.0, -0.01, 0.0, 0.1, 0.0])


def _twist(k):
    """The twist applied over [t_{k−1}, t_k] (varying, so that L v_c matters)."""
    return 0.05 * np.array([np.sin(k), np.cos(2 * k), 0.3, -0.2, np.sin(3 * k), 0.1])


def _error(k):
    """e(t_k) of ė = L v_c + b from e(0), v_c = _twist(j) over [t_{j−1}, t_j]."""
    e = np.array([0.1, -0.2, 0.05, 0.0])
    for j in range(1, k + 1):
        e = e + DT * (L @ _twist(j) + B)
    return e


class _Signals(LeafSystem):
    """e(t_k), L, the twist over the period ending at t_k, visibility, X_CO, V_WO:
    what the loop's systems present at t_k (held over (t_{k−1}, t_k])."""

    def __init__(self, hidden_samples=()):
        super().__init__()
        self._hidden = set(hidden_samples)

        def sample(context):
            return int(np.ceil(context.get_time() / DT - 1e-9))

        self.DeclareVectorOutputPort("error", K, lambda c, o: o.SetFromVector(
            _error(sample(c))))
        self.DeclareVectorOutputPort("L", 6 * K, lambda c, o: o.SetFromVector(L.ravel()))
        self.DeclareVectorOutputPort("twist", 6, lambda c, o: o.SetFromVector(
            _twist(sample(c))))
        self.DeclareVectorOutputPort("visibility", 2, lambda c, o: o.SetFromVector(
            [0.0 if sample(c) in self._hidden else 1.0, 1.0]))
        self.DeclareAbstractOutputPort(
            "X_CO", lambda: AbstractValue.Make(RigidTransform()),
            lambda c, o: o.set_value(X_CO))
        self.DeclareVectorOutputPort("V_WO", 6, lambda c, o: o.SetFromVector(V_WO))


def _rates(mode, steps=40, hidden_samples=(), **kwargs):
    """∂ê/∂t read at t_0 … t_{steps−1}, before each sample's update."""
    builder = DiagramBuilder()
    signals = builder.AddSystem(_Signals(hidden_samples))
    estimator = builder.AddSystem(TargetMotionEstimator(
        mode=mode, num_features=K, period=DT, num_visibility_flags=2, **kwargs))
    for source, sink in (("error", "error"), ("L", "interaction_matrix"),
                         ("twist", "applied_twist"), ("visibility", "visibility")):
        builder.Connect(signals.GetOutputPort(source), estimator.GetInputPort(sink))
    if mode == "known":
        builder.Connect(signals.GetOutputPort("X_CO"), estimator.GetInputPort("X_CO"))
        builder.Connect(signals.GetOutputPort("V_WO"), estimator.GetInputPort("V_WO"))
    builder.ExportOutput(estimator.GetOutputPort("error_time_derivative"), "rate")
    builder.ExportOutput(estimator.GetOutputPort("error_rate_norm"), "norm")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    simulator.Initialize()
    rates = []
    for k in range(steps):
        if k:
            simulator.AdvanceTo(k * DT)
        rate = diagram.GetOutputPort("rate").Eval(context).copy()
        assert diagram.GetOutputPort("norm").Eval(context)[0] == pytest.approx(
            np.linalg.norm(rate))
        rates.append(rate)
    return np.array(rates)


def test_finite_difference_is_b_from_the_second_sample():
    rates = _rates("finite_difference")
    np.testing.assert_array_equal(rates[0], 0.0)  # No previous sample yet.
    np.testing.assert_allclose(rates[1:], np.tile(B, (len(rates) - 1, 1)), atol=1e-12)


def test_finite_difference_restarts_after_a_lost_sample():
    rates = _rates("finite_difference", steps=12, hidden_samples=(5,))
    np.testing.assert_array_equal(rates[5], 0.0)  # Lost.
    np.testing.assert_array_equal(rates[6], 0.0)  # No valid previous sample.
    np.testing.assert_allclose(rates[7:], np.tile(B, (5, 1)), atol=1e-12)


def test_integral_sums_the_measured_errors_this_one_included():
    mu = 0.3
    rates = _rates("integral", steps=10, hidden_samples=(4,), integral_gain=mu)
    total = np.zeros(K)
    for k in range(10):
        if k != 4:
            total = total + _error(k)
        np.testing.assert_allclose(rates[k], mu * total, atol=1e-12)


def test_kalman_converges_to_b_and_matches_the_filter_stepped_by_hand():
    kalman = ConstantVelocityKalman(period=DT, measurement_noise=1e-3,
                                    acceleration_noise=0.5)
    rates = _rates("kalman", steps=150, kalman=kalman)
    state = np.stack([_error(0), np.zeros(K)])
    np.testing.assert_array_equal(rates[0], 0.0)
    for k in range(1, 150):
        state = kalman.step(state, _error(k), L @ _twist(k))
        np.testing.assert_allclose(rates[k], state[1], atol=1e-12)
    np.testing.assert_allclose(rates[-1], B, atol=1e-9)


def test_known_is_minus_L_times_the_targets_twist_in_the_camera():
    rates = _rates("known", steps=3)
    expected = known_error_rate(L, X_CO.GetAsMatrix4(), V_WO)
    np.testing.assert_allclose(rates, np.tile(expected, (3, 1)), atol=1e-14)


@pytest.mark.parametrize("kwargs, field", [
    (dict(mode="derivative"), "mode"),
    (dict(mode="integral", num_features=0), "num_features"),
    (dict(mode="integral", period=-0.04), "period"),
    (dict(mode="integral", integral_gain=-1.0), "integral_gain"),
    (dict(mode="kalman"), "kalman"),
    (dict(mode="kalman", kalman=ConstantVelocityKalman(
        period=0.05, measurement_noise=1e-3, acceleration_noise=1.0)), "kalman"),
])
def test_bad_arguments_are_refused_naming_them(kwargs, field):
    arguments = dict(num_features=K, period=DT) | kwargs
    with pytest.raises(ValueError, match=field):
        TargetMotionEstimator(**arguments)
