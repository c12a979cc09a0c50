"""The control law v_c = −λ L̂⁺ e (34.5), its gain λ (constant or adaptive) and
the pseudo-inverse it uses."""

import dataclasses
import math
import sys

import numpy as np

from drake_vs.checks import check_non_negative, check_positive

# Singular values below DEFAULT_RCOND × the largest are treated as zero, as ViSP does.
DEFAULT_RCOND = 1e-6

try:
    # np.linalg.svd's own gufunc. The public wrapper spends as long as LAPACK itself
    # on an 8×6 matrix (checks and an errstate context), and the control loop calls
    # this every period.
    from numpy.linalg._umath_linalg import svd_s as _svd_gufunc

    def _lapack_svd(L):
        return _svd_gufunc(L, signature="d->ddd")
except ImportError:  # pragma: no cover - a numpy without it
    def _lapack_svd(L):
        return np.linalg.svd(L, full_matrices=False)


def reduced_svd(L):
    """U, σ, Vᵀ of L (..., k, n); for a matrix with a non-finite entry σ is NaN and
    U, Vᵀ are zeros. LAPACK is never handed a NaN or inf: it can loop forever on one.
    """
    if L.ndim == 2:
        if math.isfinite(L.sum()):
            return _lapack_svd(L)
        m = min(L.shape)
        return np.zeros((L.shape[0], m)), np.full(m, np.nan), np.zeros((m, L.shape[1]))
    finite = np.isfinite(L).all(axis=(-2, -1))
    U, sv, Vt = _lapack_svd(np.where(finite[..., None, None], L, 0.0))
    sv[~finite] = np.nan
    U[~finite] = 0.0
    Vt[~finite] = 0.0
    return U, sv, Vt


def pseudo_inverse(L, rcond=DEFAULT_RCOND):
    """Moore–Penrose pseudo-inverse by SVD, for k > 6, k = 6 and k < 6.

    Args:
        L: (..., k, 6) matrices.
        rcond: singular values below rcond × σ_max are dropped.

    Returns:
        L_pinv: (..., 6, k).
        rank: (...,) number of singular values kept (0 for a non-finite L, whose
            pseudo-inverse is then returned as zeros).
        singular_values: (..., min(k, 6)), largest first.
    """
    L = np.asarray(L, dtype=float)
    U, sv, Vt = reduced_svd(L)
    if L.ndim == 2:  # Unbatched fast path: keep the leading `rank` singular triplets.
        if sv[-1] > rcond * sv[0]:
            return (Vt.T / sv) @ U.T, sv.size, sv
        rank = int(np.count_nonzero(sv > rcond * sv[0]))
        return (Vt[:rank].T / sv[:rank]) @ U[:, :rank].T, rank, sv
    keep = sv > rcond * sv[..., :1]
    # V Σ⁻¹ Uᵀ with the unbatched path's operations (columns of V divided by σ),
    # so that each entry of a batch gets that path's bits.
    scaled_V = np.where(keep[..., None, :], np.swapaxes(Vt, -1, -2)
                        / np.where(keep, sv, 1.0)[..., None, :], 0.0)
    L_pinv = scaled_V @ np.swapaxes(U, -1, -2)
    return L_pinv, np.count_nonzero(keep, axis=-1), sv


@dataclasses.dataclass(frozen=True)
class AdaptiveGain:
    """λ(x) = (λ0 − λ∞) exp(−λ'0 x / (λ0 − λ∞)) + λ∞ with x = ‖e‖∞, ViSP's
    vpAdaptiveGain: λ0 near convergence, where the exponential decrease of e
    (34.5) is slow, λ∞ for a large error, where a large λ would ask for a large
    twist. λ(0) = λ0, dλ/dx(0) = −λ'0, λ(x) → λ∞ as x → ∞.

    The fields are ViSP's initStandard(gain_at_zero, gain_at_infinity,
    slope_at_zero), in that order; ``FromConstant(c)`` is its initFromConstant(c):
    λ ≡ c exactly. The sampled loop e_(k+1) = (1 − λT) e_k needs λ0·T < 2, λ0
    being the largest λ; nothing here knows T, so the caller checks it.

    Attributes:
        gain_at_zero: λ0 > 0, the gain at e = 0.
        gain_at_infinity: λ∞, 0 < λ∞ ≤ λ0.
        slope_at_zero: λ'0 > 0, minus the slope dλ/dx at x = 0; ≥ 0 (and unused)
            when λ0 = λ∞, a constant gain whose slope is 0.
    """

    gain_at_zero: float
    gain_at_infinity: float
    slope_at_zero: float

    def __post_init__(self):
        self.Validate()

    @classmethod
    def FromConstant(cls, gain):
        """λ ≡ ``gain`` (ViSP's initFromConstant)."""
        return cls(gain, gain, 0.0)

    def Validate(self, prefix=""):
        """Raises a one-line ValueError naming the first bad field (``prefix.``
        before it when given)."""
        name = f"{prefix}." if prefix else ""
        check_positive(f"{name}gain_at_zero", self.gain_at_zero)
        check_positive(f"{name}gain_at_infinity", self.gain_at_infinity)
        if not self.gain_at_zero >= self.gain_at_infinity:
            raise ValueError(f"{name}gain_at_zero: must be ≥ gain_at_infinity = "
                             f"{self.gain_at_infinity:g}, got {self.gain_at_zero:g}")
        if self.is_constant:
            check_non_negative(f"{name}slope_at_zero", self.slope_at_zero)
        else:
            check_positive(f"{name}slope_at_zero", self.slope_at_zero)

    @property
    def is_constant(self):
        return self.gain_at_zero == self.gain_at_infinity

    def value(self, x):
        """λ(x) for x = ‖e‖ ≥ 0 (a float, or an array of them)."""
        return adaptive_gain_value(x, self.gain_at_zero, self.gain_at_infinity,
                                   self.slope_at_zero)

    def __call__(self, e):
        """λ(‖e‖∞) of the error e (k,); of each row for (..., k)."""
        e = np.asarray(e, dtype=float)
        if e.ndim == 1:
            return self.value(float(np.max(np.abs(e), initial=0.0)))
        return self.value(np.max(np.abs(e), axis=-1, initial=0.0))


def adaptive_gain_value(x, gain_at_zero, gain_at_infinity, slope_at_zero):
    """λ(x) of AdaptiveGain from its three numbers, unchecked (the controllers
    keep them as a numeric parameter). As ViSP's initStandard, the exponent's
    rate λ'0/(λ0 − λ∞) is 0 when λ0 − λ∞ ≤ machine ε, so λ0 = λ∞ gives λ∞
    exactly, whatever x (inf included)."""
    if any(np.ndim(p) for p in (gain_at_zero, gain_at_infinity, slope_at_zero)):
        return _adaptive_gain_values(x, gain_at_zero, gain_at_infinity, slope_at_zero)
    a = gain_at_zero - gain_at_infinity
    rate = 0.0 if abs(a) <= sys.float_info.epsilon else slope_at_zero / a
    if np.ndim(x) == 0:
        return a + gain_at_infinity if rate == 0.0 else (
            a * math.exp(-rate * x) + gain_at_infinity)
    x = np.asarray(x, dtype=float)
    return np.full(x.shape, a + gain_at_infinity) if rate == 0.0 else (
        a * np.exp(-rate * x) + gain_at_infinity)


def _adaptive_gain_values(x, gain_at_zero, gain_at_infinity, slope_at_zero):
    """``adaptive_gain_value`` with one set of numbers per batch entry (arrays that
    broadcast with x): the same λ, entry by entry."""
    x, lambda_0, lambda_inf, slope = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (x, gain_at_zero, gain_at_infinity,
                                               slope_at_zero)))
    a = lambda_0 - lambda_inf
    constant = np.abs(a) <= sys.float_info.epsilon
    rate = np.where(constant, 0.0, slope / np.where(constant, 1.0, a))
    with np.errstate(invalid="ignore"):  # 0·inf where constant: not used.
        varying = a * np.exp(-rate * x) + lambda_inf
    return np.where(constant, a + lambda_inf, varying)


def check_gain(name, gain):
    """λ of a law: a positive finite number (as float) or a valid AdaptiveGain."""
    if isinstance(gain, AdaptiveGain):
        gain.Validate(name)
        return gain
    return check_positive(name, gain)


def gain_value(gain, e):
    """The λ that ``gain`` (a number or an AdaptiveGain) gives for the error e."""
    return gain(e) if isinstance(gain, AdaptiveGain) else gain


def servo_velocity(L_pinv, e, gain):
    """v_c = −λ L̂⁺ e (34.5); shapes (..., 6, k), (..., k) → (..., 6). ``gain`` is
    λ (a number, or one per batch entry) or an AdaptiveGain, taken at e."""
    gain = gain_value(gain, e)
    L_pinv = np.asarray(L_pinv)
    if L_pinv.ndim == 2:
        return -gain * (L_pinv @ e)
    return -np.asarray(gain)[..., None] * (L_pinv @ np.asarray(e)[..., None])[..., 0]


def saturate_twist(v_c, max_linear_speed=np.inf, max_angular_speed=np.inf):
    """Scales v_c = (v, ω) uniformly, keeping its direction, so that ‖v‖ and ‖ω‖
    stay within their limits.

    Returns:
        v_c_saturated: (..., 6).
        scale: (...,) the factor applied, in (0, 1]; 1 means no saturation.
    """
    v_c = np.asarray(v_c, dtype=float)
    linear = np.linalg.norm(v_c[..., :3], axis=-1)
    angular = np.linalg.norm(v_c[..., 3:], axis=-1)
    with np.errstate(divide="ignore"):
        scale = np.minimum(
            1.0,
            np.minimum(max_linear_speed / linear, max_angular_speed / angular),
        )
    return v_c * scale[..., None], scale
