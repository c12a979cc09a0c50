"""The motion a robot realised over the last period, from what is measured at the
samples: the camera's pose (its twist) or the joints' positions (their
velocities). What an L̂ learned from motion (34.2.9) pairs with Δs."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_integer, check_positive
from drake_vs.spatial import inverse_pose, se3_log

__all__ = ["RealizedJointVelocity", "RealizedTwist"]


class _Realized(LeafSystem):
    """The state holds the last sample (and whether there is one); the output
    compares the input now with it."""

    def __init__(self, period, size):
        super().__init__()
        self._period = check_positive("period", period)
        self._last_index = self.DeclareDiscreteState(size)
        self._has_last_index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)

    def _last(self, context):
        if context.get_discrete_state(self._has_last_index).GetAtIndex(0) == 0.0:
            return None
        return context.get_discrete_state(self._last_index).value()

    def _Update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._last_index).SetFromVector(
            self._sample(context))
        discrete_state.get_mutable_vector(self._has_last_index).SetAtIndex(0, 1.0)


class RealizedTwist(_Realized):
    """The camera twist realised over the last period, from its pose at the samples.

    .. pydrake_system::

        name: RealizedTwist
        input_ports:
        - X_WC
        output_ports:
        - applied_twist

    ``applied_twist`` at t is v_c = log(X_WC(t_k)⁻¹ X_WC(t)) / period (``se3_log``,
    (v, ω) in the camera frame at t_k), t_k the last sample before t: evaluated at
    a sample, before its update, the constant twist that moved the camera over the
    period that ends there, whatever moved it (a dynamic arm lags its command).
    Zero before the first sample.
    """

    def __init__(self, *, period):
        super().__init__(period, 12)
        self._pose_port = self.DeclareAbstractInputPort(
            "X_WC", AbstractValue.Make(RigidTransform()))
        self.DeclareVectorOutputPort("applied_twist", 6, self._Calc)

    def _sample(self, context):
        return self._pose_port.Eval(context).GetAsMatrix34().ravel()

    def _Calc(self, context, output):
        last = self._last(context)
        if last is None:
            output.SetFromVector(np.zeros(6))
            return
        X_last = np.vstack([last.reshape(3, 4), [0.0, 0.0, 0.0, 1.0]])
        X_now = self._pose_port.Eval(context).GetAsMatrix4()
        output.SetFromVector(se3_log(inverse_pose(X_last) @ X_now) / self._period)


class RealizedJointVelocity(_Realized):
    """The joint velocities realised over the last period, from the positions.

    .. pydrake_system::

        name: RealizedJointVelocity
        input_ports:
        - position
        output_ports:
        - applied_velocity

    ``applied_velocity`` at t is (q(t) − q(t_k)) / period, t_k the last sample
    before t (zero before the first): for the joint-space Ĵ_s of ṡ = J_s q̇ (the
    end of 34.9), which needs no arm model.
    """

    def __init__(self, *, period, num_positions):
        n = check_integer("num_positions", num_positions, minimum=1)
        super().__init__(period, n)
        self._q_port = self.DeclareVectorInputPort("position", BasicVector(n))
        self.DeclareVectorOutputPort("applied_velocity", n, self._Calc)

    def _sample(self, context):
        return self._q_port.Eval(context)

    def _Calc(self, context, output):
        last = self._last(context)
        output.SetFromVector(np.zeros(output.size()) if last is None
                             else (self._q_port.Eval(context) - last) / self._period)
