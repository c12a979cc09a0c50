"""LQG visual servoing (34.5.1, refs [43], [44]): the discretised error model, its
stabilisability and detectability tests, the LQR and steady-state Kalman gains
from Drake's Riccati solvers, and one sample of the law.

The model is (34.3) sampled at period T with the twist held over a period:
e(k+1) = e(k) + T L̂ v(k) + w(k), measured as e(k) + n(k). The twist computed at
t_k from s(t_k) acts over [t_k, t_k+1) (FreeFlyingCamera and the controllers
update at the same instants and the camera's pose follows the controller's new
state), so the loop has no extra period of delay and the state carries no
previous command.

- The Kalman filter runs on the features: (A, C) = (I_k, I_k) is detectable for
  any k, and with W = Σ_w + T² L̂ Σ_v L̂ᵀ (a feature-space floor, plus the twist
  noise seen through L̂) its gain follows L̂.
- The LQR runs in the task coordinates x = L̂⁺ e: with k > 6 features the pair
  (I_k, T L̂) is not stabilisable (the k − 6 directions outside the range of L̂
  sit at λ = 1 and no twist reaches them) and Drake's Riccati solver does not
  raise on such a pair, it aborts the process. For L̂ of full column rank 6,
  x(k+1) = x(k) + T v(k): the pair (I_6, T I_6) is controllable whatever L̂, so
  Q and R are task-space weights (6×6) and K does not depend on L̂; Q = q I,
  R = r I gives the IBVS law's uniform decay, at the gain of
  ``input_weight_for_gain``.

Every solve is preceded by the PBH tests and the weight checks here, so the
solvers only ever see what they accept; a failure is a one-line ValueError.
"""

import typing

import numpy as np
from pydrake.systems.controllers import DiscreteTimeLinearQuadraticRegulator
from pydrake.systems.estimators import DiscreteTimeSteadyStateKalmanFilter

from drake_vs.checks import check_positive

__all__ = [
    "LqgUpdate",
    "PBH_TOLERANCE",
    "TASK_DIMENSION",
    "check_positive_definite",
    "check_positive_semidefinite",
    "feature_space_model",
    "input_weight_for_gain",
    "is_detectable",
    "is_stabilizable",
    "kalman_gain",
    "lqg_update",
    "lqr_gain",
    "predicted_error",
    "process_noise_covariance",
    "task_space_model",
    "warm_start_gain",
    "weight_matrix",
]

TASK_DIMENSION = 6
# PBH rank tolerance, relative to the matrices' scale. Drake's test inside the
# solver is far stricter (it solves (I, diag(1, 1e-12)), which this refuses), so
# a pair passing here is well clear of the one that aborts.
PBH_TOLERANCE = 1e-9
# The eigenvalues of a PD matrix must exceed this × the largest: a covariance
# whose conditioning is beyond 1e13 is refused rather than handed to a solver.
PD_TOLERANCE = 1e-13


def _square(name, M, n=None):
    M = np.atleast_2d(np.asarray(M, dtype=float))
    if M.ndim != 2 or M.shape[0] != M.shape[1] or (n is not None and M.shape[0] != n):
        want = f"({n}, {n})" if n is not None else "square"
        raise ValueError(f"{name}: expected shape {want}, got {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ValueError(f"{name}: values must be finite")
    return M


def _uncontrollable_mode(A, B, tolerance):
    """The first eigenvalue λ of A with |λ| ≥ 1 at which rank [A − λI, B] < n
    (PBH), or None."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.asarray(B, dtype=float)
    B = B[:, None] if B.ndim == 1 else B
    if A.ndim != 2 or A.shape[0] != A.shape[1] or B.ndim != 2 or B.shape[0] != A.shape[0]:
        raise ValueError(f"(A, B): expected A (n, n) and B (n, m), got {A.shape} and "
                         f"{B.shape}")
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        return np.nan
    n = A.shape[0]
    scale = max(1.0, np.linalg.norm(A, 2), np.linalg.norm(B, 2) if B.size else 0.0)
    for lam in np.unique(np.linalg.eigvals(A)):  # A repeated λ (I's) once.
        if abs(lam) < 1.0 - tolerance:  # Stable modes need no input.
            continue
        pbh = np.hstack([A - lam * np.eye(n), B])
        if np.linalg.svd(pbh, compute_uv=False)[n - 1] <= tolerance * scale:
            return lam
    return None


def is_stabilizable(A, B, *, tolerance=PBH_TOLERANCE):
    """(A, B) is stabilisable: rank [A − λI, B] = n at every eigenvalue |λ| ≥ 1
    of A (PBH test, discrete time; a non-finite entry is not)."""
    return _uncontrollable_mode(A, B, tolerance) is None


def is_detectable(A, C, *, tolerance=PBH_TOLERANCE):
    """(A, C) is detectable: rank [A − λI; C] = n at every eigenvalue |λ| ≥ 1
    of A, i.e. (Aᵀ, Cᵀ) is stabilisable."""
    A, C = np.asarray(A, dtype=float), np.atleast_2d(np.asarray(C, dtype=float))
    return is_stabilizable(A.T, C.T, tolerance=tolerance)


def _symmetric(name, M, n):
    M = _square(name, M, n)
    if not np.allclose(M, M.T, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(M).max())):
        raise ValueError(f"{name}: must be symmetric")
    return 0.5 * (M + M.T)


def check_positive_semidefinite(name, M, n):
    """A symmetric PSD n×n matrix (symmetrised), or a ValueError naming it."""
    M = _symmetric(name, M, n)
    eig = np.linalg.eigvalsh(M)
    if eig[0] < -1e-12 * max(1.0, eig[-1]):
        raise ValueError(f"{name}: must be positive semi-definite, its smallest "
                         f"eigenvalue is {eig[0]:.3g}")
    return M


def check_positive_definite(name, M, n):
    """A symmetric PD n×n matrix (symmetrised), or a ValueError naming it."""
    M = _symmetric(name, M, n)
    eig = np.linalg.eigvalsh(M)
    if not eig[0] > PD_TOLERANCE * max(eig[-1], 0.0):
        raise ValueError(f"{name}: must be positive definite, its smallest "
                         f"eigenvalue is {eig[0]:.3g} (largest {eig[-1]:.3g})")
    return M


def weight_matrix(name, value, n):
    """A scalar w > 0 as w I_n, or an n×n matrix as given (checked by the caller)."""
    if np.ndim(value) == 0:
        return check_positive(name, value) * np.eye(n)
    return _square(name, value, n)


def _psd_factor(M):
    """C with CᵀC = M for a symmetric PSD M (the rows for the positive eigenvalues)."""
    eig, vectors = np.linalg.eigh(M)
    keep = eig > 1e-12 * eig[-1] if eig[-1] > 0 else np.zeros(eig.size, bool)
    return np.sqrt(eig[keep])[:, None] * vectors[:, keep].T


def _check_pair(A, B, n, m, name_A, name_B):
    A = _square(name_A, A, n)
    B = np.asarray(B, dtype=float)
    if B.shape != (n, m) or not np.all(np.isfinite(B)):
        raise ValueError(f"{name_B}: expected finite values of shape ({n}, {m}), got "
                         f"shape {B.shape}")
    return A, B


def lqr_gain(A, B, Q, R):
    """K of the discrete LQR u = −K x minimising Σ xᵀQx + uᵀRu for
    x(k+1) = A x(k) + B u(k) (Drake's DiscreteTimeLinearQuadraticRegulator).

    Raises ValueError (one line) for a Q not symmetric PSD, an R not symmetric PD,
    (A, B) not stabilisable or (A, Q^½) not detectable (the optimal loop would
    keep an unweighted unstable mode), before the solver is called.
    """
    A = _square("A", A)
    n = A.shape[0]
    B = np.asarray(B, dtype=float)
    B = B[:, None] if B.ndim == 1 else B
    A, B = _check_pair(A, B, n, B.shape[-1], "A", "B")
    Q = check_positive_semidefinite("Q", Q, n)
    R = check_positive_definite("R", R, B.shape[1])
    mode = _uncontrollable_mode(A, B, PBH_TOLERANCE)
    if mode is not None:
        mode = complex(mode)
        text = f"{mode.real:.6g}" if mode.imag == 0 else f"{mode:.6g}"
        raise ValueError(f"(A, B): not stabilisable, the mode at λ = {text} is not "
                         f"reached by B (no Riccati solve)")
    if not is_detectable(A, _psd_factor(Q)):
        raise ValueError("Q: (A, Q^½) is not detectable, an unstable mode of A has no "
                         "cost (no Riccati solve)")
    K, _ = DiscreteTimeLinearQuadraticRegulator(A, B, Q, R)
    return np.asarray(K)


def kalman_gain(A, C, W, V):
    """L of the steady-state predictor x̂⁺ = A x̂ + B u + L (y − C x̂) for
    x(k+1) = A x(k) + B u(k) + w, y = C x + n, E[wwᵀ] = W, E[nnᵀ] = V (Drake's
    DiscreteTimeSteadyStateKalmanFilter, L = A P Cᵀ (C P Cᵀ + V)⁻¹).

    Raises ValueError (one line) for a W or V not symmetric PD, or (A, C) not
    detectable, before the solver is called. With A = I the predictor's gain is
    also the filter's: x̂(k|k) = x̂(k|k−1) + L (y − C x̂(k|k−1)).
    """
    A = _square("A", A)
    n = A.shape[0]
    C = np.atleast_2d(np.asarray(C, dtype=float))
    if C.ndim != 2 or C.shape[1] != n or not np.all(np.isfinite(C)):
        raise ValueError(f"C: expected finite values of shape (m, {n}), got shape "
                         f"{C.shape}")
    W = check_positive_definite("process noise covariance W", W, n)
    V = check_positive_definite("measurement noise covariance V", V, C.shape[0])
    if not is_detectable(A, C):
        raise ValueError("(A, C): not detectable, an unstable mode of A is not seen by "
                         "C (no Riccati solve)")
    if not is_stabilizable(A, _psd_factor(W).T):  # Automatic for W PD; Drake checks it.
        raise ValueError("process noise covariance W: (A, W^½) is not stabilisable")
    return np.asarray(DiscreteTimeSteadyStateKalmanFilter(A, C, W, V))


def feature_space_model(L_hat, period):
    """(A, B) = (I_k, T L̂) of e(k+1) = e(k) + T L̂ v(k): not stabilisable for
    k > 6 (only what ``is_stabilizable`` should see, never a solver)."""
    L_hat = np.asarray(L_hat, dtype=float)
    return np.eye(L_hat.shape[0]), period * L_hat


def task_space_model(period):
    """(A, B) = (I_6, T I_6) of x(k+1) = x(k) + T v(k), x = L̂⁺ e."""
    return np.eye(TASK_DIMENSION), period * np.eye(TASK_DIMENSION)


def process_noise_covariance(L_hat, period, feature_stds, twist_stds=None):
    """W = diag(σ_w²) + T² L̂ diag(σ_v²) L̂ᵀ: per period, the model's own error in
    the features (σ_w, normalised units) and a twist executed with error σ_v
    (m/s, rad/s) seen through L̂."""
    W = np.diag(np.asarray(feature_stds, dtype=float) ** 2)
    if twist_stds is not None:
        L_hat = np.asarray(L_hat, dtype=float)
        W = W + period**2 * (L_hat * np.asarray(twist_stds, dtype=float) ** 2) @ L_hat.T
    return W


def input_weight_for_gain(gain, period, state_weight=1.0):
    """r such that the LQR of x⁺ = x + T u with Q = q I, R = r I is u = −λ x,
    the IBVS law's gain: r = q (1 − λT) T² / (λT)², for 0 < λT < 1."""
    a = check_positive("gain", gain) * check_positive("period", period)
    if not a < 1.0:
        raise ValueError(f"gain: λ·period must be < 1 for an LQR equivalent, got {a:g}")
    return check_positive("state_weight", state_weight) * (1.0 - a) * period**2 / a**2


class LqgUpdate(typing.NamedTuple):
    """One sample of the LQG law: the twist v(k), the filtered error ê(k|k) and the
    part of the next prediction known now, ê(k|k) + (T/2) L̂(k) v(k)."""

    camera_twist: np.ndarray
    estimated_error: np.ndarray
    partial_prediction: np.ndarray


def predicted_error(partial_prediction, previous_twist, L_hat, period):
    """ê(k|k−1) = ê(k−1|k−1) + T ½ (L̂(k−1) + L̂(k)) v(k−1): (34.3) over one period
    by the trapezoidal rule, with the L̂ of both ends (L̂(k) is known when the
    prediction is used). The first-order T L̂(k−1) v misses ½ T ΔL̂ v a period,
    which a slow filter would carry for 1/gain periods after a fast transient."""
    return partial_prediction + 0.5 * period * (L_hat @ previous_twist)


def warm_start_gain(steady_gain, samples):
    """L + (I − L)/(n + 1) for the n-th sample since the filter started from one
    measurement (n = 0 there, gain I). The steady-state gain L assumes an
    estimate as good as the filter's own, but the first one is a single
    measurement (covariance V): with L alone its error would fade only as
    (I − L)ⁿ, for 1/L periods (≈ σ_n/σ_w). Averaging the first samples, 1/(n + 1)
    (the Kalman gain of a random walk started from one measurement, W ≪ V),
    down to L removes that."""
    steady_gain = np.asarray(steady_gain, dtype=float)
    return steady_gain + (np.eye(steady_gain.shape[0]) - steady_gain) / (samples + 1.0)


def lqg_update(e_measured, L_hat, L_pinv, prior_error, lqr_K, kalman_L, period):
    """The filter and the law for one sample.

    ê(k|k) = ê(k|k−1) + L (e − ê(k|k−1)) (``prior_error`` ê(k|k−1); None starts
    from this measurement), v = −K L̂⁺ ê(k|k): the LQR on the task coordinates
    of the estimate.
    """
    e_hat = (np.asarray(e_measured, dtype=float) if prior_error is None
             else prior_error + kalman_L @ (e_measured - prior_error))
    v = -lqr_K @ (L_pinv @ e_hat)
    return LqgUpdate(v, e_hat, e_hat + 0.5 * period * (L_hat @ v))
