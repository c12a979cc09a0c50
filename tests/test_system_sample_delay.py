"""SampleDelay (layer 3): at t_k the output is the input sampled at t_{k−d}, the
buffer starting full of the first sample; checked against the input's own clock
and against Drake's DiscreteTimeDelay once its zeros have left it."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import DiscreteTimeDelay

from drake_vs.systems.sample_delay import SampleDelay

PERIOD = 0.1


class _Clock(LeafSystem):
    """Outputs (t, t²): a signal that says when it was sampled."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorOutputPort("u", 2, lambda c, o: o.SetFromVector(
            [c.get_time(), c.get_time() ** 2]))


def _samples(frames, steps):
    """(ours, Drake's) outputs at t_k, read as the loop runner reads them: after
    AdvanceTo(t_k), before the events at t_k."""
    builder = DiagramBuilder()
    clock = builder.AddSystem(_Clock())
    ours = builder.AddSystem(SampleDelay(size=2, frames=frames, period=PERIOD))
    drakes = builder.AddSystem(DiscreteTimeDelay(PERIOD, frames, 2))
    builder.Connect(clock.get_output_port(), ours.get_input_port())
    builder.Connect(clock.get_output_port(), drakes.get_input_port())
    builder.ExportOutput(ours.get_output_port(), "ours")
    builder.ExportOutput(drakes.get_output_port(), "drakes")
    simulator = Simulator(builder.Build())
    diagram, context = simulator.get_system(), simulator.get_context()
    simulator.Initialize()
    out = []
    for k in range(steps):
        if k > 0:
            simulator.AdvanceTo(k * PERIOD)
        out.append((diagram.GetOutputPort("ours").Eval(context).copy(),
                    diagram.GetOutputPort("drakes").Eval(context).copy()))
        simulator.AdvancePendingEvents()
    return out


@pytest.mark.parametrize("frames", [1, 2, 3])
def test_the_output_is_the_input_d_samples_earlier(frames):
    samples = _samples(frames, 12)
    for k, (ours, drakes) in enumerate(samples):
        t = max(k - frames, 0) * PERIOD
        np.testing.assert_allclose(ours, [t, t * t], rtol=0, atol=1e-12)
        # Drake's d counts from its own update at t_k, which a reader at t_k does
        # not see yet: it reads u(t_{k−d−1}), zeros until its buffer has filled.
        if k >= frames and k + 1 < len(samples):
            np.testing.assert_array_equal(ours, samples[k + 1][1])
        if k <= frames:
            np.testing.assert_array_equal(drakes, [0.0, 0.0])


@pytest.mark.parametrize("kwargs, field", [
    ({"frames": 0}, "frames"), ({"frames": 1.0}, "frames"), ({"size": 0}, "size"),
    ({"period": -1.0}, "period")])
def test_bad_arguments_name_the_argument(kwargs, field):
    with pytest.raises(ValueError, match=field):
        SampleDelay(**{"size": 2, "frames": 1, "period": PERIOD, **kwargs})
