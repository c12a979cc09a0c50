"""The wheeled base's visual-servo laws of 34.10 as a sampled system (layer 3),
a shell over ``drake_vs.control.wheeled_base`` (which says what the laws read:
the PnP estimate X_CO, the target's known X_WO, the pan encoder): the polar law
(PBVS of the base pose) and the redundancy law (the camera's planar pose, with
the pan joint)."""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_choice, check_finite, check_positive
from drake_vs.control.status import ServoStatus
from drake_vs.control.unicycle import check_drive, check_polar_gains
from drake_vs.control.wheeled_base import (
    WHEELED_BASE_LAWS,
    base_polar_coordinates,
    planar_camera_pose,
    wheeled_base_command,
)

__all__ = ["CommandScale", "WheeledBaseServoLaw"]

class WheeledBaseServoLaw(LeafSystem):
    """The sampled law of the wheeled base on the PnP estimate of X_CO.

    .. pydrake_system::

        name: WheeledBaseServoLaw
        input_ports:
        - X_CO
        - valid
        - base_state
        output_ports:
        - command
        - camera_twist
        - error
        - status
        - polar
        - sampled_base_state

    ``X_CO`` (a RigidTransform) is the estimate, ``valid`` the estimator's flag
    (< 0.5: lost), ``base_state`` the UnicycleBase's (x, y, θ, q_pan), of which
    only q_pan (the encoder) is read (and echoed). Every ``period`` (offset 0) it samples them
    and holds, as its state (no direct feedthrough): ``command`` (v, ω, q̇_pan)
    (``wheeled_base_command``), ``camera_twist`` (6: the camera twist in C the
    command gives), ``error`` (the camera's planar pose error (e_x [m], e_y [m],
    e_φ [rad])), ``polar`` ((ρ, α, β) of the polar law, zeros for the redundancy
    law; the polar law's gaze reads the bearing atan2(x, z) of ᶜt_o),
    ``sampled_base_state`` (the ``base_state`` it sampled, whatever the
    estimate: read after the sample it is the base at the sample time, where
    the base's own output has already moved on) and ``status`` (a ServoStatus:
    CONVERGED when ‖(e_x, e_y)‖ < ``stop_position`` and |e_φ| <
    ``stop_heading``; FEATURES_LOST, with every other output zero, when not
    ``valid`` or the estimate is not finite; else OK). The command is scaled
    into the base's limits (Args).

    Args:
        law: "polar" or "redundancy".
        X_WO: the target's known pose in the world.
        X_WCd: the goal camera pose in the world.
        pan_offset: d [m] (≠ 0 for "redundancy").
        period [s]: > 0.
        gain: λ > 0 [1/s] of the redundancy law.
        polar_gains: (k_ρ, k_α, k_β), as ``check_polar_gains`` (strong).
        pan_gain: k_pan ≥ 0 [1/s] of the polar law's gaze (0: the pan held).
        park_radius [m]: ≥ 0; the polar law turns in place once ρ < park_radius,
            until ρ > 3 park_radius (hysteresis; 0: never).
        stop_position [m], stop_heading [rad]: ≥ 0, the convergence thresholds.
        wheel_radius, axle_width [m], max_wheel_speed, max_pan_rate [rad/s]:
            the base's (UnicycleBase) limits. The law scales its whole command
            (v, ω, q̇_pan) by one factor into them, so that the base applies it
            unclipped: the base's own limit would scale (v, ω) but clip q̇_pan
            alone, and the pan would stop cancelling the base's turn.
    """

    def __init__(self, *, law, X_WO, X_WCd, pan_offset, period, gain=1.0,
                 polar_gains=(1.0, 3.0, -1.0), pan_gain=0.0, park_radius=0.0,
                 stop_position=0.01,
                 stop_heading=math.radians(1.0), wheel_radius=0.1, axle_width=0.4,
                 max_wheel_speed=np.inf, max_pan_rate=np.inf):
        super().__init__()
        name = "WheeledBaseServoLaw"
        self._law = check_choice(f"{name} law", law, WHEELED_BASE_LAWS)
        self._X_WO = X_WO
        self._goal = planar_camera_pose(X_WCd)
        self._d = check_finite(f"{name} pan_offset", pan_offset)
        if self._law == "redundancy" and self._d == 0.0:
            raise ValueError(f"{name} pan_offset: the redundancy law needs d ≠ 0 "
                             f"(det J = d), got 0")
        self._period = check_positive(f"{name} period", period)
        self._gain = check_positive(f"{name} gain", gain)
        self._polar_gains = check_polar_gains(*polar_gains)
        self._pan_gain = check_finite(f"{name} pan_gain", pan_gain)
        if self._pan_gain < 0.0:
            raise ValueError(f"{name} pan_gain: must be ≥ 0, got {pan_gain:g}")
        self._stop_position = check_finite(f"{name} stop_position", stop_position)
        self._stop_heading = check_finite(f"{name} stop_heading", stop_heading)
        self._park_radius = check_finite(f"{name} park_radius", park_radius)
        self._r, self._b, self._max_wheel_speed, self._max_pan_rate = check_drive(
            name, wheel_radius=wheel_radius, axle_width=axle_width,
            max_wheel_speed=max_wheel_speed, max_pan_rate=max_pan_rate)
        self._X_CO_port = self.DeclareAbstractInputPort(
            "X_CO", AbstractValue.Make(RigidTransform()))
        self._valid_port = self.DeclareVectorInputPort("valid", 1)
        self._state_port = self.DeclareVectorInputPort("base_state", 4)
        self._indices = {}
        for port, size in (("command", 3), ("camera_twist", 6), ("error", 3),
                           ("status", 1), ("polar", 3), ("sampled_base_state", 4)):
            self._indices[port] = self.DeclareDiscreteState(BasicVector(np.zeros(size)))
            self.DeclareStateOutputPort(port, self._indices[port])
        self._parked_index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)

    def _Update(self, context, discrete_state):
        values = {"command": np.zeros(3), "camera_twist": np.zeros(6),
                  "error": np.zeros(3), "status": [float(ServoStatus.FEATURES_LOST)],
                  "polar": np.zeros(3)}
        T_CO = self._X_CO_port.Eval(context).GetAsMatrix4()
        base_state = self._state_port.Eval(context)
        pan = float(base_state[3])
        if (self._valid_port.Eval(context)[0] >= 0.5 and np.all(np.isfinite(T_CO))
                and math.isfinite(pan)):
            X_WC = self._X_WO.multiply(RigidTransform(T_CO).inverse())
            bearing = math.atan2(T_CO[0, 3], T_CO[2, 3])
            pose = planar_camera_pose(X_WC)
            parked = False
            if self._law == "polar" and self._park_radius > 0.0:
                rho = base_polar_coordinates(pose, self._goal, pan, self._d)[0]
                was = context.get_discrete_state(self._parked_index).value()[0] > 0.5
                parked = rho < (3.0 if was else 1.0) * self._park_radius
            discrete_state.get_mutable_vector(self._parked_index).SetFromVector(
                [float(parked)])
            command, error, polar, twist = wheeled_base_command(
                self._law, pose, self._goal, pan, d=self._d, parked=parked,
                gain=self._gain, polar_gains=self._polar_gains,
                pan_gain=self._pan_gain, bearing=bearing)
            wheel = (abs(command[0]) + abs(command[1]) * self._b / 2.0) / self._r
            scale = min(1.0, self._max_wheel_speed / wheel if wheel > 0.0 else 1.0,
                        self._max_pan_rate / abs(command[2]) if command[2] else 1.0)
            command, twist = scale * command, scale * twist
            converged = (math.hypot(error[0], error[1]) < self._stop_position
                         and abs(error[2]) < self._stop_heading)
            values = {"command": command, "camera_twist": twist, "error": error,
                      "status": [float(ServoStatus.CONVERGED if converged
                                       else ServoStatus.OK)],
                      "polar": polar}
        values["sampled_base_state"] = (base_state if np.all(np.isfinite(base_state))
                                        else np.zeros(4))
        for port, value in values.items():
            discrete_state.get_mutable_vector(self._indices[port]).SetFromVector(value)


class CommandScale(LeafSystem):
    """The fraction of the law's (v, ω) the base applied: ‖applied‖/‖command‖
    (the wheel-speed limit scales both by one factor), 1 for a zero command.

    .. pydrake_system::

        name: CommandScale
        input_ports:
        - command
        - applied_command
        output_ports:
        - command_scale
    """

    def __init__(self):
        super().__init__()
        self._command = self.DeclareVectorInputPort("command", 3)
        self._applied = self.DeclareVectorInputPort("applied_command", 3)
        self.DeclareVectorOutputPort("command_scale", 1, self._Calc)

    def _Calc(self, context, output):
        commanded = np.linalg.norm(self._command.Eval(context)[:2])
        applied = np.linalg.norm(self._applied.Eval(context)[:2])
        output.SetFromVector([applied / commanded if commanded > 0.0 else 1.0])
