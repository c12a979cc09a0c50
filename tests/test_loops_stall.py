"""The window test on ‖e‖ (``error_stalled``) against closed forms, the
local-minimum test (``at_local_minimum``), and the checks of JointLimitStop and
LocalMinimumStop."""

import math

import numpy as np
import pytest

from drake_vs.loops.stall import (
    JointLimitStop,
    LocalMinimumStop,
    at_local_minimum,
    error_stalled,
)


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


def test_an_exponential_convergence_never_reaches_a_local_minimum():
    # ė = −λ L L⁺ e with L = L⁺⁺ of full rank: v = −λ L⁺ e, ‖v‖/(λ‖e‖) ≥ 1/σ_max(L).
    # For four points at 0.5–2 m σ_max(L) < 5, so the ratio stays above 0.2; sampled
    # at 25 Hz with λ = 0.5 over 50 samples ‖e‖ falls by 63 %.
    stop = LocalMinimumStop()
    lam, T, W = 0.5, 0.04, stop.window_steps
    e = np.exp(-lam * T * np.arange(400))
    ratios = np.full_like(e, 0.2)
    flags = at_local_minimum(e[W:], e[:-W], ratios[W:] * lam * e[W:], lam, 1e-6, stop)
    assert flags.shape == (400 - W,) and not flags.any()


def test_a_settled_error_with_no_descent_is_a_local_minimum_elementwise():
    stop = LocalMinimumStop()
    e_now = np.array([0.1, 0.1, 0.1, 0.1, 1e-7, 0.1])
    e_before = np.array([0.1, 0.2, 0.1, np.nan, 1e-7, 0.1])
    twist = np.array([1e-6, 1e-6, 1.0, 1e-6, 0.0, 0.0])
    expected = [True, False, False, False, False, True]  # Fell 50 %; descends; too
    # few samples; below the stop threshold 1e-6.
    assert at_local_minimum(e_now, e_before, twist, 0.5, 1e-6, stop).tolist() == expected
    assert at_local_minimum(0.1, 0.1, 0.0, 0.5, 1e-6, stop) is True
    assert at_local_minimum(0.0, 0.0, 0.0, 0.5, 0.0, stop) is False  # e = 0: the goal.


@pytest.mark.parametrize("fields, name", [
    (dict(window_steps=0), "local_minimum.window_steps"),
    (dict(min_decrease=1.0), "local_minimum.min_decrease"),
    (dict(max_descent_ratio=-1.0), "local_minimum.max_descent_ratio"),
    (dict(max_descent_ratio=math.inf), "local_minimum.max_descent_ratio"),
    (dict(max_descent_ratio=math.nan), "local_minimum.max_descent_ratio"),
])
def test_bad_local_minimum_stops_are_refused_by_name(fields, name):
    with pytest.raises(ValueError, match=rf"^{name}: "):
        LocalMinimumStop(**fields).Validate("local_minimum")
    LocalMinimumStop().Validate("local_minimum")
    assert not LocalMinimumStop(max_descent_ratio=0.0).enabled
