"""Gaussian image noise on a feature vector, one draw per sampling period."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_integer, check_positive, check_shape

__all__ = ["FeatureNoise"]


def _draw(seed, index, stds):
    """The index-th draw of ``seed``: a generator of its own per (seed, index), so
    a draw depends on nothing else (not on the context, not on earlier draws)."""
    return stds * np.random.default_rng((seed, index)).standard_normal(stds.size)


class FeatureNoise(LeafSystem):
    """Adds zero-mean Gaussian noise n to the features: ``noisy_features`` = s + n.

    .. pydrake_system::

        name: FeatureNoise
        input_ports:
        - features
        output_ports:
        - noisy_features
        - noise

    n is held over each period and redrawn at every t_k = k · period, so a
    controller sampling at the same period sees one independent draw per sample
    (at t_k it reads the draw made before its own update: draw k). The draws are
    this system's own discrete state (draw index, then n), not Drake's
    RandomSource: pydrake does not bind its ``set_fixed_seed``, and each new
    instance picks a new seed, so two loops built to compare laws would not see
    the same noise. Draw k is a function of
    (``seed``, k) alone, with numpy's PCG64, so the same seed gives the same
    sequence whatever the context. A NaN (or inf) feature stays NaN (inf): the
    noise does not make a lost feature look measured. ``noise`` is n itself.

    Args:
        num_features: k, the size of s.
        std: σ in normalised image units (σ_px / f), a scalar or k values.
        period: the sampling period [s] (> 0).
        seed: an integer ≥ 0.
    """

    def __init__(self, *, num_features, std, period, seed=0):
        super().__init__()
        k = check_integer("num_features", num_features, minimum=1)
        if np.ndim(std) == 0:
            self._stds = np.full(k, check_positive("std", std))
        else:
            self._stds = check_shape("std", std, (k,))
            if not np.all(self._stds > 0):
                raise ValueError("std: every standard deviation must be positive")
        self._seed = check_integer("seed", seed, minimum=0)
        period = check_positive("FeatureNoise period", period)
        self._noise_index = self.DeclareDiscreteState(
            BasicVector(np.append(0.0, _draw(self._seed, 0, self._stds))))
        self._s_port = self.DeclareVectorInputPort("features", k)
        self.DeclareVectorOutputPort(
            "noisy_features", k, self._CalcNoisyFeatures,
            prerequisites_of_calc={self._s_port.ticket(), self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "noise", k, self._CalcNoise, prerequisites_of_calc={self.xd_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._Update)

    @classmethod
    def FromPixels(cls, *, num_features, std_px, focal_length_px, period, seed=0):
        """σ given in pixels for a camera of focal length f [px]: σ = σ_px / f
        (34.7; the same f on both axes)."""
        f = check_positive("focal_length_px", focal_length_px)
        return cls(num_features=num_features,
                   std=np.asarray(check_positive("std_px", std_px)
                                  if np.ndim(std_px) == 0 else std_px) / f,
                   period=period, seed=seed)

    def _noise(self, context):
        return context.get_discrete_state(self._noise_index).value()[1:]

    def _CalcNoisyFeatures(self, context, output):
        output.SetFromVector(self._s_port.Eval(context) + self._noise(context))

    def _CalcNoise(self, context, output):
        output.SetFromVector(self._noise(context))

    def _Update(self, context, discrete_state):
        index = context.get_discrete_state(self._noise_index).value()[0] + 1.0
        discrete_state.get_mutable_vector(self._noise_index).SetFromVector(
            np.append(index, _draw(self._seed, int(index), self._stds)))
