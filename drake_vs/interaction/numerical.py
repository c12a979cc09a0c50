"""Numerical estimation of the interaction matrix from observed motions (34.2.9).

Instead of the analytic L_s, observe the feature changes Δs caused by known small
motions Δv and fit L̂ to L̂ Δv = Δs (34.2): in one batch after probing N motions
(34.18, 34.19), or online by Broyden's rank-one update [28, 29]. Nothing here is
specific to a camera twist: given joint motions Δq instead of Δv_c, the same
functions estimate the joint-space Ĵ_s of ṡ = J_s q̇ (the chapter, end of 34.9);
the motion dimension n is read from the arrays, never assumed to be 6.

Conventions: A (n × N) holds the motions as columns, B (k × N) the feature changes
they caused, column for column. A probe set from ``probe_twists("symmetric")``
orders its columns in ± pairs (+δd₁, −δd₁, +δd₂, −δd₂, …).

Why the ± pairs are combined before fitting: with s(±δd) − s₀ = ±δ L d + ½δ² Q(d)
± O(δ³), the one-sided change has an O(δ) relative error, while the half
difference of a pair, (Δs₊ − Δs₋)/2 = δ L d + O(δ³), the central difference
around the same pose, has an O(δ²) one. For B A⁺ (34.18) it makes no difference
(the least-squares fit over exactly opposite columns is that central difference),
but for A B⁺ (34.19) it does: the raw 2N columns of B have rank k (> n for 8
point features), their extra singular values being the second-order terms Q, and
B⁺ inverts them. Measured on the ViSP tutorial's 4 points (benchmarks/
bench_numerical_interaction.py): ‖A B⁺ − L⁺‖/‖L⁺‖ = 3.0–3.1 at every δ with the raw
± columns and a plain pinv, 1e-6 at δ = 1e-3 with central differences truncated
to rank 6.
"""

import math

import numpy as np

from drake_vs.checks import (check_choice, check_integer, check_positive, check_range,
                             check_shape)
from drake_vs.control.law import DEFAULT_RCOND, reduced_svd

__all__ = [
    "DATA_PATTERNS",
    "PROBE_PATTERNS",
    "batch_interaction",
    "batch_interaction_pinv",
    "broyden_settings",
    "broyden_update",
    "central_differences",
    "is_symmetric",
    "probe_twists",
]

PROBE_PATTERNS = ("symmetric", "one_sided")
# "auto": the ± pairs of a symmetric probe set are found by their exact signs.
DATA_PATTERNS = ("auto",) + PROBE_PATTERNS
# The seed of the extra probe directions beyond the axes: the same set every call.
_EXTRA_DIRECTIONS_SEED = 0


def probe_twists(num_probes, amplitude, pattern="symmetric", *, directions=None,
                 dimension=None):
    """The probing motions Δv_c (or Δq) that the batch estimates (34.18, 34.19)
    are made of, as the columns of A.

    Args:
        num_probes: N, the number of directions. Without ``directions`` they are
            the ``dimension`` axes e_i, then N − dimension unit directions drawn
            from a fixed-seed normal distribution (the same every call). With
            ``directions``, None or its number of rows.
        amplitude: δ > 0, the norm of each motion (m and rad for a twist·period).
        pattern: "symmetric": each direction once with +δ and once with −δ,
            columns +δd₁, −δd₁, +δd₂, … (central differences, O(δ²) error);
            "one_sided": +δd_i only (O(δ) error).
        directions: optional (N, n) directions, normalised here; they must span
            the n-dimensional motion space.
        dimension: n, the motion dimension: 6 for a camera twist (the default),
            the number of joints for Ĵ_s; read from ``directions`` when given.

    Returns:
        A: (n, 2N) for "symmetric", (n, N) for "one_sided".

    Raises:
        ValueError (one line, naming the argument): fewer than n independent
        directions, an amplitude that is not positive and finite, a bad pattern.
    """
    check_choice("pattern", pattern, PROBE_PATTERNS)
    amplitude = check_positive("amplitude", amplitude)
    if directions is None:
        n = 6 if dimension is None else check_integer("dimension", dimension, minimum=1)
        N = check_integer("num_probes", num_probes)
        if N < n:
            raise ValueError(f"num_probes: {N} directions are fewer than the {n} "
                             f"independent motions needed")
        extra = np.random.default_rng(_EXTRA_DIRECTIONS_SEED).normal(size=(N - n, n))
        D = np.vstack([np.eye(n), extra])
    else:
        D = check_shape("directions", directions, (None, None))
        n = D.shape[1]
        if dimension is not None and check_integer("dimension", dimension) != n:
            raise ValueError(f"dimension: {dimension} but directions have {n} columns")
        if num_probes is not None and check_integer("num_probes", num_probes) != len(D):
            raise ValueError(f"num_probes: {num_probes} but {len(D)} directions given")
    norms = np.linalg.norm(D, axis=1)
    if n == 0 or not norms.min(initial=np.inf) > 0.0:
        raise ValueError("directions: every direction must be a non-zero vector")
    D = D / norms[:, None]
    span = np.linalg.matrix_rank(D)
    if span < n:
        raise ValueError(f"directions: span {span} of the {n} motion dimensions; "
                         f"need {n} independent motions")
    A = amplitude * D.T
    if pattern == "one_sided":
        return A
    return np.stack([A, -A], axis=-1).reshape(n, 2 * len(D))


def is_symmetric(A):
    """True where the columns of A come in exactly opposite pairs (2i, 2i + 1)."""
    A = np.asarray(A)
    return A.shape[1] % 2 == 0 and A.shape[1] > 0 and np.array_equal(
        A[:, 1::2], -A[:, 0::2])


def central_differences(A, B):
    """(A_c, B_c) = the half differences of the ± column pairs (2i, 2i + 1):
    (Δv₊ − Δv₋)/2 and (Δs₊ − Δs₋)/2, the central differences around the pose both
    probes started from (O(δ²) instead of O(δ), see the module docstring)."""
    if not is_symmetric(A):
        raise ValueError("A: the columns are not ± pairs (+δd₁, −δd₁, …)")
    return 0.5 * (A[:, 0::2] - A[:, 1::2]), 0.5 * (B[:, 0::2] - B[:, 1::2])


def _motion_data(A, B, pattern):
    """Checks A (n, N) and B (k, N) and combines ± pairs as ``pattern`` says."""
    check_choice("pattern", pattern, DATA_PATTERNS)
    A = check_shape("A", A, (None, None))
    B = check_shape("B", B, (None, A.shape[1]))
    if A.shape[1] == 0:
        raise ValueError("A: no motions (0 columns)")
    if pattern == "symmetric" or (pattern == "auto" and is_symmetric(A)):
        return central_differences(A, B)
    return A, B


def batch_interaction(A, B, *, pattern="auto", rcond=DEFAULT_RCOND):
    """L̂ = B A⁺ (34.18): the least-squares solution of L̂ A = B, column block by
    column block of L̂ (the chapter: "the six columns of L_s are estimated by
    solving six linear systems").

    Args:
        A: (n, N) the motions as columns (Δv_c, n = 6; or Δq, n joints).
        B: (k, N) the feature changes they caused.
        pattern: "auto" (± pairs found by their signs), "symmetric" (the columns
            must be ± pairs) or "one_sided" (the columns used as they are). The
            pairs are fitted as central differences (module docstring).
        rcond: singular values of A below rcond × the largest are dropped: where
            A does not span the motion space, L̂ is the minimum-norm fit (zero
            along the directions never moved).

    Returns:
        L̂: (k, n).
    """
    A, B = _motion_data(A, B, pattern)
    return B @ _truncated_pinv(A, min(A.shape), rcond)


def batch_interaction_pinv(A, B, rank=None, *, pattern="auto", rcond=DEFAULT_RCOND):
    """L̂⁺ = A B⁺ (34.19), from L⁺ Δs = Δv (34.17): the k columns of L̂⁺ are
    fitted directly, with B truncated to its top ``rank`` singular values.

    With k > n features, B has rank n only in the linear limit; its other singular
    values are second-order terms (and noise), which a plain B⁺ would invert.

    Args:
        A: (n, N) the motions; B: (k, N) the feature changes; pattern: as in
            ``batch_interaction``.
        rank: singular values of B kept, 1 … min of B's shape after the pairs are
            combined; default min(k, n).
        rcond: singular values below rcond × the largest are dropped too.

    Returns:
        L̂⁺: (n, k).
    """
    A, B = _motion_data(A, B, pattern)
    limit = min(B.shape)
    rank = min(B.shape[0], A.shape[0], limit) if rank is None else check_integer(
        "rank", rank, minimum=1, maximum=limit)
    return A @ _truncated_pinv(B, rank, rcond)


def _truncated_pinv(M, rank, rcond):
    """The pseudo-inverse of M's best rank-``rank`` approximation, singular values
    below rcond × the largest dropped as well (never a division by zero)."""
    U, sv, Vt = reduced_svd(M)
    keep = min(rank, int(np.count_nonzero(sv > rcond * sv[0])))
    return (Vt[:keep].T / sv[:keep]) @ U[:, :keep].T


def broyden_settings(alpha, min_motion):
    """(α, min_motion) of ``broyden_update``, checked: α in (0, 1] (beyond 1 the
    update overshoots the secant condition), min_motion ≥ 0; as floats."""
    return (check_range("alpha", alpha, above=0.0, at_most=1.0),
            check_range("min_motion", min_motion, at_least=0.0))


def broyden_update(L_hat, delta_s, delta_v, alpha=1.0, min_motion=0.0):
    """One Broyden update of L̂ (34.2.9, [28, 29]):

        L̂ ← L̂ + α (Δs − L̂ Δv) Δvᵀ / (Δvᵀ Δv).

    With α = 1 the new L̂ satisfies the secant condition L̂ Δv = Δs exactly and is
    unchanged on the directions orthogonal to Δv; α < 1 moves part way, which
    averages out feature noise.

    Args:
        L_hat: (k, n) the current estimate (n = 6 for L̂_s, n joints for Ĵ_s).
        delta_s: (k,) s(t + 1) − s(t).
        delta_v: (n,) the motion applied between the two samples (v_c·period, or
            Δq).
        alpha: update speed, in (0, 1].
        min_motion: ‖Δv‖ below which no update is made (≥ 0): the feature change
            of a tiny motion is mostly noise.

    Returns:
        (L̂_new, updated): L̂_new (k, n), and False with L̂ unchanged when
        ‖Δv‖ < min_motion, Δv = 0, or an input is not finite.

    Raises:
        ValueError: α not in (0, 1], min_motion < 0, or mismatched shapes.
    """
    alpha, min_motion = broyden_settings(alpha, min_motion)
    L_hat = np.asarray(L_hat, dtype=float)
    delta_s = np.asarray(delta_s, dtype=float)
    delta_v = np.asarray(delta_v, dtype=float)
    if L_hat.ndim != 2 or delta_s.shape != L_hat.shape[:1] or (
            delta_v.shape != L_hat.shape[1:]):
        raise ValueError(f"delta_s, delta_v: shapes {delta_s.shape}, {delta_v.shape} do "
                         f"not match L_hat {L_hat.shape} (expected (k,), (n,))")
    squared_motion = float(delta_v @ delta_v)
    if not (math.isfinite(squared_motion + float(delta_s @ delta_s) + L_hat.sum())
            and squared_motion > 0.0 and squared_motion >= min_motion * min_motion):
        return L_hat, False
    residual = delta_s - L_hat @ delta_v
    return L_hat + (alpha / squared_motion) * np.outer(residual, delta_v), True
