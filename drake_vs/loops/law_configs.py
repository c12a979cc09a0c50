"""The law's gain as a scenario gives it: a number λ, or ``!Adaptive {…}``, ViSP's
adaptive gain λ(‖e‖∞) (34.5.1), turned into what the laws take."""

import dataclasses

from drake_vs.control.law import AdaptiveGain

__all__ = ["Adaptive", "GainConfig", "law_gain", "largest_gain"]


@dataclasses.dataclass
class Adaptive:
    """λ(x) = (λ0 − λ∞) exp(−λ'0 x / (λ0 − λ∞)) + λ∞ with x = ‖e‖∞
    (``drake_vs.control.law.AdaptiveGain``): λ0 = ``gain_at_zero`` near the goal,
    λ∞ = ``gain_at_infinity`` far from it, λ'0 = ``slope_at_zero``. The defaults
    are those of ViSP's tutorial-ibvs-4pts (4, 0.4, 30)."""

    gain_at_zero: float = 4.0
    gain_at_infinity: float = 0.4
    slope_at_zero: float = 30.0

    def Validate(self, prefix="gain"):
        self.ToGain(prefix)

    def ToGain(self, prefix="gain"):
        """The AdaptiveGain; raises ValueError naming ``prefix.field``."""
        try:
            return AdaptiveGain(self.gain_at_zero, self.gain_at_infinity,
                                self.slope_at_zero)
        except ValueError as e:  # "field: why", from AdaptiveGain.Validate.
            raise ValueError(f"{prefix}.{e}") from None


# A scenario's ``gain``: a number, or a tagged Adaptive.
GainConfig = float | Adaptive


def law_gain(gain):
    """What the laws take for a scenario's ``gain``: the float λ, or the
    AdaptiveGain of an ``Adaptive``."""
    return gain.ToGain() if isinstance(gain, Adaptive) else float(gain)


def largest_gain(gain):
    """The largest λ a law may use (λ0 for an adaptive gain), for λ·period < 2."""
    return gain.gain_at_zero if isinstance(gain, Adaptive) else gain
