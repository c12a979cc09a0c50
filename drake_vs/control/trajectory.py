"""Feature trajectory planning (34.5.3): a planned s*(t) and the law that tracks it.

A plan starts where the features are, s*(0) = s(0), so the error starts at zero
and, with the feed-forward term, stays small. With e = s − s*(t),
ė = L_e v_c − ṡ*, and asking ė = −λe gives the chapter's (unnumbered) law

    v_c = −λ L̂⁺ e + L̂⁺ ṡ*,

the second term anticipating the motion of s*. It is (34.31) with
∂ê/∂t = −ṡ*, so the servo controller's ``error_time_derivative`` input takes
−ṡ* from a plan.

The plans here are straight lines in feature space, s*(t) = s₀ + (s_f − s₀) τ(t/T),
with a time scaling τ: "linear" (constant speed; ṡ* jumps at 0 and T), "cubic"
(3u² − 2u³, zero velocity at both ends) or "min_jerk" (10u³ − 15u⁴ + 6u⁵, zero
velocity and acceleration at both ends). Before 0 and after T the plan holds
its end values with ṡ* = 0. For image points a straight line per point is not
in general a rigid motion's image, so it can only be tracked up to what L_e's
range allows (k > 6).
"""

import typing

import numpy as np

from drake_vs.checks import check_choice, check_positive
from drake_vs.control.law import servo_velocity

PROFILES = ("linear", "cubic", "min_jerk")


def _time_scaling(profile, u):
    """τ(u), τ'(u) on u ∈ [0, 1]."""
    if profile == "linear":
        return u, np.ones_like(u)
    if profile == "cubic":
        return u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u)
    if profile == "min_jerk":
        u2 = u * u
        return u2 * u * (10.0 + u * (-15.0 + 6.0 * u)), 30.0 * u2 * (1.0 - u) ** 2
    raise ValueError(f"unknown profile {profile!r}; expected one of {PROFILES}")


class FeatureTrajectory(typing.NamedTuple):
    """A straight-line feature plan from s_initial (at t = 0) to s_final (at t = T).

    Attributes:
        s_initial: (k,) s*(0), the features measured when the plan is made.
        s_final: (k,) s*(T), the goal features.
        duration: T > 0, seconds.
        profile: one of PROFILES.
    """

    s_initial: np.ndarray
    s_final: np.ndarray
    duration: float
    profile: str = "min_jerk"

    def evaluate(self, t):
        """(s*(t), ṡ*(t)); t a scalar or an (n,) array (giving (n, k) arrays)."""
        t = np.asarray(t, dtype=float)
        u = np.clip(t / self.duration, 0.0, 1.0)
        tau, dtau = _time_scaling(self.profile, u)
        inside = (t >= 0.0) & (t <= self.duration)
        if self.profile == "linear":  # Right-continuous velocity at the ends.
            inside = (t >= 0.0) & (t < self.duration)
        dtau = np.where(inside, dtau, 0.0)
        delta = self.s_final - self.s_initial
        s_star = self.s_initial + tau[..., None] * delta
        s_star_dot = (dtau[..., None] / self.duration) * delta
        return s_star, s_star_dot

    def value(self, t):
        """s*(t)."""
        return self.evaluate(t)[0]

    def velocity(self, t):
        """ṡ*(t)."""
        return self.evaluate(t)[1]


def plan_feature_trajectory(s_initial, s_final, duration, *, profile="min_jerk"):
    """Returns the FeatureTrajectory from s_initial = s(0) to s_final in duration s."""
    s_initial = np.array(s_initial, dtype=float)
    s_final = np.array(s_final, dtype=float)
    if s_initial.shape != s_final.shape or s_initial.ndim != 1:
        raise ValueError(
            f"s_initial {s_initial.shape} and s_final {s_final.shape} must be equal (k,)")
    duration = check_positive("duration", duration)
    check_choice("profile", profile, PROFILES)
    return FeatureTrajectory(s_initial, s_final, duration, profile)


def tracking_velocity(L_pinv, e, s_star_dot, gain, *, feed_forward=True):
    """v_c = −λ L̂⁺ e + L̂⁺ ṡ* (34.5.3); without feed_forward, −λ L̂⁺ e (34.5).

    Args:
        L_pinv: (6, k) L̂⁺.
        e: (k,) s − s*(t).
        s_star_dot: (k,) ṡ*(t).
        gain: λ.
    """
    v_c = servo_velocity(L_pinv, e, gain)
    if feed_forward:
        v_c = v_c + np.asarray(L_pinv) @ np.asarray(s_star_dot, dtype=float)
    return v_c
