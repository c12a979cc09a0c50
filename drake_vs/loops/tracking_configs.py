"""The tracking law configs (34.8): how a scenario's law estimates ∂e/∂t, the
error's rate that a moving target causes, picked by its tag
(``tracking: !Kalman {measurement_noise_px: 0.5}``). Each is the
``error_time_derivative`` feed-forward of v_c = −λ L̂⁺ e − L̂⁺ ∂ê/∂t (34.31); see
``drake_vs.control.tracking`` for the estimates and ``TargetMotionEstimator``
for their timing.
"""

import dataclasses
import typing

from drake_vs.checks import check_range

__all__ = [
    "FiniteDifference",
    "Integral",
    "Kalman",
    "KnownTwist",
    "MAX_ACCELERATION_NOISE",
    "MAX_TRACKING_NOISE_PX",
    "NoCompensation",
    "TRACKING_CONFIGS",
    "TrackingConfig",
]

# A Kalman law's measurement noise [px]: as the feature noise a scenario may add
# (≤ 20 px, beyond which the noise is larger than the target's image).
MAX_TRACKING_NOISE_PX = 20.0
# Its acceleration noise q [normalised units / s^1.5]: a target image swinging
# 0.1 (55 px at f = 554 px) at 5 Hz accelerates by (2π·5)² · 0.1 ≈ 100 /s².
MAX_ACCELERATION_NOISE = 100.0


@dataclasses.dataclass
class NoCompensation:
    """∂ê/∂t = 0 (the default): a target moving at a constant rate leaves the
    error e = b/λ (34.32 and the scalar model after it)."""

    name: typing.ClassVar[str] = "none"
    mode: typing.ClassVar[str | None] = None

    def Validate(self, prefix="tracking"):
        pass


@dataclasses.dataclass
class Integral:
    """∂ê/∂t = µ Σⱼ e(j), µ = ``gain`` ≥ 0 (per sample): cancels the error of a
    target at constant velocity, not of one that accelerates. µ must keep the
    sampled loop stable at the scenario's λ and period (checked with them)."""

    gain: float = 0.02
    name: typing.ClassVar[str] = "integral"
    mode: typing.ClassVar[str] = "integral"

    def Validate(self, prefix="tracking"):
        check_range(f"{prefix}.gain", self.gain, at_least=0.0)


@dataclasses.dataclass
class FiniteDifference:
    """∂ê/∂t = ė̂ − L̂ v̂_c, ė̂ = (e(t) − e(t − Δt))/Δt and v̂_c the twist the
    robot realised over [t − Δt, t]: exact for a constant rate, noisy with noisy
    features (the difference divides the noise by Δt)."""

    name: typing.ClassVar[str] = "finite_difference"
    mode: typing.ClassVar[str] = "finite_difference"

    def Validate(self, prefix="tracking"):
        pass


@dataclasses.dataclass
class Kalman:
    """The finite-difference estimate filtered: a steady-state Kalman filter of
    (e, b) per feature with a constant-velocity model (``ConstantVelocityKalman``),
    its gain from Drake's ``DiscreteTimeSteadyStateKalmanFilter``.
    ``measurement_noise_px`` is the features' noise σ [px] (converted with the
    camera's focal length), ``acceleration_noise`` q how fast b may change
    [normalised units / s^1.5]: a larger q follows a changing b sooner, a smaller
    one smooths the noise more."""

    measurement_noise_px: float = 0.5
    acceleration_noise: float = 0.5
    name: typing.ClassVar[str] = "kalman"
    mode: typing.ClassVar[str] = "kalman"

    def Validate(self, prefix="tracking"):
        check_range(f"{prefix}.measurement_noise_px", self.measurement_noise_px,
                    above=0.0, at_most=MAX_TRACKING_NOISE_PX, unit=" px")
        check_range(f"{prefix}.acceleration_noise", self.acceleration_noise,
                    above=0.0, at_most=MAX_ACCELERATION_NOISE)


@dataclasses.dataclass
class KnownTwist:
    """∂ê/∂t = −L̂ ᶜV_O V_O from the target's true pose and twist (the trajectory
    source's): the ideal feed-forward, for reference."""

    name: typing.ClassVar[str] = "known"
    mode: typing.ClassVar[str] = "known"

    def Validate(self, prefix="tracking"):
        pass


TRACKING_CONFIGS = (NoCompensation, Integral, FiniteDifference, Kalman, KnownTwist)
TrackingConfig = typing.Union[TRACKING_CONFIGS]
