"""The window test on ‖e‖ (``error_stalled``) against closed forms, and the
JointLimitStop's checks."""

import math

import numpy as np
import pytest

from drake_vs.loops.stall import JointLimitStop, error_stalled


def test_an_exponentially_converging_error_never_stalls():
    # ė = −λe sampled at T (34.4): over W samples ‖e‖ falls by 1 − exp(−λWT).
    lam, T, W = 3.0, 1.0 / 30.0, 10
    e = np.exp(-lam * T * np.arange(200))
    assert 1 - math.exp(-lam * T * W) > 0.6
    assert not any(error_stalled(e[:k + 1], W, 0.01) for k in range(len(e)))


@pytest.mark.parametrize("fall, stalled", [
    (0.0, True), (0.005, True), (0.0099, True), (0.0101, False), (0.5, False)])
def test_the_fraction_fallen_over_the_window_decides(fall, stalled):
    # Flat before the window, then a fall by ``fall`` over exactly W samples.
    W = 10
    e = np.concatenate([np.full(5, 0.5), 0.5 * (1 - fall * np.arange(1, W + 1) / W)])
    assert error_stalled(e, W, 0.01) is stalled


def test_a_rising_error_is_stalled_and_too_few_samples_are_not():
    assert error_stalled(np.linspace(0.1, 0.2, 12), 10, 0.01)
    assert not error_stalled(np.full(10, 0.5), 10, 0.01)  # Needs W + 1 samples.
    assert error_stalled(np.full(11, 0.5), 10, 0.01)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_non_finite_error_is_left_to_other_statuses(bad):
    e = np.full(20, 0.5)
    e[-1] = bad
    assert not error_stalled(e, 10, 0.01)
    e = np.full(20, 0.5)
    e[-11] = bad
    assert not error_stalled(e, 10, 0.01)


@pytest.mark.parametrize("fields, name", [
    (dict(margin_deg=0.0), "joint_limit.margin_deg"),
    (dict(margin_deg=math.inf), "joint_limit.margin_deg"),
    (dict(window_steps=0), "joint_limit.window_steps"),
    (dict(window_steps=2.5), "joint_limit.window_steps"),
    (dict(min_decrease=0.0), "joint_limit.min_decrease"),
    (dict(min_decrease=1.0), "joint_limit.min_decrease"),
    (dict(min_decrease=math.nan), "joint_limit.min_decrease"),
])
def test_bad_joint_limit_stops_are_refused_by_name(fields, name):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        JointLimitStop(**fields).Validate("joint_limit")
    JointLimitStop().Validate("joint_limit")  # The defaults are valid.
