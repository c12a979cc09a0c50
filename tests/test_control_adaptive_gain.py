"""AdaptiveGain λ(‖e‖∞), ViSP's vpAdaptiveGain, and the laws that take it in place
of a constant λ: v_c = −λ L̂⁺ e (34.5), the partitioned law (34.4.2) and the
switching scheme (34.5.2).

The reference is ViSP's formula written out here, λ(x) = (λ0 − λ∞)
exp(−λ'0 x / (λ0 − λ∞)) + λ∞, never the code under test.
"""

import dataclasses
import math

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.control import (
    ServoLaw,
    SwitchingState,
    partitioned_velocity,
    pseudo_inverse,
    servo_velocity,
    switching_step,
)
from drake_vs.control.law import AdaptiveGain, check_gain, gain_value
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.features.pose import pose_feature_cto
from fixtures_geometry import SQUARE, X_CdO, rot_z

# ViSP's tutorial-ibvs-4pts adaptive gain: initStandard(4, 0.4, 30).
TUTORIAL = (4.0, 0.4, 30.0)


def _visp(x, gain_at_zero, gain_at_infinity, slope_at_zero):
    a = gain_at_zero - gain_at_infinity
    return a * math.exp(-slope_at_zero / a * x) + gain_at_infinity


@pytest.mark.parametrize("parameters", [TUTORIAL, (1.666, 0.1666, 1.666), (2.0, 1.9, 0.01)])
def test_value_is_visps_formula(parameters):
    gain = AdaptiveGain(*parameters)
    for x in (0.0, 1e-4, 0.01, 0.1, 0.5, 3.0, 50.0):
        assert gain.value(x) == pytest.approx(_visp(x, *parameters), rel=1e-15, abs=0)
    npt.assert_allclose(gain.value(np.array([0.0, 0.1, 3.0])),
                        [_visp(x, *parameters) for x in (0.0, 0.1, 3.0)], rtol=1e-15)


def test_gain_at_zero_at_infinity_and_slope_at_zero():
    gain_at_zero, gain_at_infinity, slope_at_zero = TUTORIAL
    gain = AdaptiveGain(*TUTORIAL)
    assert gain.value(0.0) == pytest.approx(gain_at_zero, rel=1e-15)
    assert gain(np.zeros(8)) == pytest.approx(gain_at_zero, rel=1e-15)
    assert gain.value(math.inf) == gain_at_infinity
    assert gain.value(10.0) == pytest.approx(gain_at_infinity, rel=1e-12)
    h = 1e-6  # Central difference at 0 (the formula is smooth through it).
    slope = (gain.value(h) - gain.value(-h)) / (2 * h)
    assert slope == pytest.approx(-slope_at_zero, rel=1e-8)
    # Monotone from λ0 down to λ∞.
    values = gain.value(np.linspace(0.0, 2.0, 50))
    assert np.all(np.diff(values) < 0) and values[-1] > gain_at_infinity


def test_the_norm_is_the_infinity_norm():
    gain = AdaptiveGain(*TUTORIAL)
    e = np.array([0.03, -0.04])  # ‖e‖∞ = 0.04, ‖e‖₂ = 0.05
    assert gain(e) == pytest.approx(_visp(0.04, *TUTORIAL), rel=1e-15)
    assert abs(gain(e) - _visp(0.05, *TUTORIAL)) > 0.1
    # The sign does not matter, nor how many entries share the largest size.
    assert gain(-e) == gain(e)
    assert gain(np.full(8, 0.04)) == pytest.approx(gain(e), rel=1e-15)
    # One row at a time for a batch.
    npt.assert_allclose(gain(np.array([e, 2 * e])),
                        [_visp(0.04, *TUTORIAL), _visp(0.08, *TUTORIAL)], rtol=1e-15)


def test_constant_gain_is_exact_everywhere():
    for gain in (AdaptiveGain.FromConstant(0.5), AdaptiveGain(0.5, 0.5, 30.0)):
        assert gain.is_constant
        for e in (np.zeros(4), np.array([1e3, -2.0]), np.array([math.inf, 0.0])):
            assert gain(e) == 0.5
        assert gain.value(math.inf) == 0.5
    assert not AdaptiveGain(*TUTORIAL).is_constant


@pytest.mark.parametrize("parameters, field", [
    ((0.3, 0.4, 30.0), "gain_at_zero"),      # λ0 < λ∞
    ((0.0, 0.0, 1.0), "gain_at_zero"),
    ((-1.0, 0.4, 1.0), "gain_at_zero"),
    ((math.nan, 0.4, 1.0), "gain_at_zero"),
    ((math.inf, 0.4, 1.0), "gain_at_zero"),
    ((4.0, 0.0, 30.0), "gain_at_infinity"),
    ((4.0, -0.4, 30.0), "gain_at_infinity"),
    ((4.0, math.nan, 30.0), "gain_at_infinity"),
    ((4.0, 0.4, 0.0), "slope_at_zero"),      # an adaptive gain needs a slope
    ((4.0, 0.4, -30.0), "slope_at_zero"),
    ((4.0, 0.4, math.inf), "slope_at_zero"),
    ((4.0, 0.4, "steep"), "slope_at_zero"),
    ((0.5, 0.5, -1.0), "slope_at_zero"),
    ((True, 0.4, 1.0), "gain_at_zero"),
])
def test_bad_parameters_are_refused_in_one_line_naming_the_field(parameters, field):
    with pytest.raises(ValueError, match=f"^{field}:") as error:
        AdaptiveGain(*parameters)
    assert "\n" not in str(error.value)


def test_validate_with_a_prefix_and_the_gain_checks():
    gain = AdaptiveGain(*TUTORIAL)
    with pytest.raises(dataclasses.FrozenInstanceError):
        gain.gain_at_zero = 1.0
    bad = object.__new__(AdaptiveGain)  # Bypasses __post_init__.
    object.__setattr__(bad, "gain_at_zero", 1.0)
    object.__setattr__(bad, "gain_at_infinity", 2.0)
    object.__setattr__(bad, "slope_at_zero", 1.0)
    with pytest.raises(ValueError, match=r"^gain\.gain_at_zero:"):
        check_gain("gain", bad)
    assert check_gain("gain", gain) is gain
    assert check_gain("gain", 2) == 2.0
    with pytest.raises(ValueError, match="^gain:"):
        check_gain("gain", 0.0)
    assert gain_value(0.7, np.ones(3)) == 0.7
    assert gain_value(gain, np.ones(3)) == gain(np.ones(3))


# ---------------------------------------------------------------- the laws

S_STAR, _ = project_points(X_CdO, SQUARE)
X_CO = rot_z(40) @ X_CdO @ np.array(
    [[1, 0, 0, 0.03], [0, 1, 0, -0.02], [0, 0, 1, 0.2], [0, 0, 0, 1.0]])
S, Z = project_points(X_CO, SQUARE)


def test_servo_velocity_takes_lambda_at_the_error():
    L_pinv = pseudo_inverse(point_interaction_matrix(S, Z))[0]
    e = S - S_STAR
    gain = AdaptiveGain(*TUTORIAL)
    expected = -_visp(np.max(np.abs(e)), *TUTORIAL) * (L_pinv @ e)
    npt.assert_allclose(servo_velocity(L_pinv, e, gain), expected, rtol=1e-14)
    npt.assert_array_equal(servo_velocity(L_pinv, e, AdaptiveGain.FromConstant(0.5)),
                           servo_velocity(L_pinv, e, 0.5))
    batch = servo_velocity(np.stack([L_pinv, L_pinv]), np.stack([e, 0.5 * e]), gain)
    npt.assert_allclose(batch[1], -gain(0.5 * e) * (L_pinv @ (0.5 * e)), rtol=1e-14)


def test_partitioned_law_takes_lambda_at_the_error():
    L = point_interaction_matrix(S, Z)
    gain = AdaptiveGain(*TUTORIAL)
    lam = _visp(np.max(np.abs(S - S_STAR)), *TUTORIAL)
    adaptive = partitioned_velocity(S, S_STAR, L, gain=gain, gain_vz=0.3, gain_wz=0.7)
    fixed = partitioned_velocity(S, S_STAR, L, gain=lam, gain_vz=0.3, gain_wz=0.7)
    npt.assert_allclose(adaptive.camera_twist, fixed.camera_twist, rtol=1e-14)
    assert adaptive.gain == pytest.approx(lam, rel=1e-15) and fixed.gain == lam
    constant = partitioned_velocity(S, S_STAR, L, gain=AdaptiveGain.FromConstant(0.5),
                                    gain_vz=0.3, gain_wz=0.7)
    npt.assert_array_equal(constant.camera_twist, partitioned_velocity(
        S, S_STAR, L, gain=0.5, gain_vz=0.3, gain_wz=0.7).camera_twist)


@pytest.mark.parametrize("gamma_P, law", [(1e3, ServoLaw.IBVS), (1e-6, ServoLaw.PBVS)])
def test_switching_takes_lambda_at_the_active_laws_error(gamma_P, law):
    gain = AdaptiveGain(*TUTORIAL)
    args = dict(s=S, s_star=S_STAR, L_ibvs=point_interaction_matrix(S, Z), X_CO=X_CO,
                X_CdO=X_CdO, gamma_I=1e3, gamma_P=gamma_P)
    v, state = switching_step(SwitchingState(), gain=gain, **args)
    assert state.law == law
    e = S - S_STAR if law == ServoLaw.IBVS else pose_feature_cto(X_CO, X_CdO).error
    lam = _visp(np.max(np.abs(e)), *TUTORIAL)
    assert state.gain == pytest.approx(lam, rel=1e-15)
    npt.assert_allclose(v, switching_step(SwitchingState(), gain=lam, **args)[0],
                        rtol=1e-14)
