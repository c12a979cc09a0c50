"""A moving target: its pose X_WO(t) and twist as functions of time (layer 3).

Every motion here moves the target frame O away from its initial pose
X̄_WO = ``X_WO_initial``: a motion gives X_O₀O(t), the pose of O relative to O₀ (O
at X̄_WO), and the target is at X_WO(t) = X̄_WO · X_O₀O(t). Its twist is the body
twist of O, the chapter's (v, ω) order and convention for the camera's v_c
(``drake_vs.spatial``): linear then angular velocity of O relative to W, both
expressed in O, so that X_WO(t + dt) ≈ X_WO(t) · se3_exp(V, dt). In Drake's
monogram it is V_WO_O with its halves swapped (``reorder_twist``). A constant X̄_WO
changes no body twist, so the twist of X_O₀O(t) is the target's. To see it from a
camera C, transform it with V of (34.15) at X_CO (``twist_transform``): it makes
the ∂e/∂t term of (34.30), which the law's −L̂⁺ ∂ê/∂t (34.31) compensates.
"""

import math

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.trajectories import PiecewisePose

from drake_vs.checks import check_positive, check_shape
from drake_vs.spatial import reorder_twist, se3_exp, theta_u_from_rotation
from drake_vs.systems._ports import rigid_transform_value

__all__ = [
    "ConstantVelocityMotion",
    "FixedMotion",
    "SinusoidMotion",
    "TargetMotion",
    "TargetTrajectorySource",
    "WaypointMotion",
]


class TargetMotion:
    """The motion of a target frame O from its initial pose O₀ (see the module).

    ``CalcPose(t)`` is the 4×4 X_O₀O(t); ``CalcTwist(t)`` the body twist (v, ω) of O,
    expressed in O, so that d/dt X_O₀O = X_O₀O · [V]^ (the 4×4 twist matrix).
    """

    def CalcPose(self, t):
        raise NotImplementedError

    def CalcTwist(self, t):
        raise NotImplementedError


class FixedMotion(TargetMotion):
    """The target does not move: X_O₀O = I, V = 0."""

    def CalcPose(self, t):
        return np.eye(4)

    def CalcTwist(self, t):
        return np.zeros(6)


class ConstantVelocityMotion(TargetMotion):
    """A constant body twist (v, ω) in O: X_O₀O(t) = exp(t · [V]^) (``se3_exp``,
    exact: a screw motion, a straight line when ω = 0), V(t) = ``twist``.

    Args:
        twist: (vx, vy, vz, ωx, ωy, ωz) [m/s, rad/s] along/about O's axes.
    """

    def __init__(self, twist):
        self._twist = check_shape("ConstantVelocityMotion twist", twist, (6,))

    def CalcPose(self, t):
        return se3_exp(self._twist, float(t))

    def CalcTwist(self, t):
        return self._twist.copy()


class SinusoidMotion(TargetMotion):
    """A periodic motion about O₀ (the chapter's heart and breathing motion [68]):
    X_O₀O(t) = exp(σ(t) · [A]^) with σ(t) = sin(2π f t + φ), so
    X_WO(t) = X̄_WO · exp(σ(t) · [A]^).

    A = ``amplitude`` = (ax, ay, az [m], bx, by, bz [rad]) is a twist·time in O: at
    σ = ±1 the target is at X̄_WO · exp(±[A]^), at σ = 0 at X̄_WO. X̄_WO is the
    centre of the oscillation; it is X_WO(0) when sin φ = 0 (the default φ = 0).
    Since exp(σ[A]^) commutes with [A]^, the body twist is exactly
    V(t) = σ̇(t) A = 2π f cos(2π f t + φ) · A.

    Args:
        amplitude: the 6-vector A.
        frequency_hz: f > 0 [Hz].
        phase_deg: φ [deg].
    """

    def __init__(self, amplitude, frequency_hz, phase_deg=0.0):
        self._amplitude = check_shape("SinusoidMotion amplitude", amplitude, (6,))
        self._omega = 2.0 * math.pi * check_positive(
            "SinusoidMotion frequency_hz", frequency_hz)
        self._phase = math.radians(float(phase_deg))

    def CalcPose(self, t):
        return se3_exp(self._amplitude, math.sin(self._omega * t + self._phase))

    def CalcTwist(self, t):
        return self._omega * math.cos(self._omega * t + self._phase) * self._amplitude


class WaypointMotion(TargetMotion):
    """Timed poses X_O₀O(t_i) = ``poses[i]``, interpolated by Drake's
    ``PiecewisePose.MakeCubicLinearWithEndLinearVelocity`` with zero end velocities:
    the position is a C¹ cubic spline through the waypoints (its velocity has no
    jump at a waypoint, unlike ``MakeLinear``'s, so a feed-forward ∂e/∂t taken from
    it does not kick), starting and ending at rest; the rotation is slerp between
    consecutive waypoints (a constant ω on each segment). Before t_0 and after t_n
    the target holds the first and last pose, with zero twist.

    ``PiecewisePose.GetVelocity`` gives (ω, v) of O in O₀ (Drake's order, expressed
    in O₀, v the rate of O's origin); the body twist is (R_O₀Oᵀ v, R_O₀Oᵀ ω).

    Args:
        times: ≥ 2 strictly increasing times [s].
        poses: as many RigidTransforms (X_O₀O at each time).
    """

    def __init__(self, times, poses):
        times = check_shape("WaypointMotion times", times, (None,))
        if len(times) < 2 or len(poses) != len(times):
            raise ValueError(f"WaypointMotion: needs ≥ 2 times and as many poses, got "
                             f"{len(times)} times and {len(poses)} poses")
        if not np.all(np.diff(times) > 0.0):
            raise ValueError(f"WaypointMotion times: must be strictly increasing, got "
                             f"{times.tolist()}")
        self._start, self._end = float(times[0]), float(times[-1])
        self._trajectory = PiecewisePose.MakeCubicLinearWithEndLinearVelocity(
            times.tolist(), list(poses), np.zeros(3), np.zeros(3))

    def _clamped(self, t):
        return min(max(float(t), self._start), self._end)

    def CalcPose(self, t):
        return self._trajectory.GetPose(self._clamped(t)).GetAsMatrix4()

    def CalcTwist(self, t):
        if not self._start <= t <= self._end:
            return np.zeros(6)
        R = self._trajectory.GetPose(t).rotation().matrix()
        v_w = reorder_twist(self._trajectory.GetVelocity(t))  # (v, ω) in O₀.
        return np.concatenate([R.T @ v_w[:3], R.T @ v_w[3:]])


class TargetTrajectorySource(LeafSystem):
    """Outputs the pose and twist of a moving target at the context's time.

    .. pydrake_system::

        name: TargetTrajectorySource
        output_ports:
        - X_WO
        - V_WO
        - target_pose

    ``X_WO`` (a RigidTransform) is X̄_WO · X_O₀O(t) for the ``motion``'s X_O₀O(t),
    X̄_WO = ``X_WO_initial``; ``V_WO`` (6) is the target's body twist
    (vx, vy, vz, ωx, ωy, ωz) of O relative to W, expressed in O (the chapter's
    (v, ω) order; Drake's V_WO_O reordered). Both depend on time only: the system
    has no state and no inputs; connect ``X_WO`` to ``PointProjector``'s ``X_WO``.
    ``target_pose`` (6) is X_WO as (p_WO, θu_WO), for a trace.

    Args:
        motion: a TargetMotion (or a config's ``MakeMotion()``).
        X_WO_initial: X̄_WO, the pose the motion starts from (a RigidTransform).
    """

    def __init__(self, motion, X_WO_initial=RigidTransform()):
        super().__init__()
        if not isinstance(motion, TargetMotion):
            raise ValueError(f"TargetTrajectorySource motion: must be a TargetMotion, "
                             f"got {motion!r}")
        if not isinstance(X_WO_initial, RigidTransform):
            raise ValueError(f"TargetTrajectorySource X_WO_initial: must be a "
                             f"RigidTransform, got {X_WO_initial!r}")
        self._motion = motion
        self._X_WO_initial = RigidTransform(X_WO_initial)
        self.DeclareAbstractOutputPort(
            "X_WO", rigid_transform_value, self._CalcPose,
            prerequisites_of_calc={self.time_ticket()})
        self.DeclareVectorOutputPort(
            "V_WO", BasicVector(6), self._CalcTwist,
            prerequisites_of_calc={self.time_ticket()})
        self.DeclareVectorOutputPort(
            "target_pose", BasicVector(6), self._CalcPoseVector,
            prerequisites_of_calc={self.time_ticket()})

    @property
    def motion(self):
        return self._motion

    def CalcPoseAt(self, t):
        """X_WO(t), a RigidTransform."""
        return self._X_WO_initial.multiply(
            RigidTransform(self._motion.CalcPose(float(t))))

    def _CalcPose(self, context, output):
        output.set_value(self.CalcPoseAt(context.get_time()))

    def _CalcTwist(self, context, output):
        output.SetFromVector(self._motion.CalcTwist(context.get_time()))

    def _CalcPoseVector(self, context, output):
        X_WO = self.CalcPoseAt(context.get_time())
        output.SetFromVector(np.concatenate([
            X_WO.translation(), theta_u_from_rotation(X_WO.rotation().matrix())]))
