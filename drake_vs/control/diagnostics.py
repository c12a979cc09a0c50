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
    if M.ndim == 2:  # One sample (every step of a loop): no batch overhead.
        return float(np.linalg.eigvalsh(M + M.T)[0]) / 2.0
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


# The camera's degrees of freedom: L̂ has 6 columns, so at most 6 singular values.
CAMERA_DOF = 6


def padded_singular_values(singular_values, size=CAMERA_DOF):
    """Singular values (..., m), largest first, with zeros appended up to ``size``
    (k < 6 features leave 6 − k camera motions that the image does not see)."""
    sv = np.asarray(singular_values, dtype=float)
    pad = [(0, 0)] * (sv.ndim - 1) + [(0, max(0, size - sv.shape[-1]))]
    return np.pad(sv, pad)[..., :size]


def motion_perceptibility(singular_values, rank):
    """w = √det(L̂ᵀL̂) = Π σ_i, the volume of the feature velocities that unit
    camera twists produce: the "motion perceptibility" of [47] (34.5.1), 0 when
    L̂ (k×6) has rank < 6, where some twist moves no feature. ``singular_values``
    are all min(k, 6) of L̂; ``rank`` counts those kept (``interaction_diagnostics``),
    so a σ below rcond·σ_max counts as 0, as in the pseudo-inverse."""
    sv = np.asarray(singular_values, dtype=float)
    full = (np.asarray(rank) == CAMERA_DOF) & (sv.shape[-1] == CAMERA_DOF)
    return np.where(full, np.prod(np.where(full[..., None], sv, 0.0), axis=-1), 0.0)


class ServoDiagnosticsSample(typing.NamedTuple):
    """What ``servo_diagnostics`` measures of one sample; never NaN.

    Attributes:
        singular_values: (6,) σ of L̂, largest first, zero-padded (all zeros for a
            non-finite L̂).
        perceptibility: w = Π σ_i (``motion_perceptibility``), 0 below rank 6.
        stability_margins: (2,) (``local``, ``global_``) of ``stability_margins``:
            λ_min of the symmetric part of L̂⁺L_e, positive for (34.14), and of
            L_e L̂⁺, positive for (34.13); zeros when not valid.
        margins_valid: 1 when L_e was given and L̂⁺, L_e are finite, else 0.
        interaction_error: ‖L̂ − L_e‖_F / ‖L_e‖_F, how far L̂ is from the true
            matrix (an L̂ learned from motion, 34.2.9; L̂* far from the goal); 0
            when not valid.
    """

    singular_values: np.ndarray
    perceptibility: float
    stability_margins: np.ndarray
    margins_valid: float
    interaction_error: float = 0.0


def servo_diagnostics(L_hat, L_hat_pinv, L_e=None, rcond=DEFAULT_RCOND):
    """The ServoDiagnosticsSample of one sample: L̂ (k, 6) and L̂⁺ (6, k), the
    matrices the law uses, and optionally L_e (k, 6), the true interaction matrix
    at the current pose. For k > 6 the global margin is at most 0: L_e L̂⁺ (k×k)
    has rank ≤ 6, so (34.13) cannot hold; for L̂ = L_e it is the projector onto
    the range of L_e, eigenvalues {0, 1}, margin 0."""
    # One sample of a loop: written for one (k, 6) L̂, every step, without the
    # batched helpers' per-call overhead (the same values as
    # interaction_diagnostics, padded_singular_values, motion_perceptibility).
    L_hat = np.asarray(L_hat, dtype=float)
    if L_hat.ndim > 2:
        return _batch_diagnostics(L_hat, L_hat_pinv, L_e, rcond)
    sv, w = np.zeros(CAMERA_DOF), 0.0
    finite = bool(np.isfinite(L_hat).all())  # LAPACK is never handed a NaN.
    if finite and L_hat.size:
        found = np.linalg.svd(L_hat, compute_uv=False)
        sv[:min(found.size, CAMERA_DOF)] = found[:CAMERA_DOF]
        rank = int(np.count_nonzero(found > rcond * found[0]))
        w = float(np.prod(found)) if rank == found.size == CAMERA_DOF else 0.0
    margins, valid, error = np.zeros(2), 0.0, 0.0
    if L_e is not None:
        L_hat_pinv = np.asarray(L_hat_pinv, dtype=float)
        L_e = np.asarray(L_e, dtype=float)
        # eigvalsh is LAPACK: never hand it a NaN or inf (it may not return).
        if np.isfinite(L_hat_pinv).all() and np.isfinite(L_e).all():
            found = stability_margins(L_hat_pinv, L_e)
            margins, valid = np.array([found["local"], found["global_"]]), 1.0
            scale = np.linalg.norm(L_e)
            if finite and scale > 0.0:
                error = float(np.linalg.norm(L_hat - L_e) / scale)
    return ServoDiagnosticsSample(sv, w, margins, valid, error)


def _batch_diagnostics(L_hat, L_hat_pinv, L_e, rcond):
    """``servo_diagnostics`` of a batch (..., k, 6) of samples: each field gets the
    batch's leading axes, each entry the value of that sample alone."""
    finite = np.isfinite(L_hat).all(axis=(-2, -1))
    found = interaction_diagnostics(np.where(finite[..., None, None], L_hat, 0.0), rcond)
    sv = np.where(finite[..., None], padded_singular_values(found.singular_values), 0.0)
    w = np.where(finite, motion_perceptibility(found.singular_values, found.rank), 0.0)
    batch = L_hat.shape[:-2]
    margins, valid, error = np.zeros(batch + (2,)), np.zeros(batch), np.zeros(batch)
    if L_e is not None:
        L_hat_pinv = np.asarray(L_hat_pinv, dtype=float)
        L_e = np.broadcast_to(np.asarray(L_e, dtype=float), L_hat.shape)
        ok = np.isfinite(L_hat_pinv).all(axis=(-2, -1)) & np.isfinite(L_e).all(axis=(-2, -1))
        zero = np.zeros_like(L_e)
        found = stability_margins(np.where(ok[..., None, None], L_hat_pinv, 0.0),
                                  np.where(ok[..., None, None], L_e, zero))
        margins = np.where(ok[..., None], np.stack([found["local"], found["global_"]],
                                                   axis=-1), 0.0)
        valid = ok.astype(float)
        scale = np.linalg.norm(np.where(ok[..., None, None], L_e, zero), axis=(-2, -1))
        usable = ok & finite & (scale > 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.linalg.norm(np.where(usable[..., None, None], L_hat - L_e, zero),
                                   axis=(-2, -1)) / scale
        error = np.where(usable, ratio, 0.0)
    return ServoDiagnosticsSample(sv, w, margins, valid, error)
