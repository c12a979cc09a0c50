"""The tracking law's ∂ê/∂t (34.31), sampled with the controller."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_choice, check_integer, check_non_negative, check_positive
from drake_vs.control.tracking import (
    ConstantVelocityKalman,
    finite_difference_error_rate,
    integral_error_rate,
    known_error_rate,
)
from drake_vs.systems._ports import rigid_transform_value

__all__ = ["TRACKING_MODES", "TargetMotionEstimator"]

TRACKING_MODES = ("integral", "finite_difference", "kalman", "known")


class TargetMotionEstimator(LeafSystem):
    """Estimates ∂e/∂t, the error's rate that a moving target causes (34.30), for
    VisualServoController's ``error_time_derivative``.

    .. pydrake_system::

        name: TargetMotionEstimator
        input_ports:
        - error
        - interaction_matrix
        - applied_twist
        - visibility (optional)
        - X_CO (mode "known")
        - V_WO (mode "known")
        output_ports:
        - error_time_derivative
        - error_rate_norm

    ``mode`` (``drake_vs.control.tracking``): "integral" µ Σⱼ e(j); "finite_difference"
    (e(t_k) − e(t_{k−1}))/Δt − L̂ v̂_c; "kalman" that measurement filtered
    (ConstantVelocityKalman); "known" −L̂ ᶜV_O V_O from the target's true pose
    ``X_CO`` and body twist ``V_WO`` (v, ω in O).

    Inputs: ``error`` e = s − s* (k), ``interaction_matrix`` L̂ (k×6 row-major),
    ``applied_twist`` v̂_c (6): evaluated at t_k, the twist the robot realised
    over [t_{k−1}, t_k] (RealizedTwist). The output at t_k is computed from the
    inputs at t_k and the state of the samples before (direct feedthrough), so
    the controller sampling at t_k uses the estimate from its own measurement,
    not the last period's; the state (Σ e, the last e, the filter's (ê, b̂)) is
    updated at t_k after. A sample with a 0 in ``visibility`` or a non-finite
    error is not measured: the sum is not added to, the difference restarts, the
    filter only predicts. ``error_rate_norm`` is ‖∂ê/∂t‖ (for the trace); any
    non-finite estimate is output as zero.

    Args:
        mode: one of TRACKING_MODES.
        num_features: k.
        period: the controller's period Δt [s] (> 0).
        num_visibility_flags: the size of ``visibility`` (0: no port).
        integral_gain: µ ≥ 0 (mode "integral").
        kalman: a ConstantVelocityKalman of the same period (mode "kalman").
    """

    def __init__(self, *, mode, num_features, period, num_visibility_flags=0,
                 integral_gain=0.0, kalman=None):
        super().__init__()
        self._mode = check_choice("mode", mode, TRACKING_MODES)
        k = self._k = check_integer("num_features", num_features, minimum=1)
        self._period = check_positive("period", period)
        self._integral_gain = check_non_negative("integral_gain", integral_gain)
        if self._mode == "kalman":
            if not isinstance(kalman, ConstantVelocityKalman):
                raise ValueError(f"kalman: mode 'kalman' needs a ConstantVelocityKalman, "
                                 f"got {kalman!r}")
            if not np.isclose(kalman.period, self._period):
                raise ValueError(f"kalman: its period {kalman.period:g} s is not the "
                                 f"estimator's {self._period:g} s")
            self._kalman, self._kalman_gain = kalman, kalman.gain
        self._error_port = self.DeclareVectorInputPort("error", k)
        self._L_port = self.DeclareVectorInputPort("interaction_matrix", 6 * k)
        self._twist_port = self.DeclareVectorInputPort("applied_twist", 6)
        self._visibility_port = (
            self.DeclareVectorInputPort("visibility", num_visibility_flags)
            if num_visibility_flags > 0 else None)
        if self._mode == "known":
            self._X_CO_port = self.DeclareAbstractInputPort("X_CO", rigid_transform_value())
            self._V_WO_port = self.DeclareVectorInputPort("V_WO", 6)
        # The mode's memory, and whether it holds a sample yet.
        size = {"integral": k, "finite_difference": k, "kalman": 2 * k, "known": 1}
        self._memory_index = self.DeclareDiscreteState(size[self._mode])
        self._has_memory_index = self.DeclareDiscreteState(BasicVector([0.0]))
        self._rate_port = self.DeclareVectorOutputPort(
            "error_time_derivative", k, self._CalcRate)
        self.DeclareVectorOutputPort(
            "error_rate_norm", 1,
            lambda context, output: output.SetAtIndex(
                0, np.linalg.norm(self._rate_port.Eval(context))))
        if self._mode != "known":
            self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)

    def _measured_error(self, context):
        """e at this sample, or None where it was not measured."""
        e = self._error_port.Eval(context)
        if not np.all(np.isfinite(e)):
            return None
        if self._visibility_port is not None and self._visibility_port.HasValue(context):
            if not np.min(self._visibility_port.Eval(context)) >= 0.5:
                return None
        return e

    def _camera_rate(self, context):
        """L̂ v̂_c (k): the error's rate that the camera's realised twist caused."""
        L = self._L_port.Eval(context).reshape(self._k, 6)
        return L @ self._twist_port.Eval(context)

    def _Step(self, context):
        """(∂ê/∂t at this sample, the memory after it, whether it holds a sample)."""
        memory = context.get_discrete_state(self._memory_index).value()
        has_memory = context.get_discrete_state(self._has_memory_index).GetAtIndex(0) > 0
        e = self._measured_error(context)
        zero = np.zeros(self._k)
        if self._mode == "integral":
            total = memory if e is None else memory + e
            return integral_error_rate(self._integral_gain, total), total, True
        if self._mode == "finite_difference":
            if e is None:
                return zero, memory, False
            if not has_memory:
                return zero, e, True
            rate = finite_difference_error_rate(e, memory, self._L_port.Eval(context).reshape(
                self._k, 6), self._twist_port.Eval(context), self._period)
            return rate, e, True
        if self._mode == "kalman":
            if not has_memory:
                if e is None:
                    return zero, memory, False
                return zero, np.concatenate([e, zero]), True
            state = self._kalman.step(memory.reshape(2, self._k), e,
                                      self._camera_rate(context), self._kalman_gain)
            return state[1], state.ravel(), True
        L = self._L_port.Eval(context).reshape(self._k, 6)
        X_CO = self._X_CO_port.Eval(context).GetAsMatrix4()
        return known_error_rate(L, X_CO, self._V_WO_port.Eval(context)), memory, False

    def _CalcRate(self, context, output):
        rate = self._Step(context)[0]
        output.SetFromVector(rate if np.all(np.isfinite(rate)) else np.zeros(self._k))

    def _Update(self, context, discrete_state):
        _, memory, has_memory = self._Step(context)
        if np.all(np.isfinite(memory)):
            discrete_state.get_mutable_vector(self._memory_index).SetFromVector(memory)
            discrete_state.get_mutable_vector(self._has_memory_index).SetAtIndex(
                0, float(has_memory))
