"""A measurement that arrives some sampling periods late."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_integer, check_positive

__all__ = ["SampleDelay"]


class SampleDelay(LeafSystem):
    """Outputs its input as sampled ``frames`` periods earlier: at t_k, u(t_{k−d}).

    .. pydrake_system::

        name: SampleDelay
        input_ports:
        - u
        output_ports:
        - y

    The d samples are this system's discrete state, oldest first: at each
    t_k = k · period the oldest is dropped and u(t_k) appended, so a controller
    sampling at the same t_k reads y = u(t_{k−d}) (the state before both
    updates). Drake's DiscreteTimeDelay differs twice: a reader updating at the
    same t_k sees its u(t_{k−d−1}), one frame more, and its buffer starts at 0
    (a visibility 0, a lost target, at the start). This buffer starts full of
    u(t_0), taken at initialization: the frames before the start are the first
    one, and y(t_k) = u(t_0) for k ≤ d.

    Args:
        size: the size of u.
        frames: d, an integer ≥ 1.
        period: the sampling period [s] (> 0).
    """

    def __init__(self, *, size, frames, period):
        super().__init__()
        self._size = check_integer("SampleDelay size", size, minimum=1)
        self._frames = check_integer("SampleDelay frames", frames, minimum=1)
        period = check_positive("SampleDelay period", period)
        self._state = self.DeclareDiscreteState(
            BasicVector(np.zeros(self._frames * self._size)))
        self._u_port = self.DeclareVectorInputPort("u", self._size)
        self.DeclareVectorOutputPort("y", self._size, self._CalcOutput,
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareInitializationDiscreteUpdateEvent(self._Fill)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._Shift)

    def _CalcOutput(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._state).value()[:self._size])

    def _Fill(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.tile(self._u_port.Eval(context), self._frames))

    def _Shift(self, context, discrete_state):
        samples = context.get_discrete_state(self._state).value()
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([samples[self._size:], self._u_port.Eval(context)]))
