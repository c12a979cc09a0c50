"""The control law v_c = −λ L̂⁺ e (34.5) and the pseudo-inverse it uses."""

import math

import numpy as np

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
    inv_sv = np.where(keep, 1.0 / np.where(keep, sv, 1.0), 0.0)
    L_pinv = np.swapaxes(Vt, -1, -2) @ (inv_sv[..., :, None] * np.swapaxes(U, -1, -2))
    return L_pinv, np.count_nonzero(keep, axis=-1), sv


def servo_velocity(L_pinv, e, gain):
    """v_c = −λ L̂⁺ e (34.5); shapes (..., 6, k), (..., k) → (..., 6)."""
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
