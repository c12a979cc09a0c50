"""The visual servo controller v_c = −λ L̂⁺ (s − s*) (34.5), with the optional
feed-forward −L̂⁺ ∂ê/∂t (34.31), sampled periodically."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_integer, check_non_negative, check_positive
from drake_vs.control.law import (
    DEFAULT_RCOND, AdaptiveGain, adaptive_gain_value, check_gain)
from drake_vs.control.servo import servo_step
from drake_vs.control.status import ServoStatus


class VisualServoController(LeafSystem):
    """Samples the features every period and holds the camera twist it computes.

    .. pydrake_system::

        name: VisualServoController
        input_ports:
        - features
        - desired_features
        - interaction_matrix_pinv
        - visibility (optional)
        - condition_number (optional)
        - error_time_derivative (optional)
        output_ports:
        - camera_twist
        - error
        - status
        - gain

    At t = k · period it reads s, s*, L̂⁺ (6×k, row-major) and computes
    e = s − s* and v_c = −λ L̂⁺ e, held until the next sample; when
    ``error_time_derivative`` (∂ê/∂t, k) is connected it adds −L̂⁺ ∂ê/∂t: −ṡ*
    for a planned trajectory s*(t) (34.5.3), the target's motion when tracking
    (34.8). Its outputs are its
    state, so a loop through the controller has no algebraic loop, and upstream
    systems (a renderer) are evaluated once per period. ``camera_twist`` is
    (v, ω) in the camera frame; ``status`` holds a ServoStatus code: the twist is
    zero when ``visibility`` has a 0 or a feature is not finite (FEATURES_LOST) or
    when it would not be finite (SINGULAR); SINGULAR also flags a
    ``condition_number`` above ``max_condition_number`` (L̂ lost rank; the
    pseudo-inverse command is kept); CONVERGED when ‖e‖ < ``convergence_threshold``.
    ``gain`` holds the λ of the last sample, the constant λ or an AdaptiveGain's
    λ(‖e‖∞), so that a trace can record it; with features lost it is λ of the
    ``error`` output (whose entries that are not finite are 0). The gain is
    numeric parameter 0 of the context: [λ] for a constant gain, [λ0, λ∞, λ'0]
    for an AdaptiveGain (``set_gain``).

    Args:
        num_features: k, the size of s.
        gain: λ > 0, or an AdaptiveGain λ(‖e‖∞) (ViSP's vpAdaptiveGain).
        period: sampling period in seconds (> 0).
        num_visibility_flags: size of the ``visibility`` port (0 for none).
        convergence_threshold: ‖e‖ below which the status is CONVERGED.
        convergence_start_time: no CONVERGED before this time [s] (a planned
            s*(t) starts at s(0), so e = 0 there without being done).
        max_condition_number: cond(L̂) above which L̂ counts as singular.
    """

    def __init__(self, *, num_features, gain, period, num_visibility_flags=0,
                 convergence_threshold=0.0, max_condition_number=1.0 / DEFAULT_RCOND,
                 convergence_start_time=0.0):
        super().__init__()
        k = check_integer("num_features", num_features, minimum=1)
        gain = check_gain("gain", gain)
        self._adaptive = isinstance(gain, AdaptiveGain)
        self._period = check_positive("VisualServoController period", period)
        self._k = k
        self._convergence_threshold = check_non_negative("convergence_threshold",
                                                         convergence_threshold)
        self._convergence_start_time = check_non_negative("convergence_start_time",
                                                          convergence_start_time)
        self._max_condition_number = float(max_condition_number)
        self._gain_index = self.DeclareNumericParameter(
            BasicVector(self._GainParameter(gain)))
        self._s_port = self.DeclareVectorInputPort("features", k)
        self._s_star_port = self.DeclareVectorInputPort("desired_features", k)
        self._L_pinv_port = self.DeclareVectorInputPort("interaction_matrix_pinv", 6 * k)
        self._visibility_port = (
            self.DeclareVectorInputPort("visibility", num_visibility_flags)
            if num_visibility_flags > 0 else None)
        self._cond_port = self.DeclareVectorInputPort("condition_number", 1)
        self._de_dt_port = self.DeclareVectorInputPort("error_time_derivative", k)
        self._twist_index = self.DeclareDiscreteState(6)
        self._error_index = self.DeclareDiscreteState(k)
        self._status_index = self.DeclareDiscreteState(
            BasicVector([float(ServoStatus.OK)]))
        self.DeclareStateOutputPort("camera_twist", self._twist_index)
        self.DeclareStateOutputPort("error", self._error_index)
        self._gain_state_index = self.DeclareDiscreteState(  # λ(e = 0) before a sample
            BasicVector([self._GainParameter(gain)[0]]))
        self.DeclareStateOutputPort("status", self._status_index)
        self.DeclareStateOutputPort("gain", self._gain_state_index)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)

    def set_gain(self, context, gain):
        """Sets the gain in ``context``: a number λ, or an AdaptiveGain if this
        controller was built with an adaptive one (the parameter's size is fixed
        at construction; an AdaptiveGain with λ0 = λ∞ is a number)."""
        context.get_mutable_numeric_parameter(self._gain_index).SetFromVector(
            self._GainParameter(check_gain("gain", gain)))

    def _GainParameter(self, gain):
        """The numeric parameter's value for ``gain`` (checked)."""
        if self._adaptive:
            if not isinstance(gain, AdaptiveGain):
                gain = AdaptiveGain.FromConstant(gain)
            return [gain.gain_at_zero, gain.gain_at_infinity, gain.slope_at_zero]
        if isinstance(gain, AdaptiveGain):
            if not gain.is_constant:
                raise ValueError("gain: this controller was built with a constant λ; "
                                 "build it with an AdaptiveGain to set one")
            return [gain.gain_at_zero]
        return [gain]

    def _Gain(self, context, e):
        """λ for the error e (not read for a constant gain), from the context's
        parameter."""
        parameter = context.get_numeric_parameter(self._gain_index)
        if not self._adaptive:
            return parameter.GetAtIndex(0)
        return adaptive_gain_value(float(np.max(np.abs(e))), *parameter.get_value())

    def _Update(self, context, discrete_state):
        visible = (self._visibility_port.Eval(context)
                   if self._visibility_port is not None
                   and self._visibility_port.HasValue(context) else None)
        cond = (self._cond_port.Eval(context)[0]
                if self._cond_port.HasValue(context) else None)
        s, s_star = self._s_port.Eval(context), self._s_star_port.Eval(context)
        gain = self._Gain(context, s - s_star if self._adaptive else None)
        command = servo_step(
            s, s_star, self._L_pinv_port.Eval(context).reshape(6, self._k), gain,
            visible=visible, condition_number=cond,
            convergence_threshold=(self._convergence_threshold
                                   if context.get_time() >= self._convergence_start_time
                                   else 0.0),
            max_condition_number=self._max_condition_number,
            error_time_derivative=(self._de_dt_port.Eval(context)
                                   if self._de_dt_port.HasValue(context) else None))
        discrete_state.set_value(self._twist_index, command.camera_twist)
        discrete_state.set_value(self._error_index, command.error)
        discrete_state.set_value(self._status_index, [float(command.status)])
        if self._adaptive and command.status == ServoStatus.FEATURES_LOST:
            gain = self._Gain(context, command.error)  # s − s* may hold a NaN.
        discrete_state.set_value(self._gain_state_index, [gain])
