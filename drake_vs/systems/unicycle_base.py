"""The non-holonomic wheeled base of 34.10 with a pan camera on a mast (layer 3)."""

import math

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_finite, check_positive, check_shape
from drake_vs.control.unicycle import check_drive, unicycle_step
from drake_vs.systems._ports import rigid_transform_value

__all__ = ["UnicycleBase"]

# R_PC of a camera looking along x_P of the pan frame P (z_P up; Drake's camera
# convention: z_C forward, x_C right, y_C down): columns x_C = −y_P, y_C = −z_P,
# z_C = x_P.
_R_PC = RotationMatrix(np.array([[0.0, 0.0, 1.0],
                                 [-1.0, 0.0, 0.0],
                                 [0.0, -1.0, 0.0]]))


class UnicycleBase(LeafSystem):
    """A kinematic differential-drive base (a unicycle) carrying a camera on a
    pan joint.

    .. pydrake_system::

        name: UnicycleBase
        input_ports:
        - command
        output_ports:
        - X_WB
        - X_WC
        - state
        - applied_command

    The discrete state is (x, y, θ, q_pan): the pose of the base frame B (at the
    wheel axle's midpoint, x_B forward, z_B up, in the world's z = 0 plane) and the
    pan angle. ``command`` is (v [m/s], ω [rad/s]) or, with ``pan_joint`` (the
    default), (v, ω, q̇_pan [rad/s]). It is held over each period and the state
    moves by the exact solution of ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω
    (``drake_vs.control.unicycle.unicycle_step``) and q_pan ← q_pan + q̇_pan ·
    period. The outputs depend on the state only (no direct feedthrough), so a
    controller may read them and drive ``command`` in the same loop.

    ``X_WB`` is the base pose (a RigidTransform, abstract). ``X_WC`` is the camera
    C: on the vertical pan axis ``pan_offset`` = d ahead of B along x_B, at
    ``mast_height`` = h, looking horizontally along the pan direction φ = θ + q_pan
    with Drake's camera convention (z_C forward, x_C right, y_C down):
    p_WC = (x + d cos θ, y + d sin θ, h). ``state`` is (x, y, θ, q_pan) and
    ``applied_command`` the (v, ω, q̇_pan) actually applied (zeros where ``pan_joint``
    is false).

    The wheels limit the speeds: wheel k turns at (v ± ω b/2) / r (b the axle
    width, r the wheel radius); where the faster exceeds ``max_wheel_speed``,
    (v, ω) are scaled down by one factor (the path's curvature v/ω is kept), and
    q̇_pan is clipped to ``max_pan_rate``. A command with a non-finite entry
    applies zero.

    This is a kinematic unicycle, not a MultibodyPlant: the non-holonomic rolling
    constraint (no sideways slip) is what 34.10 is about, and here it holds
    exactly and cheaply by construction; wheel dynamics, contact and friction
    would add stiffness and slip without changing the visual-servoing question.

    Args:
        period [s]: the update period (> 0).
        wheel_radius [m]: r > 0.
        axle_width [m]: b > 0, the distance between the two wheels.
        pan_offset [m]: d, the pan axis' offset along x_B (any finite value; the
            redundancy law needs d ≠ 0).
        mast_height [m]: h > 0, the camera's height above the floor.
        initial_state: (4,) (x, y, θ, q_pan) at t = 0.
        max_wheel_speed [rad/s]: > 0, or inf (the default) for no limit.
        max_pan_rate [rad/s]: > 0, or inf.
        pan_joint: whether ``command`` has the pan rate (size 3) or not (size 2).
    """

    def __init__(self, *, period, wheel_radius=0.1, axle_width=0.4, pan_offset=0.2,
                 mast_height=0.6, initial_state=(0.0, 0.0, 0.0, 0.0),
                 max_wheel_speed=np.inf, max_pan_rate=np.inf, pan_joint=True):
        super().__init__()
        name = "UnicycleBase"
        self._period = check_positive(f"{name} period", period)
        self._r, self._b, self._max_wheel_speed, self._max_pan_rate = check_drive(
            name, wheel_radius=wheel_radius, axle_width=axle_width,
            max_wheel_speed=max_wheel_speed, max_pan_rate=max_pan_rate)
        self._d = check_finite(f"{name} pan_offset", pan_offset)
        self._h = check_positive(f"{name} mast_height", mast_height)
        if not isinstance(pan_joint, bool):
            raise ValueError(f"{name} pan_joint: must be True or False, got "
                             f"{pan_joint!r}")
        self._pan_joint = pan_joint
        initial = check_shape(f"{name} initial_state", initial_state, (4,))
        self._state_index = self.DeclareDiscreteState(BasicVector(initial))
        self._command_port = self.DeclareVectorInputPort("command",
                                                         3 if pan_joint else 2)
        self.DeclareAbstractOutputPort(
            "X_WB", rigid_transform_value,
            lambda context, output: output.set_value(
                self.CalcBasePose(self._state(context))),
            prerequisites_of_calc={self.xd_ticket()})
        self.DeclareAbstractOutputPort(
            "X_WC", rigid_transform_value,
            lambda context, output: output.set_value(
                self.CalcCameraPose(self._state(context))),
            prerequisites_of_calc={self.xd_ticket()})
        self.DeclareStateOutputPort("state", self._state_index)
        self.DeclareVectorOutputPort(
            "applied_command", 3,
            lambda context, output: output.SetFromVector(
                self.LimitCommand(self._command_port.Eval(context))),
            prerequisites_of_calc={self._command_port.ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)

    # ----------------------------------------------------------------- the model

    @property
    def pan_offset(self):
        return self._d

    @property
    def mast_height(self):
        return self._h

    @property
    def wheel_radius(self):
        return self._r

    @property
    def axle_width(self):
        return self._b

    def LimitCommand(self, command):
        """(3,) the (v, ω, q̇_pan) applied for ``command`` (2 or 3 numbers): scaled
        into the wheel-speed limit, the pan rate clipped (class docstring)."""
        u = np.zeros(3)
        command = np.asarray(command, dtype=float)
        u[:command.size] = command[:3]
        if not self._pan_joint:
            u[2] = 0.0
        if not np.all(np.isfinite(u)):
            return np.zeros(3)
        wheel = (abs(u[0]) + abs(u[1]) * self._b / 2.0) / self._r  # The faster one.
        if wheel > self._max_wheel_speed:
            u[:2] *= self._max_wheel_speed / wheel
        u[2] = np.clip(u[2], -self._max_pan_rate, self._max_pan_rate)
        return u

    def WheelSpeeds(self, v, omega):
        """(right, left) wheel angular speeds [rad/s] for (v, ω)."""
        return ((v + omega * self._b / 2.0) / self._r,
                (v - omega * self._b / 2.0) / self._r)

    def CalcBasePose(self, state):
        """X_WB for the state (x, y, θ, q_pan)."""
        x, y, theta = state[0], state[1], state[2]
        return RigidTransform(RotationMatrix.MakeZRotation(theta), [x, y, 0.0])

    def CalcCameraPose(self, state):
        """X_WC for the state (x, y, θ, q_pan) (class docstring)."""
        x, y, theta, pan = state
        phi = theta + pan
        p_WC = [x + self._d * math.cos(theta), y + self._d * math.sin(theta), self._h]
        return RigidTransform(RotationMatrix.MakeZRotation(phi).multiply(_R_PC), p_WC)

    def get_command_input_port(self):
        return self._command_port

    # -------------------------------------------------------------- the callbacks

    def _state(self, context):
        return context.get_discrete_state(self._state_index).value()

    def _Update(self, context, discrete_state):
        x, y, theta, pan = self._state(context)
        v, omega, pan_rate = self.LimitCommand(self._command_port.Eval(context))
        x, y, theta = unicycle_step(x, y, theta, v, omega, self._period)
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(
            [x, y, theta, pan + pan_rate * self._period])
