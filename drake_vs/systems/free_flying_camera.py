"""The chapter's kinematic free-flying camera."""

import math

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_positive
from drake_vs.control.law import saturate_twist
from drake_vs.spatial import se3_exp
from drake_vs.systems._ports import rigid_transform_value

# The state: [R_WC | p_WC] as a row-major 3×4 matrix (12), then the time of the
# last update (1).
_POSE_SIZE = 12


class FreeFlyingCamera(LeafSystem):
    """A camera frame that moves with the twist it is commanded, exactly.

    .. pydrake_system::

        name: FreeFlyingCamera
        input_ports:
        - camera_twist
        output_ports:
        - X_WC
        - applied_camera_twist
        - command_scale

    ``camera_twist`` is v_c = (v, ω) in the camera frame C (linear first). It is held
    over each period, as a zero-order hold does, and the camera moves by the exact
    SE(3) exponential: X_WC(t) = X_WC(t_k) · exp((t − t_k) v̂_c) for t in
    [t_k, t_k + period). The discrete state is X_WC(t_k), updated at every period;
    ``X_WC`` is the pose at the context's time, so a controller sampling at t_k sees
    the pose after k full periods, as ViSP's simulator does.

    ``applied_camera_twist`` is the twist actually applied: zero for a command with
    a non-finite entry (or one so large, beyond 1e154, that its norm overflows),
    otherwise the command scaled uniformly (direction kept) to the optional speed
    limits. ``command_scale`` is that factor: 1 for a twist applied as commanded,
    in (0, 1) for a saturated one, 0 for one rejected. ``X_WC`` depends directly
    on ``camera_twist``;
    connect it to a controller whose output is its state (VisualServoController).

    Args:
        period: control period in seconds (> 0).
        X_WC_initial: initial camera pose.
        max_linear_speed, max_angular_speed: optional limits (m/s, rad/s).
    """

    def __init__(self, *, period, X_WC_initial=RigidTransform(),
                 max_linear_speed=np.inf, max_angular_speed=np.inf):
        super().__init__()
        self._period = check_positive("FreeFlyingCamera period", period)
        self._max_linear_speed = check_positive(
            "FreeFlyingCamera max_linear_speed", max_linear_speed, allow_inf=True)
        self._max_angular_speed = check_positive(
            "FreeFlyingCamera max_angular_speed", max_angular_speed, allow_inf=True)
        self._unlimited = (math.isinf(self._max_linear_speed)
                           and math.isinf(self._max_angular_speed))
        initial = np.append(X_WC_initial.GetAsMatrix34().ravel(), 0.0)
        self._state_index = self.DeclareDiscreteState(BasicVector(initial))
        self._twist_port = self.DeclareVectorInputPort("camera_twist", 6)
        self._applied_port = self.DeclareVectorOutputPort(
            "applied_camera_twist", 6, self._CalcAppliedTwist,
            prerequisites_of_calc={self._twist_port.ticket()})
        self.DeclareVectorOutputPort(
            "command_scale", 1, self._CalcCommandScale,
            prerequisites_of_calc={self._twist_port.ticket()})
        self._pose_port = self.DeclareAbstractOutputPort(
            "X_WC", rigid_transform_value, self._CalcPose,
            prerequisites_of_calc={
                self.time_ticket(), self.xd_ticket(), self._twist_port.ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)

    def _applied(self, context):
        """(the twist applied, the factor it is of the command)."""
        v_c = self._twist_port.Eval(context)
        # In Python floats, which overflow to inf without a warning (an overflow
        # is what this test is for).
        a, b, c, d, e, f = v_c.tolist()
        if not math.isfinite(a * a + b * b + c * c + d * d + e * e + f * f):
            return np.zeros(6), 0.0  # A NaN or inf entry (or an overflow).
        if self._unlimited:
            return v_c, 1.0
        v, scale = saturate_twist(v_c, self._max_linear_speed, self._max_angular_speed)
        return v, float(scale)

    def _applied_twist(self, context):
        return self._applied(context)[0]

    def _CalcAppliedTwist(self, context, output):
        output.SetFromVector(self._applied_twist(context))

    def _CalcCommandScale(self, context, output):
        output.SetAtIndex(0, self._applied(context)[1])

    def _CalcPose(self, context, output):
        x = context.get_discrete_state(self._state_index).value()
        X_WCk = x[:_POSE_SIZE].reshape(3, 4)
        elapsed = context.get_time() - x[_POSE_SIZE]
        if elapsed != 0.0:
            X_WCk = X_WCk @ se3_exp(self._applied_twist(context), elapsed)
        output.set_value(RigidTransform.MakeUnchecked(X_WCk))

    def _Update(self, context, discrete_state):
        # The pose now is the one the controller sampled (the port is cached).
        state = discrete_state.get_mutable_value(self._state_index)
        state[:_POSE_SIZE] = self._pose_port.Eval(context).GetAsMatrix34().ravel()
        state[_POSE_SIZE] = context.get_time()

    def get_camera_twist_input_port(self):
        return self._twist_port

    def get_pose_output_port(self):
        return self._pose_port
