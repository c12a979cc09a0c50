"""The target-motion term ∂ê/∂t of the tracking law (34.31), four ways (34.8).

With a moving target the error changes as ė = L_e v_c + ∂e/∂t (34.30), and the
law v_c = −λ L̂⁺ e − L̂⁺ ∂ê/∂t cancels the motion only if L_e L̂⁺ ∂ê/∂t = ∂e/∂t
(34.33); with ∂ê/∂t = 0 the scalar model ė = −λe + b leaves e → b/λ. The
estimates here, each for VisualServoController's ``error_time_derivative``:

* ``integral_error_rate``: µ Σⱼ e(j), which cancels a constant b only;
* ``finite_difference_error_rate``: ė̂ − L̂ v̂_c with ė̂ = (e(t) − e(t − Δt))/Δt and
  v̂_c the twist applied over [t − Δt, t]: exactly b when L is constant;
* ``ConstantVelocityKalman``: that measurement filtered by a Kalman filter of a
  constant-velocity model in feature space (state (e, b) per feature);
* ``known_error_rate``: b = −L ᶜV_O V_O from the target's own twist, the ideal.
"""

import dataclasses

import numpy as np
from pydrake.systems.estimators import DiscreteTimeSteadyStateKalmanFilter

from drake_vs.checks import check_non_negative, check_positive
from drake_vs.spatial import twist_transform

__all__ = [
    "ConstantVelocityKalman",
    "check_integral_gain",
    "finite_difference_error_rate",
    "integral_error_rate",
    "integral_loop_spectral_radius",
    "known_error_rate",
]


def known_error_rate(L, X_CO, V_O):
    """b = ∂e/∂t = −L ᶜV_O V_O (34.30): the error's rate that the target's motion
    causes, seen from a camera at rest.

    A target moving with body twist V_O (v, ω in O) moves its points in C as the
    camera moving with −ᶜV_O V_O would, ᶜV_O the twist transform (34.15) at
    X_CO.

    Args:
        L: (k, 6) the interaction matrix, (v, ω) columns.
        X_CO: (4, 4) the target's pose in the camera frame.
        V_O: (6,) the target's body twist (v, ω), expressed in O.
    """
    X_CO = np.asarray(X_CO, dtype=float)
    V_C = twist_transform(X_CO[:3, :3], X_CO[:3, 3]) @ np.asarray(V_O, dtype=float)
    return -np.asarray(L, dtype=float) @ V_C


def finite_difference_error_rate(e, e_previous, L, v_c, period):
    """ė̂ − L̂ v̂_c with ė̂ = (e − e_previous)/period: the error's change over the
    period that the camera's twist v̂_c (applied over that period) does not
    explain. For ė = L v_c + b with L and b constant it is b exactly."""
    e, e_previous = np.asarray(e, dtype=float), np.asarray(e_previous, dtype=float)
    return (e - e_previous) / period - np.asarray(L, dtype=float) @ np.asarray(v_c, dtype=float)


def integral_error_rate(gain, error_sum):
    """µ Σⱼ e(j) (the chapter's integral term), ``error_sum`` the sum of the
    errors sampled so far, this one included."""
    return gain * np.asarray(error_sum, dtype=float)


def integral_loop_spectral_radius(gain, integral_gain, period):
    """The spectral radius of the sampled loop of one error component under the
    integral law, e_{k+1} = e_k − Δt (λ e_k + µ Σ_{j≤k} e_j) (L̂ = L): below 1
    exactly when that loop is stable."""
    a, m = gain * period, integral_gain * period
    if m == 0.0:  # Σ then never reaches e: the loop is e_{k+1} = (1 − a) e_k.
        return abs(1.0 - a)
    # State (e_k, Σ_{j<k} e_j): e_{k+1} = (1 − a − m) e_k − m Σ, Σ' = Σ + e_k.
    transition = np.array([[1.0 - a - m, -m], [1.0, 1.0]])
    return float(np.max(np.abs(np.linalg.eigvals(transition))))


def check_integral_gain(name, integral_gain, gain, period):
    """µ ≥ 0 and small enough for the sampled loop to stay stable at λ = ``gain``;
    raises ValueError naming ``name``."""
    integral_gain = check_non_negative(name, integral_gain)
    radius = integral_loop_spectral_radius(gain, integral_gain, period)
    if not radius < 1.0:
        raise ValueError(f"{name}: µ = {integral_gain:g} with λ = {gain:g} and period "
                         f"{period:g} s makes the sampled loop unstable (spectral radius "
                         f"{radius:.3g} ≥ 1); take a smaller µ")
    return integral_gain


@dataclasses.dataclass(frozen=True)
class ConstantVelocityKalman:
    """A steady-state Kalman filter of e and b = ∂e/∂t, each feature apart.

    The model, per feature and period Δt: e_{k+1} = e_k + Δt (u_k + b_k),
    b_{k+1} = b_k + w_k, measured y_k = e_k + n_k, with u_k = (L̂ v_c)_k the
    camera's part of ė over the period and w the white acceleration of the
    constant-velocity model (covariance q² [[Δt³/3, Δt²/2], [Δt²/2, Δt]]), n of
    standard deviation σ. ``gain`` is the filtered-form gain K = P⁻Cᵀ(CP⁻Cᵀ + σ²)⁻¹
    from the predictor gain that Drake's ``DiscreteTimeSteadyStateKalmanFilter``
    returns, L = A K.

    Timing: ``step`` at t_k takes the twist applied over [t_{k−1}, t_k] and the
    error measured at t_k, and returns (ê, b̂) at t_k given that measurement. b̂
    is the rate over the period just ended; the model predicts the same b for
    the period the command is about to be held over, so it is the feed-forward
    for that period, one period behind a b that changes (a sinusoid).

    Args:
        period: Δt [s].
        measurement_noise: σ, in the features' units.
        acceleration_noise: q, in the features' units per s^1.5.
    """

    period: float
    measurement_noise: float
    acceleration_noise: float

    def __post_init__(self):
        check_positive("period", self.period)
        check_positive("measurement_noise", self.measurement_noise)
        check_positive("acceleration_noise", self.acceleration_noise)

    @property
    def transition(self):
        return np.array([[1.0, self.period], [0.0, 1.0]])

    @property
    def gain(self):
        """K (2,): the correction of (ê, b̂) per unit of innovation."""
        dt, q = self.period, self.acceleration_noise
        W = q * q * np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]])
        V = np.array([[self.measurement_noise**2]])
        L = DiscreteTimeSteadyStateKalmanFilter(
            self.transition, np.array([[1.0, 0.0]]), W, V)
        return np.linalg.solve(self.transition, L).ravel()

    def step(self, state, y, u, gain=None):
        """One sample: ``state`` (2, k) the (ê, b̂) of the last sample, ``u`` (k)
        the camera's rate over the period since (L̂ v̂_c), ``y`` (k) the error
        measured now, or None where it was not (prediction only). Returns the new
        (2, k) state. ``gain``: K, if already computed."""
        e_hat, b_hat = np.asarray(state, dtype=float)
        predicted_e = e_hat + self.period * (np.asarray(u, dtype=float) + b_hat)
        if y is None:
            return np.stack([predicted_e, b_hat])
        K = self.gain if gain is None else gain
        innovation = np.asarray(y, dtype=float) - predicted_e
        return np.stack([predicted_e + K[0] * innovation, b_hat + K[1] * innovation])
