"""FeatureDropout (layer 3): each point dropped with its probability, one draw per
period, reported as FeatureDetector reports a disk it misses."""

import math

import numpy as np
import pytest

from drake_vs.systems.feature_dropout import FeatureDropout, dropout_mask

N = 4
PERIOD = 0.05
FEATURES = np.arange(1.0, 2 * N + 1.0)  # x_0 = 1, y_0 = 2, x_1 = 3, …
DEPTHS = np.array([0.5, 0.6, 0.7, 0.8])
VISIBLE = np.ones(N)


def _outputs(system, t, visibility=VISIBLE):
    context = system.CreateDefaultContext()
    context.SetTime(t)
    system.GetInputPort("features").FixValue(context, FEATURES)
    system.GetInputPort("depths").FixValue(context, DEPTHS)
    system.GetInputPort("visibility").FixValue(context, visibility)
    return {name: system.GetOutputPort(name).Eval(context).copy()
            for name in ("features", "depths", "visibility", "dropped")}


def test_a_dropped_point_reads_as_not_found_and_the_others_pass_unchanged():
    system = FeatureDropout(num_points=N, probability=0.5, period=PERIOD, seed=3)
    seen_drop = seen_keep = False
    for k in range(40):
        out = _outputs(system, k * PERIOD)
        dropped = out["dropped"] > 0.5
        seen_drop |= dropped.any()
        seen_keep |= (~dropped).any()
        np.testing.assert_array_equal(out["visibility"], np.where(dropped, 0.0, 1.0))
        np.testing.assert_array_equal(out["depths"], np.where(dropped, 0.0, DEPTHS))
        np.testing.assert_array_equal(out["features"],
                                      np.where(np.repeat(dropped, 2), 0.0, FEATURES))
    assert seen_drop and seen_keep


def test_a_lost_point_stays_lost():
    system = FeatureDropout(num_points=N, probability=0.3, period=PERIOD, seed=1)
    hidden = np.array([1.0, 0.0, 1.0, 1.0])
    for k in range(20):
        assert _outputs(system, k * PERIOD, hidden)["visibility"][1] == 0.0


def test_the_drop_rate_is_the_probability():
    # 4 points × 2500 frames: the count of drops is binomial; 4 σ either side.
    p, frames = 0.2, 2500
    system = FeatureDropout(num_points=N, probability=p, period=PERIOD, seed=11)
    drops = sum(_outputs(system, k * PERIOD)["dropped"].sum() for k in range(frames))
    trials = N * frames
    assert abs(drops - p * trials) < 4.0 * math.sqrt(trials * p * (1 - p))


def test_the_mask_is_held_over_a_period_and_depends_on_seed_and_frame_only():
    system = FeatureDropout(num_points=N, probability=0.5, period=PERIOD, seed=7)
    changes = 0
    for k in range(30):
        start = _outputs(system, k * PERIOD)["dropped"]
        for fraction in (0.25, 0.5, 0.999):  # Inside [t_k, t_{k+1}).
            np.testing.assert_array_equal(
                _outputs(system, (k + fraction) * PERIOD)["dropped"], start)
        np.testing.assert_array_equal(start, dropout_mask(7, k, N, 0.5).astype(float))
        changes += not np.array_equal(
            start, _outputs(system, (k + 1) * PERIOD)["dropped"])
    assert changes > 10  # Redrawn each frame (equal by chance 1/16 of the time).
    other = FeatureDropout(num_points=N, probability=0.5, period=PERIOD, seed=8)
    assert any(not np.array_equal(_outputs(system, k * PERIOD)["dropped"],
                                  _outputs(other, k * PERIOD)["dropped"])
               for k in range(10))


def test_probability_zero_drops_nothing():
    system = FeatureDropout(num_points=N, probability=0.0, period=PERIOD, seed=0)
    for k in range(50):
        np.testing.assert_array_equal(_outputs(system, k * PERIOD)["features"], FEATURES)


@pytest.mark.parametrize("kwargs, field", [
    ({"probability": 1.0}, "probability"),
    ({"probability": -0.1}, "probability"),
    ({"probability": math.nan}, "probability"),
    ({"seed": -1}, "seed"),
    ({"seed": 1.5}, "seed"),
    ({"period": 0.0}, "period"),
    ({"num_points": 0}, "num_points"),
])
def test_bad_arguments_name_the_argument(kwargs, field):
    arguments = {"num_points": N, "probability": 0.1, "period": PERIOD, "seed": 0}
    with pytest.raises(ValueError, match=field):
        FeatureDropout(**{**arguments, **kwargs})
