"""Diagnostics of L̂: rank, singular values, conditioning and the positivity
conditions of the stability analysis (34.13), (34.14)."""

import math
import typing

import numpy as np

from drake_vs.control.law import DEFAULT_RCOND, reduced_svd


class InteractionDiagnostics(typing.NamedTuple):
    """rank, singular values (largest first) and condition number σ_max/σ_min of L̂
    (inf when L̂ has lost rank, i.e. rank < min(k, 6))."""

    rank: np.ndarray
    singular_values: np.ndarray
    condition_number: np.ndarray


def condition_number(singular_values, rank):
    """σ_max/σ_min from singular values (largest first), inf where rank < their count."""
    sv = np.asarray(singular_values, dtype=float)
    if sv.ndim == 1:
        return float(sv[0] / sv[-1]) if rank == sv.size else math.inf
    full = np.asarray(rank) == sv.shape[-1]
    return np.where(full, sv[..., 0] / np.where(full, sv[..., -1], 1.0), np.inf)


def interaction_diagnostics(L, rcond=DEFAULT_RCOND):
    """Returns the InteractionDiagnostics of L̂ (..., k, 6)."""
    sv = reduced_svd(np.asarray(L, dtype=float))[1]
    rank = np.count_nonzero(sv > rcond * sv[..., :1], axis=-1)
    return InteractionDiagnostics(rank, sv, condition_number(sv, rank))


def _min_symmetric_eigenvalue(M):
    return np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, -1, -2)))[..., 0]


def stability_margins(L_hat_pinv, L_e):
    """The positivity tests of the stability analysis, when the true L_e is known.

    Returns a dict with
        ``local`` = λ_min of the symmetric part of L̂⁺ L_e (6×6), positive for the
        local asymptotic stability condition (34.14);
        ``global_`` = λ_min of the symmetric part of L_e L̂⁺ (k×k), positive for the
        global condition (34.13), which can hold only when k ≤ 6.
    A matrix M satisfies M > 0 when xᵀ M x > 0 for all x ≠ 0, that is when its
    symmetric part is positive definite.
    """
    L_hat_pinv = np.asarray(L_hat_pinv, dtype=float)
    L_e = np.asarray(L_e, dtype=float)
    return {
        "local": _min_symmetric_eigenvalue(L_hat_pinv @ L_e),
        "global_": _min_symmetric_eigenvalue(L_e @ L_hat_pinv),
    }
