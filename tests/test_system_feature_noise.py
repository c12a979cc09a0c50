"""Layer-3 tests of the FeatureNoise system: its statistics over many periods, one
draw per period, reproducibility by seed, NaN pass-through and its refusals."""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, ZeroOrderHold

from drake_vs.systems.feature_noise import FeatureNoise

PERIOD = 0.04
K = 8


def _noise_seen_by_a_sampler(noise, features, num_samples):
    """What a system sampling ``noisy_features`` every period sees (a ZeroOrderHold,
    as the controllers do): one row per sample."""
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource(np.asarray(features, float)))
    builder.AddSystem(noise)
    hold = builder.AddSystem(ZeroOrderHold(PERIOD, K))
    builder.Connect(source.get_output_port(), noise.GetInputPort("features"))
    builder.Connect(noise.GetOutputPort("noisy_features"), hold.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    hold_context = hold.GetMyContextFromRoot(simulator.get_context())
    samples = np.empty((num_samples, K))
    for i in range(num_samples):
        simulator.AdvanceTo((i + 0.5) * PERIOD)  # Past the sample at t_i.
        samples[i] = hold.get_output_port().Eval(hold_context)
    return samples


def test_ports():
    noise = FeatureNoise(num_features=K, std=0.01, period=PERIOD)
    assert [noise.get_input_port(i).get_name() for i in range(noise.num_input_ports())] \
        == ["features"]
    assert [noise.get_output_port(i).get_name()
            for i in range(noise.num_output_ports())] == ["noisy_features", "noise"]
    assert noise.GetOutputPort("noisy_features").size() == K


def test_sample_mean_and_std_match_sigma_within_statistical_bounds():
    sigma, n = 0.003, 3000
    s = np.linspace(-0.2, 0.2, K)
    draws = _noise_seen_by_a_sampler(
        FeatureNoise(num_features=K, std=sigma, period=PERIOD, seed=11), s, n) - s
    # Per feature (n draws) and pooled (n·K): the mean's std is σ/√n, the sample
    # std's about σ/√(2n); 5 of them is a bound a correct generator fails 1e-6 times.
    npt.assert_array_less(np.abs(draws.mean(axis=0)), 5 * sigma / math.sqrt(n))
    npt.assert_array_less(np.abs(draws.std(axis=0) / sigma - 1), 5 / math.sqrt(2 * n))
    assert abs(draws.std() / sigma - 1) < 5 / math.sqrt(2 * n * K)
    # Successive samples are independent: one fresh draw per period.
    lag1 = np.mean(draws[1:] * draws[:-1]) / sigma**2
    assert abs(lag1) < 5 / math.sqrt(n * K)
    # Gaussian, not merely of the right variance: ~4.55 % beyond 2σ.
    beyond = np.mean(np.abs(draws) > 2 * sigma)
    assert abs(beyond - 0.0455) < 5 * math.sqrt(0.0455 * 0.9545 / (n * K))


def test_per_feature_sigmas():
    stds = np.linspace(0.001, 0.008, K)
    draws = _noise_seen_by_a_sampler(
        FeatureNoise(num_features=K, std=stds, period=PERIOD, seed=3), np.zeros(K), 2000)
    npt.assert_allclose(draws.std(axis=0) / stds, 1.0, atol=5 / math.sqrt(2 * 2000))


def test_same_seed_same_draws_other_seed_other_draws():
    def draws(seed):
        return _noise_seen_by_a_sampler(
            FeatureNoise(num_features=K, std=0.01, period=PERIOD, seed=seed),
            np.zeros(K), 50)
    first = draws(7)
    npt.assert_array_equal(first, draws(7))  # A new instance, a new simulator.
    assert not np.any(first == draws(8))
    # The documented rule: the draw seen at t_k is PCG64 seeded with (seed, k).
    npt.assert_array_equal(
        first[5], 0.01 * np.random.default_rng((7, 5)).standard_normal(K))


def test_noise_is_held_over_each_period():
    noise = FeatureNoise(num_features=K, std=0.01, period=PERIOD, seed=1)
    context = noise.CreateDefaultContext()
    noise.GetInputPort("features").FixValue(context, np.zeros(K))
    simulator = Simulator(noise, context)
    held = []
    for k in range(1, 4):
        values = []
        for fraction in (0.1, 0.5, 0.9):
            simulator.AdvanceTo((k + fraction) * PERIOD)
            values.append(noise.GetOutputPort("noise").Eval(context).copy())
        npt.assert_array_equal(values[0], values[1])
        npt.assert_array_equal(values[0], values[2])
        held.append(values[0])
    assert not np.any(held[0] == held[1]) and not np.any(held[1] == held[2])


def test_nan_features_stay_nan():
    noise = FeatureNoise(num_features=4, std=0.01, period=PERIOD)
    context = noise.CreateDefaultContext()
    s = np.array([0.1, math.nan, -0.2, math.inf])
    noise.GetInputPort("features").FixValue(context, s)
    out = noise.GetOutputPort("noisy_features").Eval(context)
    assert math.isnan(out[1]) and math.isinf(out[3])
    npt.assert_allclose(out[[0, 2]], s[[0, 2]] + noise.GetOutputPort("noise").Eval(
        context)[[0, 2]])
    assert np.all(out[[0, 2]] != s[[0, 2]])


def test_from_pixels_divides_by_the_focal_length():
    f, sigma_px = 415.69219381653056, 1.0
    pixels = _noise_seen_by_a_sampler(FeatureNoise.FromPixels(
        num_features=K, std_px=sigma_px, focal_length_px=f, period=PERIOD, seed=2),
        np.zeros(K), 20)
    normalised = _noise_seen_by_a_sampler(FeatureNoise(
        num_features=K, std=sigma_px / f, period=PERIOD, seed=2), np.zeros(K), 20)
    npt.assert_allclose(pixels, normalised, rtol=1e-15)


@pytest.mark.parametrize("kwargs, message", [
    (dict(std=0.0), "std: must be positive"),
    (dict(std=-1.0), "std: must be positive"),
    (dict(std=np.full(K, math.nan)), "std: values must be finite"),
    (dict(std=np.zeros(K)), "std: every standard deviation must be positive"),
    (dict(std=np.ones(3)), r"std: expected shape \(8,\)"),
    (dict(std=0.01, seed=-1), "seed: must be an integer ≥ 0"),
    (dict(std=0.01, seed=1.5), "seed: must be an integer"),
    (dict(std=0.01, period=0.0), "FeatureNoise period: must be positive"),
])
def test_bad_arguments_are_refused_by_name(kwargs, message):
    args = dict(num_features=K, period=PERIOD)
    args.update(kwargs)
    with pytest.raises(ValueError, match="^" + message):
        FeatureNoise(**args)


def test_from_pixels_refuses_a_bad_focal_length():
    with pytest.raises(ValueError, match="^focal_length_px: must be positive"):
        FeatureNoise.FromPixels(num_features=K, std_px=1.0, focal_length_px=0.0,
                                period=PERIOD)
