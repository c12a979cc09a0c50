"""The law as a scenario gives it: its gain — a number λ, or ``!Adaptive {…}``,
ViSP's adaptive gain λ(‖e‖∞) (34.5.1) — and which law, ``!Proportional {}`` (the
default, v = −λ L̂⁺ e) or ``!Lqg {…}`` (34.5.1, [43], [44]), turned into what the
laws take."""

import dataclasses

from drake_vs.checks import check_non_negative, check_positive
from drake_vs.control.law import AdaptiveGain

__all__ = ["Adaptive", "GainConfig", "LawConfig", "Lqg", "Proportional", "law_gain",
           "largest_gain"]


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


@dataclasses.dataclass
class Proportional:
    """The law v = −λ L̂⁺ e (34.4), or the scheme's own (partitioned, switching)."""

    def Validate(self, prefix="law"):
        pass


@dataclasses.dataclass
class Lqg:
    """The LQG servo (34.5.1; ``drake_vs.systems.LqgServoController``): a
    steady-state Kalman filter on the measured features and the LQR law on the
    task coordinates x = L̂⁺ê, which trades the error against the robot's motion.

    Q = ``state_weight`` I₆ and R = ``input_weight`` I₆ weigh x and the twist;
    ``input_weight`` 0 takes the R at which the LQR gain is the scenario's λ
    (``drake_vs.control.lqg.input_weight_for_gain``). The filter assumes the
    features' noise ``measurement_noise_px`` [px] and a model error per period of
    ``process_noise_ratio`` × that (its bandwidth: the smaller, the more it
    smooths and the slower it follows). It re-solves its gain when L̂ has changed
    by ``resolve_threshold`` (relative) since the last solve.
    """

    state_weight: float = 1.0
    input_weight: float = 0.0
    measurement_noise_px: float = 1.0
    process_noise_ratio: float = 1e-3
    resolve_threshold: float = 0.05

    def Validate(self, prefix="law"):
        check_positive(f"{prefix}.state_weight", self.state_weight)
        check_non_negative(f"{prefix}.input_weight", self.input_weight)
        check_positive(f"{prefix}.measurement_noise_px", self.measurement_noise_px)
        if not 0.0 < check_positive(f"{prefix}.process_noise_ratio",
                                    self.process_noise_ratio) <= 1.0:
            raise ValueError(f"{prefix}.process_noise_ratio: must be in (0, 1], got "
                             f"{self.process_noise_ratio!r}")
        check_non_negative(f"{prefix}.resolve_threshold", self.resolve_threshold)


# A scenario's ``law``.
LawConfig = Proportional | Lqg
