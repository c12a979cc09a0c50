"""Disks missed by a detector at random: each point dropped with a probability,
one draw per sampling period."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_vs.checks import check_integer, check_positive, check_range

__all__ = ["FeatureDropout"]

# The draws' own stream beside FeatureNoise's (seed, index): the same seed then
# gives noise and dropouts that do not depend on each other.
_DROPOUT_STREAM = 1


def dropout_mask(seed, index, num_points, probability):
    """The index-th draw of ``seed``: (n,) bools, True where a point is dropped.
    A generator of its own per (seed, index), so a draw depends on nothing else."""
    uniform = np.random.default_rng((seed, index, _DROPOUT_STREAM)).random(num_points)
    return uniform < probability


class FeatureDropout(LeafSystem):
    """Reports each point, independently and with ``probability``, as not found
    in the current frame, as FeatureDetector reports a disk it misses: its two
    features and its depth 0, its visibility 0.

    .. pydrake_system::

        name: FeatureDropout
        input_ports:
        - features
        - depths
        - visibility
        output_ports:
        - features
        - depths
        - visibility
        - dropped

    The mask is held over each period [t_k, t_{k+1}), t_k = k · period: draw k,
    a function of (``seed``, k) alone (numpy's PCG64), as FeatureNoise's draws
    are. It is a function of the time, not a state, so every evaluation at t_k
    (before or after the controller's update there) sees the same frame's
    mask. ``dropped`` is 1 where the mask drops a point (seen or not).

    Args:
        num_points: n (features are 2n: x_0, y_0, x_1, …).
        probability: in [0, 1).
        period: the sampling period [s] (> 0).
        seed: an integer ≥ 0.
    """

    def __init__(self, *, num_points, probability, period, seed=0):
        super().__init__()
        n = self._n = check_integer("num_points", num_points, minimum=1)
        self._p = check_range("probability", probability, at_least=0.0, below=1.0)
        self._seed = check_integer("seed", seed, minimum=0)
        self._period = check_positive("FeatureDropout period", period)
        self._s_port = self.DeclareVectorInputPort("features", 2 * n)
        self._z_port = self.DeclareVectorInputPort("depths", n)
        self._v_port = self.DeclareVectorInputPort("visibility", n)
        t = {self.time_ticket()}
        self.DeclareVectorOutputPort(
            "features", 2 * n, self._CalcFeatures,
            prerequisites_of_calc=t | {self._s_port.ticket()})
        self.DeclareVectorOutputPort(
            "depths", n, self._CalcDepths,
            prerequisites_of_calc=t | {self._z_port.ticket()})
        self.DeclareVectorOutputPort(
            "visibility", n, self._CalcVisibility,
            prerequisites_of_calc=t | {self._v_port.ticket()})
        self.DeclareVectorOutputPort("dropped", n, self._CalcDropped,
                                     prerequisites_of_calc=t)

    def _dropped(self, context):
        # t_k = k · period lands within round-off of k · period: the frame is the
        # nearest k below t + 1e-9 periods.
        index = int(np.floor(context.get_time() / self._period + 1e-9))
        return dropout_mask(self._seed, index, self._n, self._p)

    def _CalcFeatures(self, context, output):
        output.SetFromVector(np.where(np.repeat(self._dropped(context), 2), 0.0,
                                      self._s_port.Eval(context)))

    def _CalcDepths(self, context, output):
        output.SetFromVector(np.where(self._dropped(context), 0.0,
                                      self._z_port.Eval(context)))

    def _CalcVisibility(self, context, output):
        output.SetFromVector(np.where(self._dropped(context), 0.0,
                                      self._v_port.Eval(context)))

    def _CalcDropped(self, context, output):
        output.SetFromVector(self._dropped(context).astype(float))
