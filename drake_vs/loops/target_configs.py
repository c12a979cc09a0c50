"""The target motion configs: one dataclass a motion, picked in a scenario YAML by
its tag (``target: !Sinusoid {amplitude: [0, 0, 0.02, 0, 0, 0], frequency_hz: 1}``),
as the scheme configs are. Each validates its fields once (``Validate``) and makes
its ``drake_vs.systems.target_trajectory_source`` motion (``MakeMotion``) for a
``TargetTrajectorySource``.

Every motion moves the target frame O from its initial pose X̄_WO (the scene's
target pose): X_WO(t) = X̄_WO · X_O₀O(t). Twists, amplitudes and waypoint poses are
in O (O₀ for the waypoints), (v, ω) order: linear [m, m/s] along O's axes first,
then angular [rad, rad/s] about them, the chapter's convention for v_c.
"""

import dataclasses
import math
import typing

import numpy as np
from pydrake.common.schema import Transform

from drake_vs.checks import (
    MAX_ANGLE_DEG,
    check_integer,
    check_range,
    check_transform,
)
from drake_vs.systems.target_trajectory_source import (
    ConstantVelocityMotion,
    FixedMotion,
    SinusoidMotion,
    WaypointMotion,
)

__all__ = [
    "ConstantVelocity",
    "Fixed",
    "MAX_AMPLITUDE_ANGLE",
    "MAX_AMPLITUDE_TRANSLATION",
    "MAX_ANGULAR_SPEED",
    "MAX_FREQUENCY_HZ",
    "MAX_SPEED",
    "MAX_WAYPOINT_TIME",
    "Occlusion",
    "Sinusoid",
    "TARGET_CONFIGS",
    "TargetConfig",
    "Waypoints",
]

# The largest speed [m/s] and angular speed [rad/s] of a ConstantVelocity target:
# at the loops' 0.04 s period that is 0.4 m and 0.4 rad a period, already far
# beyond what a camera keeps in view; a bound that catches a unit slip (mm/s as m/s).
MAX_SPEED = 10.0
MAX_ANGULAR_SPEED = 10.0
# A Sinusoid's amplitude: ≤ 1 m along each axis (the scenes are within 2 m), and
# ‖(bx, by, bz)‖ < π so that exp(σ A) for σ ∈ [−1, 1] rotates by less than half a
# turn (its θu is unique, and the swing is not a full spin).
MAX_AMPLITUDE_TRANSLATION = 1.0
MAX_AMPLITUDE_ANGLE = math.pi
# A Sinusoid's frequency: ≤ 5 Hz, below the 12.5 Hz Nyquist rate of the loops'
# 25 Hz sampling with room to spare (heart beats are 1–3 Hz, breathing ~0.3 Hz).
MAX_FREQUENCY_HZ = 5.0
# Waypoint times [s]: in [0, 1e6], a run starts at t = 0 and 1e6 s (11 days)
# keeps time's float spacing (1e-10 s) far below any period.
MAX_WAYPOINT_TIME = 1e6


def _check_vector(name, value, size):
    """A list of ``size`` finite numbers, as an array; names the bad entry."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise ValueError(f"{name}: must be a list of {size} numbers, got {value!r}")
    if len(value) != size:
        raise ValueError(f"{name}: must have {size} entries, got {len(value)}")
    for i, entry in enumerate(value):
        check_range(f"{name}[{i}]", entry)
    return np.asarray(value, dtype=float)


@dataclasses.dataclass
class Fixed:
    """The target does not move (the default)."""

    name: typing.ClassVar[str] = "fixed"

    def Validate(self, prefix="target"):
        pass

    def MakeMotion(self):
        return FixedMotion()


@dataclasses.dataclass
class ConstantVelocity:
    """A constant body twist ``twist`` = (vx, vy, vz [m/s], ωx, ωy, ωz [rad/s]) of
    O, expressed in O: X_WO(t) = X̄_WO · exp(t · [twist]^) (a screw motion; a
    straight line along O's axes when ω = 0). Each half's norm is bounded by
    MAX_SPEED, MAX_ANGULAR_SPEED."""

    twist: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0] * 6)
    name: typing.ClassVar[str] = "constant_velocity"

    def Validate(self, prefix="target"):
        twist = _check_vector(f"{prefix}.twist", self.twist, 6)
        for half, bound, unit in ((twist[:3], MAX_SPEED, "m/s"),
                                  (twist[3:], MAX_ANGULAR_SPEED, "rad/s")):
            if not np.linalg.norm(half) <= bound:
                raise ValueError(f"{prefix}.twist: its {unit} part must have norm ≤ "
                                 f"{bound:g} {unit}, got {np.linalg.norm(half):.3g}")

    def MakeMotion(self):
        return ConstantVelocityMotion(self.twist)


@dataclasses.dataclass
class Sinusoid:
    """A periodic motion about X̄_WO (the chapter's heart and breathing motion
    [68]): X_WO(t) = X̄_WO · exp(sin(2π f t + φ) · [A]^), f = ``frequency_hz``,
    φ = ``phase_deg``, A = ``amplitude`` = (ax, ay, az [m], bx, by, bz [rad]) along
    and about O's axes. X̄_WO is the centre, X_WO(0) when sin φ = 0; the twist is
    2π f cos(2π f t + φ) · A. Bounds: |a_i| ≤ MAX_AMPLITUDE_TRANSLATION,
    ‖b‖ < MAX_AMPLITUDE_ANGLE, 0 < f ≤ MAX_FREQUENCY_HZ, |φ| ≤ 360°."""

    amplitude: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0] * 6)
    frequency_hz: float = 1.0
    phase_deg: float = 0.0
    name: typing.ClassVar[str] = "sinusoid"

    def Validate(self, prefix="target"):
        amplitude = _check_vector(f"{prefix}.amplitude", self.amplitude, 6)
        for i in range(3):
            check_range(f"{prefix}.amplitude[{i}]", amplitude[i],
                        at_least=-MAX_AMPLITUDE_TRANSLATION,
                        at_most=MAX_AMPLITUDE_TRANSLATION, unit=" m")
        angle = np.linalg.norm(amplitude[3:])
        if not angle < MAX_AMPLITUDE_ANGLE:
            raise ValueError(f"{prefix}.amplitude: its rotation part must have norm < π "
                             f"rad (less than half a turn), got {angle:.3g} rad")
        check_range(f"{prefix}.frequency_hz", self.frequency_hz, above=0.0,
                    at_most=MAX_FREQUENCY_HZ, unit=" Hz",
                    why="below the loops' Nyquist rate")
        check_range(f"{prefix}.phase_deg", self.phase_deg, at_least=-MAX_ANGLE_DEG,
                    at_most=MAX_ANGLE_DEG, unit="°")

    def MakeMotion(self):
        return SinusoidMotion(self.amplitude, self.frequency_hz, self.phase_deg)


@dataclasses.dataclass
class Waypoints:
    """Timed poses: ``poses[i]`` is X_O₀O at ``times[i]``, the target's pose
    relative to its initial pose X̄_WO (so identity is the scene's pose), passed
    through exactly. Between them: a C¹ cubic position through the waypoints,
    at rest at both ends, and slerp for the rotation (``WaypointMotion``); before
    the first time and after the last the target holds the end pose. Bounds: ≥ 2
    waypoints, times strictly increasing in [0, MAX_WAYPOINT_TIME], each pose a
    fixed Transform (``check_transform``)."""

    times: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0, 1.0])
    poses: typing.List[Transform] = dataclasses.field(
        default_factory=lambda: [Transform(), Transform()])
    name: typing.ClassVar[str] = "waypoints"

    def Validate(self, prefix="target"):
        if len(self.times) < 2:
            raise ValueError(f"{prefix}.times: needs ≥ 2 waypoints, got "
                             f"{len(self.times)}")
        if len(self.poses) != len(self.times):
            raise ValueError(f"{prefix}.poses: needs one pose a time ({len(self.times)}),"
                             f" got {len(self.poses)}")
        for i, t in enumerate(self.times):
            check_range(f"{prefix}.times[{i}]", t, at_least=0.0,
                        at_most=MAX_WAYPOINT_TIME, unit=" s")
            if i > 0 and not t > self.times[i - 1]:
                raise ValueError(f"{prefix}.times[{i}]: must be after times[{i - 1}] "
                                 f"(strictly increasing), got {t:g} ≤ "
                                 f"{self.times[i - 1]:g}")
        for i, pose in enumerate(self.poses):
            check_transform(f"{prefix}.poses[{i}]", pose)

    def MakeMotion(self):
        return WaypointMotion(
            self.times, [pose.GetDeterministicValue() for pose in self.poses])


TARGET_CONFIGS = (Fixed, ConstantVelocity, Sinusoid, Waypoints)
TargetConfig = typing.Union[TARGET_CONFIGS]


@dataclasses.dataclass
class Occlusion:
    """Some of the target's points hidden for ``duration`` [s] from ``start`` [s]
    (an occluder passing in front): their features are lost meanwhile. A
    duration of 0 (the default) hides nothing."""

    start: float = 0.0
    duration: float = 0.0
    points: typing.List[int] = dataclasses.field(default_factory=lambda: [0])

    def Validate(self, prefix, num_points):
        check_range(f"{prefix}.start", self.start, at_least=0.0, unit=" s")
        check_range(f"{prefix}.duration", self.duration, at_least=0.0, unit=" s")
        if self.duration > 0.0 and not self.points:
            raise ValueError(f"{prefix}.points: name at least one point to hide")
        for i, point in enumerate(self.points):
            check_integer(f"{prefix}.points[{i}]", point, minimum=0,
                          maximum=num_points - 1)
