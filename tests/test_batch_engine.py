"""The batched free-camera engine against the Drake loop run one scenario at a
time (free_camera.simulate): every trace column to 1e-9, the statuses, and the
summary mode's statuses and fields against the traces."""

import dataclasses
import math

import numpy as np
import pytest

from drake_vs.batch import SUMMARY_KEYS, simulate_summaries, simulate_traces
from drake_vs.batch.random_starts import random_starts
from drake_vs.diagrams import free_camera
from drake_vs.loops import scheme_configs as configs
from drake_vs.loops.law_configs import Adaptive, Lqg
from drake_vs.loops.stall import LocalMinimumStop
from drake_vs.loops.target_configs import Occlusion
from drake_vs.spatial import pose_error, rotation_from_theta_u

from fixtures_paths import REPO

TOLERANCE = 1e-9
_THETA_U = ["X_CO_tux", "X_CO_tuy", "X_CO_tuz"]


def _load(name):
    return free_camera.load_scenario(filename=str(REPO / "diagrams" / f"{name}.yaml"))


def assert_same_trace(expected, got):
    """Every column equal to TOLERANCE (NaN where NaN, inf where inf); θu as the
    rotation it stands for, since θu = ±π u are one rotation."""
    assert got.columns == expected.columns
    assert len(got) == len(expected)
    for name in expected.columns:
        if name in _THETA_U:
            continue
        a, b = expected[name], got[name]
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        assert np.array_equal(np.isinf(a), np.isinf(b)), name
        finite = np.isfinite(a)
        np.testing.assert_allclose(b[finite], a[finite], rtol=0, atol=TOLERANCE,
                                   err_msg=name)
    R_a = rotation_from_theta_u(expected[_THETA_U])
    R_b = rotation_from_theta_u(got[_THETA_U])
    np.testing.assert_allclose(R_b, R_a, rtol=0, atol=TOLERANCE)


def _compare(scenarios):
    """The batched traces against the Drake loop's; returns the statuses."""
    results = simulate_traces(scenarios)
    statuses = []
    for scenario, result in zip(scenarios, results):
        expected = free_camera.simulate(scenario)
        assert result.summary["status"] == expected.summary["status"]
        assert_same_trace(expected.trace, result.trace)
        statuses.append(expected.summary["status"])
    return results, statuses


def test_tutorial_and_adaptive_gain_traces_equal_the_drake_loop():
    # The ViSP tutorial, with a constant and ViSP's adaptive gain in one batch.
    scenarios = [_load("free_camera_tutorial"), _load("free_camera_adaptive_gain")]
    _, statuses = _compare(scenarios)
    assert statuses == ["converged", "converged"]


# Every scheme and analytic L̂ mode the engine runs.
SCHEMES = [
    configs.IbvsPoints(interaction="current"),
    configs.IbvsPoints(interaction="desired"),
    configs.IbvsPoints(interaction="mean"),
    configs.IbvsPoints(interaction="current", depth="desired"),
    configs.PbvsCto(), configs.PbvsCstarTc(), configs.Hybrid25d(), configs.HybridTcXg(),
    configs.IbvsPolar(interaction="current"), configs.IbvsPolar(interaction="desired"),
    configs.IbvsPolar(interaction="mean"),
    configs.IbvsSpherical(interaction="current"),
    configs.IbvsSpherical(interaction="mean"),
]


def _random_batch(scheme, seed):
    """10 seeded starts, 7 within ±90° about the optical axis, 3 up to ±175°
    (where the point schemes lose their features), and the half turn about the
    optical axis (where point IBVS diverges); a larger λ so that most converge
    within max_steps."""
    base = dataclasses.replace(_load("free_camera_tutorial"), scheme=scheme, gain=2.0,
                               max_steps=250, stop_error=1e-4)
    half_turn = _load("free_camera_rot180_current").X_CO_initial  # IBVS diverges.
    return (random_starts(base, 7, seed=seed, max_rotation_deg=90.0)
            + random_starts(base, 3, seed=seed + 1, max_rotation_deg=175.0,
                            distance=(0.4, 0.7))
            + [dataclasses.replace(base, X_CO_initial=half_turn)])


_SEEN = set()


@pytest.mark.parametrize("scheme", SCHEMES, ids=lambda c: f"{c.name}-"
                         f"{getattr(c, 'interaction', '')}-{getattr(c, 'depth', '')}")
def test_random_starts_equal_the_drake_loop_in_both_modes(scheme):
    scenarios = _random_batch(scheme, seed=7)
    results, statuses = _compare(scenarios)
    _SEEN.update(statuses)
    exact = simulate_summaries(scenarios, exact=True)
    fast = simulate_summaries(scenarios)
    for result, summary, fast_summary in zip(results, exact, fast):
        _check_summary(result.trace, result.summary["status"], summary, scenarios[0])
        # The fast path: the same statuses and steps (its other fields differ by
        # rounding, which a sensitive run amplifies).
        assert tuple(fast_summary) == SUMMARY_KEYS
        assert (fast_summary["status"], fast_summary["steps"]) == (
            summary["status"], summary["steps"])


def test_the_random_starts_reach_every_outcome():
    # Run after the parametrized test (pytest keeps file order).
    assert {"converged", "features_lost"} <= _SEEN
    assert _SEEN & {"diverged", "max_steps"}


def _check_summary(trace, status, summary, scenario):
    """The exact summary's fields against the trace's (independent: from the
    columns of the trace, which equals the Drake loop's)."""
    assert tuple(summary) == SUMMARY_KEYS
    assert summary["status"] == status
    assert summary["steps"] == len(trace)
    e = trace["e_norm"]
    np.testing.assert_allclose(summary["e_norm_final"], e[-1], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(summary["e_norm_max"], np.nanmax(e), rtol=1e-9)
    Z = trace[trace.columns_with_prefix("Z")]
    reference = max(Z[0].max(), _desired_depths(scenario).max())
    np.testing.assert_allclose(summary["max_depth_ratio"], Z.max() / reference,
                               rtol=1e-9)
    cond = trace["condition_number"]
    np.testing.assert_allclose(summary["condition_number_max"], cond.max(), rtol=1e-9)
    np.testing.assert_allclose(summary["min_singular_value"], trace["sigma6"].min(),
                               rtol=1e-9, atol=1e-12)
    X_CO = np.eye(4)
    X_CO[:3, :3] = rotation_from_theta_u(trace[_THETA_U][-1])
    X_CO[:3, 3] = trace[["X_CO_x", "X_CO_y", "X_CO_z"]][-1]
    X_CdO = scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4()
    translation, angle = pose_error(X_CO, X_CdO)
    np.testing.assert_allclose(summary["translation_error_m"], translation, rtol=1e-9,
                               atol=1e-9)
    np.testing.assert_allclose(summary["rotation_error_deg"], math.degrees(angle),
                               rtol=1e-9, atol=1e-7)


def _desired_depths(scenario):
    X = scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4()
    p = np.asarray(scenario.target_points) @ X[:3, :3].T + X[:3, 3]
    return p[:, 2]


def test_rotations_of_180_degrees_end_as_the_drake_loop():
    for name in ("free_camera_rot180_current", "free_camera_rot180_desired",
                 "free_camera_rot180_mean"):
        _, statuses = _compare([_load(name)])
        assert statuses[0] in ("diverged", "features_lost")


def test_local_minimum_and_speed_limits_as_the_drake_loop():
    # Speed limits so low that ‖e‖ stalls while the law still commands
    # ‖v‖/(λ‖e‖) of order 1: the local_minimum rule (a generous ratio) ends it.
    base = dataclasses.replace(
        _load("free_camera_tutorial"), max_linear_speed=2e-3, max_angular_speed=2e-3,
        max_steps=200, local_minimum=LocalMinimumStop(window_steps=20,
                                                      min_decrease=0.01,
                                                      max_descent_ratio=100.0))
    fast = dataclasses.replace(base, max_linear_speed=0.05, max_angular_speed=0.2)
    scenarios = [base, dataclasses.replace(base, gain=Adaptive())]
    _, statuses = _compare(scenarios)
    assert statuses == ["local_minimum", "local_minimum"]
    assert [s["status"] for s in simulate_summaries(scenarios)] == statuses
    results, _ = _compare([fast])
    assert np.any(results[0].trace["command_scale"] < 1.0)


def test_summaries_with_two_spawned_workers_equal_one_process():
    scenarios = _random_batch(configs.IbvsPoints(), seed=3)
    assert simulate_summaries(scenarios, workers=2) == simulate_summaries(scenarios)


def _tutorial(**changes):
    return dataclasses.replace(_load("free_camera_tutorial"), **changes)


@pytest.mark.parametrize("changes, field", [
    (dict(stop_error=1e-3), "stop_error"),
    (dict(max_steps=10), "max_steps"),
    (dict(scheme=configs.IbvsPoints(interaction="mean")), "scheme"),
    (dict(X_CO_desired=_load("free_camera_tutorial").X_CO_initial), "X_CO_desired"),
])
def test_scenarios_that_differ_beyond_start_and_gain_are_refused(changes, field):
    with pytest.raises(ValueError, match=f"^{field}: "):
        simulate_summaries([_tutorial(), _tutorial(**changes)])


@pytest.mark.parametrize("changes, field", [
    (dict(scheme=configs.Partitioned()), "scheme"),
    (dict(scheme=configs.IbvsPoints(interaction="broyden")), "scheme.interaction"),
    (dict(scheme=configs.IbvsPolar(interaction="batch")), "scheme.interaction"),
    (dict(scheme=configs.IbvsPoints(planned_duration=2.0)), "scheme.planned_duration"),
    (dict(law=Lqg()), "law"),
    (dict(feature_noise_px=1.0), "feature_noise_px"),
    (dict(occlusion=Occlusion(points=[0], start=0.5, duration=0.5)), "occlusion"),
])
def test_what_the_engine_does_not_run_is_refused(changes, field):
    for simulate in (simulate_summaries, simulate_traces):
        with pytest.raises(ValueError, match=f"^{field}: "):
            simulate([_tutorial(**changes)])


def test_a_moving_target_is_refused():
    scenario = _load("free_camera_tracking_constant_velocity")
    with pytest.raises(ValueError, match="^(target|tracking|duration): "):
        simulate_summaries([scenario])
