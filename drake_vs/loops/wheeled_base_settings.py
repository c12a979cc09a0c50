"""The wheeled base's scenario fields and their checks (34.10): the base, its
two laws' gains and the goal (the views are checked by the diagram's resolve,
with the camera model)."""

import dataclasses
import math

from drake_vs.checks import check_choice, check_finite, check_positive, check_range, check_shape
from drake_vs.control.unicycle import check_polar_gains
from drake_vs.loops.law_configs import Proportional
from drake_vs.loops.scenario import ServoSettings
from drake_vs.loops.scene_checks import check_fov_y_deg, check_image_size
from drake_vs.loops.scheme_configs import PbvsCto, SchemeConfig
from drake_vs.loops.target_configs import Fixed
from drake_vs.loops.tracking_configs import NoCompensation
from drake_vs.control.wheeled_base import WHEELED_BASE_LAWS

__all__ = ["GOAL_DISTANCE_RANGE", "MAX_START_DISTANCE", "WheeledBaseSettings"]

# goal_distance [m]: from 0.2 m (the 20 cm plate still fits a 90° view) to 3 m
# (the disks ≈ 4 px at 320×240, 60°).
GOAL_DISTANCE_RANGE = (0.2, 3.0)
# The start's distance from the plate [m], as far as the disks are detected.
MAX_START_DISTANCE = 5.0


@dataclasses.dataclass
class WheeledBaseSettings(ServoSettings):
    """The wheeled base's scenario fields (diagrams/wheeled_base.py's Scenario;
    its module docstring for the scene and the laws).

    ``base_law``: "polar" or "redundancy". ``initial_camera`` = (x [m], y [m],
    heading [deg]) is the camera's planar pose at the start (the pan at 0, so the
    base heading is the camera's and the base is ``pan_offset`` behind it); the
    plate must be in its image there (checked with the camera model), at most
    ``MAX_START_DISTANCE`` away. ``goal_distance`` [m] (``GOAL_DISTANCE_RANGE``).
    ``gain`` is λ of the redundancy law (ServoSettings: > 0, λ·period < 2).
    ``polar_gains`` = (k_ρ, k_α, k_β) keep to ``check_polar_gains`` (k_ρ > 0,
    k_β < 0, k_α > k_ρ, k_α + (5/3) k_β − (2/π) k_ρ > 0), each · period < 2;
    ``pan_gain`` [1/s] ≥ 0 (· period < 2) is the polar law's gaze (0: pan held).
    ``park_radius`` [m] (0 ≤ park_radius < stop_error, 0 with ``stop_error`` 0):
    within it of its goal position the polar-law base turns in place (until 3×
    it: WheeledBaseServoLaw).
    The base: ``wheel_radius`` > 0, ``axle_width`` > 0, ``pan_offset`` d [m]
    (finite; ≠ 0 with the redundancy law), ``mast_height`` h > 2 r + 0.1 [m],
    ``max_wheel_speed`` > 0 [rad/s] (.inf: none), ``max_pan_rate`` > 0 [rad/s]
    (.inf, the default: none); the law scales its whole command into both.
    ``stop_error`` [m] (ServoSettings: ≥ 0) is the camera position error and
    ``stop_heading_deg`` [deg] (≥ 0) its heading error below which the run ends
    ``converged``. ``image_size`` [px], ``fov_y_deg`` as ``check_image_size``,
    ``check_fov_y_deg``. ``scheme``, ``law``, ``target`` and ``tracking`` keep
    their defaults (the base's laws are its own; the plate is fixed).
    """

    diagram: str = "wheeled_base"
    scheme: SchemeConfig = dataclasses.field(default_factory=PbvsCto)
    base_law: str = "polar"
    gain: float = 1.0
    period: float = 0.05
    max_steps: int = 400
    stop_error: float = 0.005
    stop_heading_deg: float = 0.5
    polar_gains: list[float] = dataclasses.field(default_factory=lambda: [1.0, 3.0, -1.0])
    pan_gain: float = 3.0
    park_radius: float = 0.003
    initial_camera: list[float] = dataclasses.field(
        default_factory=lambda: [-1.5 * math.cos(math.radians(40.0)),
                                 1.5 * math.sin(math.radians(40.0)), -40.0])
    goal_distance: float = 0.5
    wheel_radius: float = 0.1
    axle_width: float = 0.4
    pan_offset: float = 0.2
    mast_height: float = 0.6
    max_wheel_speed: float = 10.0
    max_pan_rate: float = math.inf
    image_size: list[int] = dataclasses.field(default_factory=lambda: [320, 240])
    fov_y_deg: float = 60.0

    def ValidateWheeledBaseSettings(self):
        """Checks ServoSettings' fields and these (not the views: resolve
        does, with the camera model); returns the polar gains."""
        self.ValidateServoSettings("wheeled_base")
        for name, value, kind in (("scheme", self.scheme, PbvsCto),
                                  ("law", self.law, Proportional),
                                  ("target", self.target, Fixed),
                                  ("tracking", self.tracking, NoCompensation)):
            if type(value) is not kind:
                raise ValueError(f"{name}: the wheeled base takes only the default "
                                 f"!{kind.__name__} {{}} (its laws are base_law's, the "
                                 f"plate is fixed), got {value!r}")
        check_choice("base_law", self.base_law, WHEELED_BASE_LAWS)
        period = self.period
        gains = check_shape("polar_gains", self.polar_gains, (3,))
        try:
            gains = check_polar_gains(*gains)
        except ValueError as e:
            raise ValueError(f"polar_gains: {e}") from None
        for name, gain in (("polar_gains", max(abs(g) for g in gains)),
                           ("pan_gain", self.pan_gain)):
            check_range(name, gain, at_least=0.0, below=2.0 / period,
                        why="λ·period < 2 (the sampled loop)")
        if not (0.0 <= self.park_radius < self.stop_error
                or self.park_radius == self.stop_error == 0.0):
            raise ValueError(f"park_radius: must be in [0, stop_error = "
                             f"{self.stop_error:g} m), got {self.park_radius!r}")
        check_positive("wheel_radius", self.wheel_radius)
        check_positive("axle_width", self.axle_width)
        d = check_finite("pan_offset", self.pan_offset)
        if self.base_law == "redundancy" and d == 0.0:
            raise ValueError("pan_offset: the redundancy law needs d ≠ 0 (det J = d: "
                             "with the pan axis on the axle the camera cannot move "
                             "sideways), got 0")
        check_range("mast_height", self.mast_height,
                    above=2.0 * self.wheel_radius + 0.1, unit=" m",
                    why="above the chassis (2 wheel_radius + 0.1 m)")
        check_positive("max_wheel_speed", self.max_wheel_speed, allow_inf=True)
        check_positive("max_pan_rate", self.max_pan_rate, allow_inf=True)
        check_range("stop_heading_deg", self.stop_heading_deg, at_least=0.0,
                    at_most=180.0, unit="°")
        check_range("goal_distance", self.goal_distance,
                    at_least=GOAL_DISTANCE_RANGE[0], at_most=GOAL_DISTANCE_RANGE[1],
                    unit=" m")
        check_fov_y_deg("fov_y_deg", self.fov_y_deg)
        if len(self.image_size) != 2:
            raise ValueError(f"image_size: expected [width, height], got "
                             f"{self.image_size!r}")
        check_image_size("image_size", *self.image_size, sides=("[0]", "[1]"))
        return gains
