"""ViSP's adaptive gain (34.5.1) on the tutorial start: the run records the λ the
law used at each sample, which is λ(‖e‖∞) of ViSP's formula, and it converges in
far fewer steps than the constant λ = 0.5 of the tutorial."""

import math

import numpy as np

from drake_vs.diagrams.free_camera import build, load_scenario, simulate
from drake_vs.loops.law_configs import Adaptive
from fixtures_paths import DIAGRAMS


def _visp_gain(x, lambda_0, lambda_inf, slope_0):
    """vpAdaptiveGain::value(x), written out."""
    a = lambda_0 - lambda_inf
    return a * math.exp(-slope_0 * x / a) + lambda_inf


def test_the_adaptive_gain_is_visp_s_and_converges_faster():
    adaptive = load_scenario(filename=DIAGRAMS / "free_camera_adaptive_gain.yaml")
    assert adaptive.gain == Adaptive(4.0, 0.4, 30.0)
    constant = load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")
    built = build(adaptive)
    result = simulate(adaptive, built=built)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "converged"
    steps_constant = simulate(constant).summary["steps"]
    assert steps_constant == 648  # ViSP's trace of the tutorial.
    assert summary["steps"] < steps_constant / 5
    s = trace[[f"s{i}" for i in range(8)]]
    s_star = built.goal.s_star
    for k in range(len(trace)):
        e_inf = np.abs(s[k] - s_star).max()
        assert math.isclose(trace["gain"][k], _visp_gain(e_inf, 4.0, 0.4, 30.0),
                            rel_tol=1e-6), k
    assert trace["gain"][0] < 1.0 and trace["gain"][-1] > 3.99


def test_a_constant_gain_records_itself():
    trace = simulate(load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")).trace
    np.testing.assert_array_equal(trace["gain"], 0.5)
