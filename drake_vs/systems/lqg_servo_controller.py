"""The LQG visual servo controller (34.5.1, [43], [44]): a steady-state Kalman filter
on the measured features and the LQR law on the task coordinates x = L̂⁺ ê of its
estimate, sampled periodically like VisualServoController."""

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_integer, check_non_negative, check_positive, check_shape
from drake_vs.control.law import DEFAULT_RCOND, pseudo_inverse
from drake_vs.control.lqg import (
    TASK_DIMENSION,
    check_positive_definite,
    check_positive_semidefinite,
    kalman_gain,
    lqg_update,
    lqr_gain,
    predicted_error,
    process_noise_covariance,
    task_space_model,
    warm_start_gain,
    weight_matrix,
)
from drake_vs.control.status import ServoStatus

__all__ = ["LqgServoController"]

_N = TASK_DIMENSION


def _noise_stds(name, value, n):
    """σ > 0 for each of n components, from a scalar or an (n,) vector."""
    if np.ndim(value) == 0:
        return np.full(n, check_positive(name, value))
    stds = check_shape(name, value, (n,))
    if not np.all(stds > 0):
        raise ValueError(f"{name}: every standard deviation must be positive")
    return stds


def _consecutive(start, sizes):
    """(start, size) of parts of ``sizes`` laid end to end from ``start``."""
    for size in sizes:
        yield start, size
        start += size


class LqgServoController(LeafSystem):
    """Samples the features every period and holds the LQG twist it computes.

    .. pydrake_system::

        name: LqgServoController
        input_ports:
        - features
        - desired_features
        - interaction_matrix
        - visibility (optional)
        - condition_number (optional)
        output_ports:
        - camera_twist
        - error
        - status
        - gain_solves
        - estimated_error

    At t = k · period it reads s, s* and L̂ (k×6, row-major: the filter's model
    needs L̂ itself, not L̂⁺), then (``drake_vs.control.lqg`` says why each part
    lives where it does):

    1. predicts the error from the last sample's, ê(k|k−1) = ê(k−1|k−1) +
       T ½ (L̂(k−1) + L̂(k)) v(k−1) (the sampled (34.3));
    2. corrects it with the measured e = s − s* through the steady-state Kalman
       gain of (A, C) = (I_k, I_k), W = Σ_w + T² L̂ Σ_v L̂ᵀ, V = Σ_n:
       ê(k|k) = ê(k|k−1) + L (e − ê(k|k−1));
    3. outputs v = −K L̂⁺ ê(k|k), K the LQR gain of x(k+1) = x(k) + T v(k) with
       the task-space weights Q, R (solved once, at construction).

    The filter starts from the first measurement, and again after a
    FEATURES_LOST or SINGULAR sample. The Kalman gain is solved at that first
    sample and again whenever ‖L̂ − L̂_solved‖_F > ``resolve_threshold`` ·
    ‖L̂_solved‖_F (W depends on L̂ when ``twist_noise_std`` is given);
    ``gain_solves`` counts those solves. ``error`` is the measured e,
    ``estimated_error`` ê(k|k) (zero when there is none).

    ``status`` holds a ServoStatus: FEATURES_LOST (a 0 in ``visibility`` or a
    feature not finite: zero twist), SINGULAR (L̂ not finite, of rank < 6, a
    ``condition_number`` above ``max_condition_number``, or a model the Riccati
    checks refuse: zero twist and no solve), CONVERGED when ‖e‖ <
    ``convergence_threshold``, else OK. The outputs are state, as
    VisualServoController's, so it plugs in where that one does.

    Args:
        num_features: k ≥ 6, the size of s.
        period: sampling period T [s] (> 0).
        Q: task-space state weight, 6×6 symmetric PSD, or q > 0 for q I.
        R: task-space input weight, 6×6 symmetric PD, or r > 0 for r I
            (``drake_vs.control.lqg.input_weight_for_gain`` gives the r of an
            IBVS gain λ).
        process_noise_std: σ_w, what the model misses per period in each
            feature [normalised units]: a scalar or k values (Σ_w = diag σ_w²).
            The filter's bandwidth: its gain is about σ_w/σ_n for σ_w ≪ σ_n.
        measurement_noise_std: σ_n of each feature in normalised image units
            (σ_px / f): a scalar or k values (Σ_n = diag σ_n²).
        twist_noise_std: optional σ_v of the executed twist (m/s, rad/s): a
            scalar or 6 values (Σ_v = diag σ_v²); None for an exact robot.
        resolve_threshold: relative change of L̂ that triggers a re-solve (≥ 0).
        convergence_threshold: ‖e‖ below which the status is CONVERGED.
        num_visibility_flags: size of the ``visibility`` port (0 for none).
        max_condition_number: cond(L̂) above which L̂ counts as singular.
    """

    def __init__(self, *, num_features, period, Q=1.0, R=1.0, process_noise_std,
                 measurement_noise_std, twist_noise_std=None, resolve_threshold=0.05,
                 convergence_threshold=0.0, num_visibility_flags=0,
                 max_condition_number=1.0 / DEFAULT_RCOND):
        super().__init__()
        k = check_integer("num_features", num_features, minimum=_N)
        self._k = k
        self._period = check_positive("LqgServoController period", period)
        Q = check_positive_semidefinite("Q", weight_matrix("Q", Q, _N), _N)
        R = check_positive_definite("R", weight_matrix("R", R, _N), _N)
        self._lqr_K = lqr_gain(*task_space_model(self._period), Q, R)
        self._process_stds = _noise_stds("process_noise_std", process_noise_std, k)
        self._twist_stds = (None if twist_noise_std is None
                            else _noise_stds("twist_noise_std", twist_noise_std, _N))
        self._V = np.diag(_noise_stds("measurement_noise_std", measurement_noise_std,
                                      k) ** 2)
        self._resolve_threshold = check_non_negative("resolve_threshold",
                                                     resolve_threshold)
        self._convergence_threshold = check_non_negative("convergence_threshold",
                                                         convergence_threshold)
        self._max_condition_number = check_positive(
            "max_condition_number", max_condition_number, allow_inf=True)
        num_visibility_flags = check_integer("num_visibility_flags",
                                             num_visibility_flags, minimum=0)

        self._s_port = self.DeclareVectorInputPort("features", k)
        self._s_star_port = self.DeclareVectorInputPort("desired_features", k)
        self._L_port = self.DeclareVectorInputPort("interaction_matrix", k * _N)
        self._visibility_port = (
            self.DeclareVectorInputPort("visibility", num_visibility_flags)
            if num_visibility_flags > 0 else None)
        self._cond_port = self.DeclareVectorInputPort("condition_number", 1)

        self._twist_index = self.DeclareDiscreteState(_N)
        self._error_index = self.DeclareDiscreteState(k)
        self._status_index = self.DeclareDiscreteState(
            BasicVector([float(ServoStatus.OK)]))
        self._solves_index = self.DeclareDiscreteState(1)
        self._estimate_index = self.DeclareDiscreteState(k)
        # The filter: [samples since it started (1), solves (1), the next
        # prediction's known part ê(k|k) + (T/2) L̂(k) v(k) (k), v(k) (6), L̂ at
        # the last solve (6k), the Kalman gain (k²)]; a zero L̂: no gain yet.
        self._samples, self._solves = 0, 1
        self._partial, self._previous_twist, self._L_solved, self._gain = (
            slice(start, start + size) for start, size in _consecutive(2, [k, _N, _N * k,
                                                                        k * k]))
        self._filter_index = self.DeclareDiscreteState(self._gain.stop)
        self.DeclareStateOutputPort("camera_twist", self._twist_index)
        self.DeclareStateOutputPort("error", self._error_index)
        self.DeclareStateOutputPort("status", self._status_index)
        self.DeclareStateOutputPort("gain_solves", self._solves_index)
        self.DeclareStateOutputPort("estimated_error", self._estimate_index)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)

    @property
    def lqr_gain(self):
        """K (6×6) of v = −K x̂."""
        return self._lqr_K.copy()

    def _visible(self, context):
        if self._visibility_port is None or not self._visibility_port.HasValue(context):
            return True
        return np.min(self._visibility_port.Eval(context)) >= 0.5  # NaN: not visible.

    def _singular(self, context, rank):
        cond = (self._cond_port.Eval(context)[0]
                if self._cond_port.HasValue(context) else 0.0)
        return rank < _N or not cond <= self._max_condition_number

    def _kalman_gain(self, filt, L_hat):
        """The gain for this L̂: the stored one, or solved again (and stored) when L̂
        moved by more than the threshold since; None if the checks refuse it."""
        L_solved = filt[self._L_solved].reshape(self._k, _N)
        reference = np.linalg.norm(L_solved)
        if reference > 0.0 and (np.linalg.norm(L_hat - L_solved)
                                <= self._resolve_threshold * reference):
            return filt[self._gain].reshape(self._k, self._k)
        W = process_noise_covariance(L_hat, self._period, self._process_stds,
                                     self._twist_stds)
        try:
            gain = kalman_gain(np.eye(self._k), np.eye(self._k), W, self._V)
        except ValueError:  # Refused before any solve.
            return None
        filt[self._L_solved] = L_hat.ravel()
        filt[self._gain] = gain.ravel()
        filt[self._solves] += 1.0
        return gain

    def _servo(self, context, filt, e):
        """(twist, ê, status) for a finite, visible e; updates ``filt``."""
        k = self._k
        L_hat = self._L_port.Eval(context).reshape(k, _N)
        L_pinv, rank, _ = pseudo_inverse(L_hat)  # Rank 0 for a non-finite L̂.
        gain = None if self._singular(context, rank) else self._kalman_gain(filt, L_hat)
        if gain is None:
            return np.zeros(_N), np.zeros(k), ServoStatus.SINGULAR
        samples = filt[self._samples]  # Since the filter started; 0: it starts now.
        prior = (predicted_error(filt[self._partial], filt[self._previous_twist], L_hat,
                                 self._period) if samples else None)
        update = lqg_update(e, L_hat, L_pinv, prior, self._lqr_K,
                            warm_start_gain(gain, samples), self._period)
        if not math.isfinite(float(update.camera_twist @ update.camera_twist)):
            return np.zeros(_N), np.zeros(k), ServoStatus.SINGULAR
        filt[self._samples] = samples + 1.0
        filt[self._partial] = update.partial_prediction
        filt[self._previous_twist] = update.camera_twist
        converged = math.sqrt(float(e @ e)) < self._convergence_threshold
        return (update.camera_twist, update.estimated_error,
                ServoStatus.CONVERGED if converged else ServoStatus.OK)

    def _Update(self, context, discrete_state):
        filt = context.get_discrete_state(self._filter_index).value().copy()
        e = self._s_port.Eval(context) - self._s_star_port.Eval(context)
        if math.isfinite(float(e @ e)) and self._visible(context):
            twist, estimate, status = self._servo(context, filt, e)
        else:
            twist, estimate = np.zeros(_N), np.zeros(self._k)
            e, status = np.where(np.isfinite(e), e, 0.0), ServoStatus.FEATURES_LOST
        if status in (ServoStatus.FEATURES_LOST, ServoStatus.SINGULAR):
            filt[self._samples] = 0.0  # The filter starts again from the next sample.
        discrete_state.get_mutable_vector(self._filter_index).SetFromVector(filt)
        discrete_state.get_mutable_vector(self._solves_index).SetAtIndex(
            0, filt[self._solves])
        discrete_state.get_mutable_vector(self._twist_index).SetFromVector(twist)
        discrete_state.get_mutable_vector(self._error_index).SetFromVector(e)
        discrete_state.get_mutable_vector(self._estimate_index).SetFromVector(estimate)
        discrete_state.get_mutable_vector(self._status_index).SetAtIndex(
            0, float(status))
