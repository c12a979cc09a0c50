"""One step of the servo law with its safeguards: what the controller system runs."""

import math
import typing

import numpy as np

from drake_vs.control.law import DEFAULT_RCOND, servo_velocity
from drake_vs.control.status import ServoStatus


class ServoCommand(typing.NamedTuple):
    """The result of one control step: the twist v_c, the error e and the status."""

    camera_twist: np.ndarray
    error: np.ndarray
    status: ServoStatus


def servo_step(s, s_star, L_pinv, gain, *, visible=None, condition_number=None,
               convergence_threshold=0.0, max_condition_number=1.0 / DEFAULT_RCOND,
               error_time_derivative=None):
    """v_c = −λ L̂⁺ (s − s*) − L̂⁺ ∂ê/∂t for one sample, never returning a
    non-finite twist.

    Args:
        s, s_star: (k,) current and desired features.
        L_pinv: (6, k) L̂⁺.
        gain: λ > 0.
        visible: optional flags, one per measured point; any 0 (or NaN) means
            features lost.
        condition_number: optional cond(L̂); above ``max_condition_number`` (or not
            finite) L̂ has lost rank and the status is SINGULAR.
        convergence_threshold: status CONVERGED when ‖e‖ is below it.
        error_time_derivative: optional ∂ê/∂t, the error's variation that the
            camera does not cause (34.31): −ṡ* for a planned s*(t) (34.5.3), the
            target's motion when tracking (34.8). If it is not finite the twist is
            not either: zero, status SINGULAR.

    Returns:
        ServoCommand. The twist is zero when features are lost or when it would not
        be finite, and the error is zeroed where it is not finite. A rank-deficient
        L̂ still gets the pseudo-inverse's minimum-norm command (with status
        SINGULAR): that is what the pseudo-inverse is for, and the chapter's
        L̂ = (L_e + L_e*)/2 at a 90° rotation is such a case.
    """
    if np.ndim(s) > 1:
        return _servo_steps(s, s_star, L_pinv, gain, visible, condition_number,
                            convergence_threshold, max_condition_number,
                            error_time_derivative)
    e = np.asarray(s, dtype=float) - np.asarray(s_star, dtype=float)
    squared_norm = float(e @ e)  # Not finite exactly when some entry of e is not.
    if not math.isfinite(squared_norm) or (
            visible is not None
            and not np.asarray(visible).min() >= 0.5):  # NaN: not visible.
        return ServoCommand(
            np.zeros(6), np.where(np.isfinite(e), e, 0.0), ServoStatus.FEATURES_LOST)
    v = servo_velocity(L_pinv, e, gain)
    if error_time_derivative is not None:
        v = v - np.asarray(L_pinv) @ np.asarray(error_time_derivative, dtype=float)
    if not math.isfinite(float(v @ v)):
        return ServoCommand(np.zeros(6), e, ServoStatus.SINGULAR)
    if math.sqrt(squared_norm) < convergence_threshold:
        return ServoCommand(v, e, ServoStatus.CONVERGED)
    if condition_number is not None and not (condition_number <= max_condition_number):
        return ServoCommand(v, e, ServoStatus.SINGULAR)
    return ServoCommand(v, e, ServoStatus.OK)


def _servo_steps(s, s_star, L_pinv, gain, visible, condition_number,
                 convergence_threshold, max_condition_number, error_time_derivative):
    """``servo_step`` of a batch (..., k) of samples, each as the single step
    decides it; the status is an int array of ServoStatus codes. ``gain``,
    ``condition_number`` and ``convergence_threshold`` are a number or one per
    sample."""
    e = np.asarray(s, dtype=float) - np.asarray(s_star, dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):
        squared_norm = np.sum(e * e, axis=-1)
    lost = ~np.isfinite(squared_norm)
    if visible is not None:
        lost |= ~(np.min(visible, axis=-1) >= 0.5)  # NaN: not visible.
    finite_e = np.where(np.isfinite(e), e, 0.0)
    L_pinv = np.asarray(L_pinv, dtype=float)
    gain = np.where(lost, 1.0, np.broadcast_to(gain, lost.shape))
    with np.errstate(invalid="ignore", over="ignore"):
        v = servo_velocity(L_pinv, finite_e, gain)
        if error_time_derivative is not None:
            v = v - (L_pinv @ np.asarray(error_time_derivative, dtype=float)[..., None])[..., 0]
        bad_twist = ~lost & ~np.isfinite(np.sum(v * v, axis=-1))
    status = np.full(lost.shape, int(ServoStatus.OK))
    if condition_number is not None:
        status[~(np.asarray(condition_number) <= max_condition_number)] = ServoStatus.SINGULAR
    status[np.sqrt(squared_norm) < convergence_threshold] = ServoStatus.CONVERGED
    status[bad_twist] = ServoStatus.SINGULAR
    status[lost] = ServoStatus.FEATURES_LOST
    v[lost | bad_twist] = 0.0
    return ServoCommand(v, np.where(lost[..., None], finite_e, e), status)
