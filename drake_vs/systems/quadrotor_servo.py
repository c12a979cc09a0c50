"""The quadrotor's outer-loop adapters (34.10): its IMU, the de-rotated image
points of a level virtual camera, and the law's camera twist turned into the
inner loop's velocity reference."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_vs.checks import check_integer, check_non_negative, check_positive, check_shape
from drake_vs.features.derotation import (
    derotate_points,
    level_camera_rotation,
    velocity_reference_from_twist,
)

__all__ = ["DerotatedPoints", "ImuAttitude", "VelocityReferenceFromTwist"]


class ImuAttitude(LeafSystem):
    """The attitude an IMU reports: the body's (roll, pitch, yaw) from the plant
    state, plus a constant ``bias`` and Gaussian noise of σ = ``noise_std``
    [rad] (one draw per ``period``, seeded), and the body's true tilt.

    .. pydrake_system::

        name: ImuAttitude
        input_ports:
        - state
        output_ports:
        - attitude
        - tilt_deg

    ``state`` is the vehicle's state with (roll, pitch, yaw) first (an
    RpyFloatingJoint's). ``tilt_deg`` is the true angle between the body's z
    axis and the vertical [deg], for the trace.
    """

    def __init__(self, *, num_states, period, bias=(0.0, 0.0, 0.0), noise_std=0.0, seed=0):
        super().__init__()
        self._bias = check_shape("bias", bias, (3,))
        self._noise_std = check_non_negative("noise_std", noise_std)
        self._rng = np.random.default_rng(check_integer("seed", seed, minimum=0))
        self._state_port = self.DeclareVectorInputPort(
            "state", check_integer("num_states", num_states, minimum=3))
        self._noise_index = self.DeclareDiscreteState(3)
        self.DeclarePeriodicDiscreteUpdateEvent(check_positive("period", period), 0.0,
                                                self._Draw)
        self.DeclareVectorOutputPort("attitude", 3, self._CalcAttitude)
        self.DeclareVectorOutputPort("tilt_deg", 1, self._CalcTilt)

    def _Draw(self, context, discrete_state):
        if self._noise_std > 0.0:
            discrete_state.get_mutable_vector(self._noise_index).SetFromVector(
                self._rng.normal(0.0, self._noise_std, 3))

    def _CalcAttitude(self, context, output):
        rpy = self._state_port.Eval(context)[:3]
        output.SetFromVector(rpy + self._bias
                             + context.get_discrete_state(self._noise_index).value())

    def _CalcTilt(self, context, output):
        roll, pitch = self._state_port.Eval(context)[:2]
        output.SetAtIndex(0, np.degrees(np.arccos(np.clip(
            np.cos(roll) * np.cos(pitch), -1.0, 1.0))))


class DerotatedPoints(LeafSystem):
    """The measured image points as a level virtual camera sees them (34.10):
    rotated by the IMU's roll and pitch (``level_camera_rotation``).

    .. pydrake_system::

        name: DerotatedPoints
        input_ports:
        - features
        - depths
        - attitude
        output_ports:
        - features
        - depths

    A point not measured (a depth ≤ 0 or not finite) stays not finite.

    Args:
        num_points: n.
        R_BC: (3, 3) the camera's orientation on the body.
    """

    def __init__(self, *, num_points, R_BC):
        super().__init__()
        n = check_integer("num_points", num_points, minimum=1)
        self._R_BC = check_shape("R_BC", R_BC, (3, 3))
        self._s_port = self.DeclareVectorInputPort("features", 2 * n)
        self._Z_port = self.DeclareVectorInputPort("depths", n)
        self._attitude_port = self.DeclareVectorInputPort("attitude", 3)
        # Two outputs of one cheap computation (n points): each computes it.
        self.DeclareVectorOutputPort("features", 2 * n, lambda c, o: o.SetFromVector(
            self._Derotate(c)[0]))
        self.DeclareVectorOutputPort("depths", n, lambda c, o: o.SetFromVector(
            self._Derotate(c)[1]))

    def _Derotate(self, context):
        roll, pitch, _ = self._attitude_port.Eval(context)
        Z = self._Z_port.Eval(context)
        return derotate_points(self._s_port.Eval(context), np.where(Z > 0.0, Z, np.nan),
                               level_camera_rotation(roll, pitch, self._R_BC))


class VelocityReferenceFromTwist(LeafSystem):
    """The inner loop's reference (v_x, v_y, v_z, yaw rate), in the world, from
    the law's camera twist (v, ω) and the IMU's attitude.

    .. pydrake_system::

        name: VelocityReferenceFromTwist
        input_ports:
        - camera_twist
        - attitude
        output_ports:
        - velocity_reference

    ``derotated=True``: the twist is the level virtual camera's, R_WV = R_z(ψ)
    R_BC; else the real camera's, R_WC = R_WB R_BC (the naive loop). v_W = R v,
    the yaw rate the world z component of R ω (the law commands only ω about
    the optical axis); the vehicle's own velocity is the camera's (the mount's
    offset from the centre of mass, centimetres, is neglected). A twist that is
    not finite gives the zero reference: hover where it is.
    """

    def __init__(self, *, R_BC, derotated):
        super().__init__()
        self._R_BC = check_shape("R_BC", R_BC, (3, 3))
        self._derotated = bool(derotated)
        self._twist_port = self.DeclareVectorInputPort("camera_twist", 6)
        self._attitude_port = self.DeclareVectorInputPort("attitude", 3)
        self.DeclareVectorOutputPort("velocity_reference", BasicVector(4), self._Calc)

    def _Calc(self, context, output):
        output.SetFromVector(velocity_reference_from_twist(
            self._twist_port.Eval(context), self._attitude_port.Eval(context),
            self._R_BC, self._derotated))
