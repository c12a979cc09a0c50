"""L̂⁺ by the normal equations where that provably gives the SVD's status, and
by the SVD (``exact_inverse``) elsewhere.

For a k×6 L̂ (k ≥ 6) of full column rank, L̂⁺ = (L̂ᵀL̂)⁻¹ L̂ᵀ; with the Cholesky
factor L̂ᵀL̂ = C Cᵀ, (L̂ᵀL̂)⁻¹ = C⁻ᵀ C⁻¹. The eigenvalues μ of L̂ᵀL̂ are σ², and
μ_max ≤ tr(L̂ᵀL̂), 1/μ_min ≤ tr((L̂ᵀL̂)⁻¹) = ‖C⁻¹‖²_F, so

    cond(L̂)² = μ_max/μ_min ≤ τ = tr(L̂ᵀL̂) ‖C⁻¹‖²_F.

A sample with τ < FAST_CONDITION² (1e6) has cond(L̂) < 1e3, far below the
SINGULAR threshold 1/DEFAULT_RCOND = 1e6: its status is the SVD's whatever the
rounding, and its L̂⁺ differs from the SVD's by about ε cond² ≤ 1e-10 (relative).
Every other sample (τ ≥ 1e6, rank lost, L̂ not finite, k < 6) takes the SVD,
whose cond decides SINGULAR as the Drake loop does.

The bound is not the condition number: cond(L̂) and σ_min are computed exactly
(eigenvalues of L̂ᵀL̂, or the SVD) only where ``values`` is asked, NaN elsewhere.
"""

import numpy as np

from drake_vs.batch.engine import InverseSample, exact_inverse

__all__ = ["FAST_CONDITION", "cholesky_columns", "fast_inverse", "frobenius_squared",
           "inverse_factor"]

FAST_CONDITION = 1e3


def cholesky_columns(a):
    """(C, 1/diag(C), ok) of N symmetric n×n matrices A = C Cᵀ given entry by
    entry, ``a[i][j]`` (N,) arrays (i ≥ j read), written out on the (N,) arrays
    (LAPACK's batched calls cost more per 6×6 matrix than the arithmetic): C[i][j]
    for i > j, inv_d[j] = 1/C[j][j]. ``ok`` is False where a pivot is not positive
    (A not positive definite to rounding); the other outputs are then meaningless."""
    n = len(a)
    C = [[None] * n for _ in range(n)]
    inv_d = [None] * n
    ok = np.ones(np.shape(a[0][0]), dtype=bool)
    for j in range(n):
        pivot = a[j][j] - sum(C[j][k] * C[j][k] for k in range(j)) if j else a[j][j]
        ok &= pivot > 0.0
        inv_d[j] = 1.0 / np.sqrt(np.where(pivot > 0.0, pivot, 1.0))
        for i in range(j + 1, n):
            value = a[i][j] - sum(C[i][k] * C[j][k] for k in range(j)) if j else a[i][j]
            C[i][j] = value * inv_d[j]
    return C, inv_d, ok


def inverse_factor(C, inv_d):
    """Y = C⁻¹ (lower triangular, entry by entry) of ``cholesky_columns``' C."""
    n = len(inv_d)
    Y = [[None] * n for _ in range(n)]
    for i in range(n):
        Y[i][i] = inv_d[i]
        for j in range(i):
            Y[i][j] = -inv_d[i] * sum(C[i][k] * Y[k][j] for k in range(j, i))
    return Y


def frobenius_squared(Y):
    """‖Y‖²_F of a lower triangular Y given entry by entry."""
    n = len(Y)
    return sum(Y[i][j] * Y[i][j] for i in range(n) for j in range(i + 1))


def _normal_inverse(A):
    """(A⁻¹, ‖C⁻¹‖²_F, ok) of N symmetric 6×6 matrices A = C Cᵀ (N, 6, 6), by
    ``cholesky_columns`` and ``inverse_factor``."""
    n = A.shape[-1]
    a = np.moveaxis(A, 0, -1).copy()  # (6, 6, N): each entry contiguous.
    C, inv_d, ok = cholesky_columns(a)
    Y = inverse_factor(C, inv_d)
    frobenius = frobenius_squared(Y)
    inverse = np.empty_like(a)  # A⁻¹ = C⁻ᵀ C⁻¹: (i, j) = Σ_k≥max(i,j) Y_ki Y_kj.
    for i in range(n):
        for j in range(i + 1):
            inverse[i, j] = inverse[j, i] = sum(Y[k][i] * Y[k][j] for k in range(i, n))
    return np.ascontiguousarray(np.moveaxis(inverse, -1, 0)), frobenius, ok


def fast_inverse(L, values=True):
    """The InverseSample of L̂ (N, k, 6): its ``cond`` the bound √τ where that is
    below FAST_CONDITION, else the SVD's; ``values``: also the exact cond(L̂) and
    σ_min of every sample."""
    result = InverseSample()
    N, k = L.shape[0], L.shape[-2]
    # Finite sums: every entry finite (a sum that overflows only sends a sample
    # to the SVD).
    with np.errstate(over="ignore", invalid="ignore"):
        finite = np.isfinite(L.reshape(N, -1).sum(axis=1))
    L_finite = L if finite.all() else np.where(finite[:, None, None], L, 0.0)
    Lt = np.ascontiguousarray(np.swapaxes(L_finite, -1, -2))
    A = Lt @ L_finite
    trace = np.trace(A, axis1=-2, axis2=-1)
    # A positive diagonal is needed (not enough) for a Cholesky factor.
    candidate = finite & (k >= 6) & (np.diagonal(A, axis1=-2, axis2=-1).min(axis=-1) > 0.0)
    fast = np.zeros(N, dtype=bool)
    L_pinv = np.zeros((N, 6, k))
    if candidate.any():
        A_inv, frobenius, ok = _normal_inverse(
            A if candidate.all() else np.where(candidate[:, None, None], A, np.eye(6)))
        with np.errstate(invalid="ignore", over="ignore"):
            tau = trace * frobenius
        fast = candidate & ok & (tau < FAST_CONDITION**2)
        L_pinv = A_inv @ Lt
    result.cond = np.where(fast, np.sqrt(np.where(fast, tau, 0.0)) if fast.any() else 0.0,
                           np.nan)
    result.cond_value = np.full(N, np.nan)
    result.sv_min = np.full(N, np.nan)
    if values and fast.any():
        mu = np.linalg.eigvalsh(A[fast])
        result.cond_value[fast] = np.sqrt(mu[:, -1] / mu[:, 0])
        result.sv_min[fast] = np.sqrt(mu[:, 0])
    slow = np.flatnonzero(~fast)
    if slow.size:
        exact = exact_inverse(L[slow])
        L_pinv[slow] = exact.L_pinv
        result.cond[slow] = result.cond_value[slow] = exact.cond
        result.sv_min[slow] = exact.sv_min
    result.L_pinv = L_pinv
    return result
