"""A target partly hidden for a while: visibility flags masked over a time window."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_vs.checks import check_integer, check_non_negative

__all__ = ["TimedOcclusion"]


class TimedOcclusion(LeafSystem):
    """Clears the visibility flags of some points during [start, start + duration).

    .. pydrake_system::

        name: TimedOcclusion
        input_ports:
        - visibility
        output_ports:
        - visibility

    For a sensor that does not render (PointProjector): what an occluder passing
    in front of those points would do to a detector, which reports them lost.

    Args:
        num_points: n, the size of ``visibility``.
        points: the indices of the points hidden.
        start, duration: the window [s] (≥ 0).
    """

    def __init__(self, *, num_points, points, start, duration):
        super().__init__()
        n = check_integer("num_points", num_points, minimum=1)
        self._hidden = np.zeros(n, dtype=bool)
        for i, point in enumerate(points):
            self._hidden[check_integer(f"points[{i}]", point, minimum=0,
                                       maximum=n - 1)] = True
        self._start = check_non_negative("start", start)
        self._end = self._start + check_non_negative("duration", duration)
        self._input = self.DeclareVectorInputPort("visibility", n)
        self.DeclareVectorOutputPort("visibility", n, self._Calc)

    def _Calc(self, context, output):
        visible = self._input.Eval(context)
        if self._start <= context.get_time() < self._end:
            visible = np.where(self._hidden, 0.0, visible)
        output.SetFromVector(visible)
