"""Layer-3 tests of the VisualServoController system on its own: inputs fixed,
outputs evaluated.

Expected values are computed here independently (the law v_c = -λ L̂⁺ (s - s*)
written out with numpy), never copied from the code under test.
"""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.systems.analysis import Simulator

from drake_vs.control.law import AdaptiveGain
from drake_vs.control.status import ServoStatus
from drake_vs.systems import VisualServoController

PERIOD = 0.04

K = 4
S = np.array([0.3, -0.2, 0.1, 0.4])
S_DES = np.array([0.1, 0.1, -0.1, 0.2])
L_PINV = np.arange(6 * K, dtype=float).reshape(6, K) / 10.0 - 1.0
GAIN = 0.7


def _update_once(system, context):
    """Runs the discrete update events due at the context's time (t = 0)."""
    simulator = Simulator(system, context)
    simulator.Initialize()
    simulator.AdvancePendingEvents()
    return simulator


def _controller(**kwargs):
    args = dict(num_features=K, gain=GAIN, period=PERIOD)
    args.update(kwargs)
    return VisualServoController(**args)


def _controller_context(controller, s=S, s_star=S_DES, L_pinv=L_PINV, visibility=None,
                        cond=None):
    context = controller.CreateDefaultContext()
    controller.GetInputPort("features").FixValue(context, np.asarray(s, float))
    controller.GetInputPort("desired_features").FixValue(context, np.asarray(s_star, float))
    controller.GetInputPort("interaction_matrix_pinv").FixValue(
        context, np.asarray(L_pinv, float).ravel())  # row-major 6×k
    if visibility is not None:
        controller.GetInputPort("visibility").FixValue(context, np.asarray(visibility, float))
    if cond is not None:
        controller.GetInputPort("condition_number").FixValue(context, [float(cond)])
    return context


def _outputs(controller, context):
    return (controller.GetOutputPort("camera_twist").Eval(context).copy(),
            controller.GetOutputPort("error").Eval(context).copy(),
            ServoStatus(int(controller.GetOutputPort("status").Eval(context)[0])))


def _expected_twist(gain=GAIN, s=S, s_star=S_DES, L_pinv=L_PINV):
    e = np.asarray(s) - np.asarray(s_star)
    return -gain * (np.asarray(L_pinv) @ e), e


def test_controller_ports():
    controller = _controller(num_visibility_flags=3)
    for name, size in (("features", K), ("desired_features", K),
                       ("interaction_matrix_pinv", 6 * K), ("visibility", 3),
                       ("condition_number", 1)):
        assert controller.GetInputPort(name).size() == size
    for name, size in (("camera_twist", 6), ("error", K), ("status", 1)):
        assert controller.GetOutputPort(name).size() == size
    assert not _controller().HasInputPort("visibility")


def test_controller_law():
    controller = _controller()
    context = _controller_context(controller)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    v_expected, e_expected = _expected_twist()
    npt.assert_allclose(error, e_expected, rtol=0, atol=1e-15)
    npt.assert_allclose(twist, v_expected, rtol=1e-14, atol=1e-15)
    assert np.abs(v_expected).max() > 0.1
    assert status == ServoStatus.OK


def test_controller_feedforward_port():
    controller = _controller()
    assert controller.GetInputPort("error_time_derivative").size() == K
    context = _controller_context(controller)
    de_dt = np.array([0.05, -0.1, 0.2, 0.0])
    controller.GetInputPort("error_time_derivative").FixValue(context, de_dt)
    _update_once(controller, context)
    twist, _, status = _outputs(controller, context)
    v_expected, _ = _expected_twist()
    npt.assert_allclose(twist, v_expected - L_PINV @ de_dt, rtol=1e-14, atol=1e-15)
    assert status == ServoStatus.OK


def test_controller_reports_no_convergence_before_its_start_time():
    # A planned s*(t) starts at s(0): e = 0 there is not convergence.
    for start, expected in ((0.0, ServoStatus.CONVERGED), (1.0, ServoStatus.OK)):
        controller = _controller(convergence_threshold=1e-6, convergence_start_time=start)
        context = _controller_context(controller, s_star=S)
        _update_once(controller, context)
        assert _outputs(controller, context)[2] == expected
    with pytest.raises(ValueError, match="convergence_start_time"):
        _controller(convergence_start_time=-1.0)


def test_controller_row_major_pinv():
    # A non-symmetric 6×k layout: a column-major read would give another twist.
    L_pinv = np.zeros((6, K))
    L_pinv[0, 1] = 1.0  # vx = −λ e_1
    L_pinv[5, 3] = 2.0  # wz = −2 λ e_3
    controller = _controller()
    context = _controller_context(controller, L_pinv=L_pinv)
    _update_once(controller, context)
    twist, _, _ = _outputs(controller, context)
    e = S - S_DES
    npt.assert_allclose(twist, [-GAIN * e[1], 0, 0, 0, 0, -2 * GAIN * e[3]], rtol=0, atol=1e-15)


def test_controller_outputs_are_state_before_first_update():
    controller = _controller(num_visibility_flags=K)
    context = _controller_context(controller, visibility=np.ones(K), cond=10.0)
    twist, error, status = _outputs(controller, context)
    npt.assert_array_equal(twist, np.zeros(6))
    npt.assert_array_equal(error, np.zeros(K))
    assert status == ServoStatus.OK
    for i in range(controller.num_input_ports()):
        for o in range(controller.num_output_ports()):
            assert not controller.HasDirectFeedthrough(i, o), (i, o)
    assert not controller.HasAnyDirectFeedthrough()


def test_controller_holds_its_output_until_the_next_sample():
    controller = _controller()
    context = _controller_context(controller)
    simulator = _update_once(controller, context)
    v0, _, _ = _outputs(controller, context)
    s_new = S + np.array([0.1, -0.05, 0.02, 0.0])
    controller.GetInputPort("features").FixValue(context, s_new)
    simulator.AdvanceTo(0.5 * PERIOD)
    npt.assert_allclose(_outputs(controller, context)[0], v0, rtol=0, atol=0)
    simulator.AdvanceTo(PERIOD)
    simulator.AdvancePendingEvents()
    v1, e1, _ = _outputs(controller, context)
    v_expected, e_expected = _expected_twist(s=s_new)
    npt.assert_allclose(v1, v_expected, rtol=1e-14, atol=1e-15)
    npt.assert_allclose(e1, e_expected, rtol=0, atol=1e-15)


def test_controller_converged():
    s = S_DES + np.array([1e-4, -2e-4, 0.0, 1e-4])
    controller = _controller(convergence_threshold=1e-3)
    context = _controller_context(controller, s=s)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert np.linalg.norm(s - S_DES) < 1e-3
    assert status == ServoStatus.CONVERGED
    npt.assert_allclose(twist, _expected_twist(s=s)[0], rtol=1e-12, atol=1e-17)
    # Just above the threshold: not converged.
    controller = _controller(convergence_threshold=0.5 * np.linalg.norm(s - S_DES))
    context = _controller_context(controller, s=s)
    _update_once(controller, context)
    assert _outputs(controller, context)[2] == ServoStatus.OK


@pytest.mark.parametrize("visibility", [[1, 1, 0, 1], [0, 0, 0, 0], [1, 0, 1, 1]])
def test_controller_features_lost_on_visibility(visibility):
    controller = _controller(num_visibility_flags=4)
    context = _controller_context(controller, visibility=visibility)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.FEATURES_LOST
    npt.assert_array_equal(twist, np.zeros(6))
    assert np.all(np.isfinite(error))


def test_controller_all_visible_is_ok():
    controller = _controller(num_visibility_flags=4)
    context = _controller_context(controller, visibility=np.ones(4))
    _update_once(controller, context)
    twist, _, status = _outputs(controller, context)
    assert status == ServoStatus.OK
    npt.assert_allclose(twist, _expected_twist()[0], rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_controller_features_lost_on_non_finite_features(bad):
    s = S.copy()
    s[2] = bad
    controller = _controller(num_visibility_flags=4)
    context = _controller_context(controller, s=s, visibility=np.ones(4))
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.FEATURES_LOST
    npt.assert_array_equal(twist, np.zeros(6))
    assert np.all(np.isfinite(error))
    # The finite entries of e are still reported.
    npt.assert_allclose(error[[0, 1, 3]], (S - S_DES)[[0, 1, 3]], rtol=0, atol=1e-15)


def test_controller_singular_condition_number():
    controller = _controller()
    context = _controller_context(controller, cond=np.inf)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.SINGULAR
    assert np.all(np.isfinite(twist))
    npt.assert_allclose(twist, _expected_twist()[0], rtol=1e-14, atol=1e-15)
    # A moderate condition number is fine.
    context = _controller_context(controller, cond=50.0)
    _update_once(controller, context)
    assert _outputs(controller, context)[2] == ServoStatus.OK


def test_controller_singular_nan_condition_number():
    controller = _controller()
    context = _controller_context(controller, cond=np.nan)
    _update_once(controller, context)
    twist, _, status = _outputs(controller, context)
    assert status == ServoStatus.SINGULAR
    npt.assert_allclose(twist, _expected_twist()[0], rtol=1e-14, atol=1e-15)


def test_controller_optional_inputs_unconnected():
    controller = _controller(num_visibility_flags=K)
    context = _controller_context(controller)  # visibility, condition_number not fixed
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.OK
    npt.assert_allclose(twist, _expected_twist()[0], rtol=1e-14, atol=1e-15)


def test_controller_singular_nan_pinv():
    L_pinv = L_PINV.copy()
    L_pinv[2, 1] = np.nan
    controller = _controller()
    context = _controller_context(controller, L_pinv=L_pinv)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.SINGULAR
    npt.assert_array_equal(twist, np.zeros(6))
    assert np.all(np.isfinite(error))


def test_controller_set_gain():
    controller = _controller()
    context = _controller_context(controller)
    controller.set_gain(context, 2.5)
    _update_once(controller, context)
    npt.assert_allclose(_outputs(controller, context)[0], _expected_twist(gain=2.5)[0],
                        rtol=1e-14, atol=1e-15)
    # Another context keeps the constructor's gain.
    other = _controller_context(controller)
    _update_once(controller, other)
    npt.assert_allclose(_outputs(controller, other)[0], _expected_twist()[0],
                        rtol=1e-14, atol=1e-15)
    with pytest.raises(ValueError):
        controller.set_gain(context, 0.0)
    with pytest.raises(ValueError):
        controller.set_gain(context, -1.0)


@pytest.mark.parametrize("kwargs, word", [
    (dict(gain=0.0), "gain"), (dict(gain=-1.0), "gain"), (dict(gain=math.nan), "gain"),
    (dict(period=0.0), "period"), (dict(period=-0.04), "period"),
    (dict(period=math.nan), "period"),
    (dict(period=math.inf), "VisualServoController period"),
    (dict(num_features=0), "num_features"), (dict(num_features=-2), "num_features"),
    (dict(num_features=8.0), "num_features"), (dict(num_features=True), "num_features"),
    (dict(convergence_threshold=-1e-6), "convergence_threshold"),
    (dict(convergence_threshold=math.nan), "convergence_threshold"),
    (dict(convergence_start_time=math.inf), "convergence_start_time")])
def test_controller_bad_arguments(kwargs, word):
    with pytest.raises(ValueError, match=word):
        _controller(**kwargs)


# ---------------------------------------------------------------- the gain

def _visp_gain(x, gain_at_zero=4.0, gain_at_infinity=0.4, slope_at_zero=30.0):
    """ViSP's vpAdaptiveGain, written out."""
    a = gain_at_zero - gain_at_infinity
    return a * math.exp(-slope_at_zero / a * x) + gain_at_infinity


def _gain_output(controller, context):
    return controller.GetOutputPort("gain").Eval(context)[0]


def test_controller_gain_port_holds_the_constant_gain():
    controller = _controller()
    assert controller.GetOutputPort("gain").size() == 1
    context = _controller_context(controller)
    assert _gain_output(controller, context) == GAIN  # before the first sample
    _update_once(controller, context)
    assert _gain_output(controller, context) == GAIN
    assert context.get_numeric_parameter(0).size() == 1  # [λ], as before


def test_controller_with_a_constant_adaptive_gain_gives_the_constant_twist_exactly():
    constant = _controller()
    adaptive = _controller(gain=AdaptiveGain.FromConstant(GAIN))
    contexts = [_controller_context(c) for c in (constant, adaptive)]
    for controller, context in zip((constant, adaptive), contexts):
        _update_once(controller, context)
    npt.assert_array_equal(_outputs(adaptive, contexts[1])[0],
                           _outputs(constant, contexts[0])[0])
    assert _gain_output(adaptive, contexts[1]) == GAIN


def test_controller_adaptive_gain_is_taken_at_the_infinity_norm():
    controller = _controller(gain=AdaptiveGain(4.0, 0.4, 30.0))
    context = _controller_context(controller)
    assert _gain_output(controller, context) == pytest.approx(4.0)  # λ(e = 0)
    _update_once(controller, context)
    e = S - S_DES
    lam = _visp_gain(np.max(np.abs(e)))
    assert lam != pytest.approx(_visp_gain(np.linalg.norm(e)), rel=1e-3)
    npt.assert_allclose(_outputs(controller, context)[0], _expected_twist(gain=lam)[0],
                        rtol=1e-14, atol=1e-15)
    assert _gain_output(controller, context) == pytest.approx(lam, rel=1e-15)


def test_controller_adaptive_gain_when_features_are_lost():
    controller = _controller(gain=AdaptiveGain(4.0, 0.4, 30.0))
    s = S.copy()
    s[1] = math.nan
    context = _controller_context(controller, s=s)
    _update_once(controller, context)
    twist, error, status = _outputs(controller, context)
    assert status == ServoStatus.FEATURES_LOST and not twist.any()
    # λ of the error output (the NaN entry shown as 0).
    assert _gain_output(controller, context) == pytest.approx(
        _visp_gain(np.max(np.abs(error))), rel=1e-15)


def test_controller_set_gain_adaptive():
    adaptive = _controller(gain=AdaptiveGain(4.0, 0.4, 30.0))
    context = _controller_context(adaptive)
    adaptive.set_gain(context, AdaptiveGain(2.0, 1.0, 5.0))
    _update_once(adaptive, context)
    lam = _visp_gain(np.max(np.abs(S - S_DES)), 2.0, 1.0, 5.0)
    npt.assert_allclose(_outputs(adaptive, context)[0], _expected_twist(gain=lam)[0],
                        rtol=1e-14, atol=1e-15)
    adaptive.set_gain(context, 2.5)  # A number on an adaptive controller: λ ≡ 2.5.
    _update_once(adaptive, context)
    npt.assert_array_equal(_outputs(adaptive, context)[0], _expected_twist(gain=2.5)[0])
    # A constant controller takes a constant AdaptiveGain, not an adaptive one.
    constant = _controller()
    context = _controller_context(constant)
    constant.set_gain(context, AdaptiveGain.FromConstant(1.5))
    _update_once(constant, context)
    npt.assert_array_equal(_outputs(constant, context)[0], _expected_twist(gain=1.5)[0])
    with pytest.raises(ValueError, match="^gain: .*AdaptiveGain"):
        constant.set_gain(context, AdaptiveGain(4.0, 0.4, 30.0))
