"""The scheme configs: one dataclass a scheme, picked in a scenario YAML by its tag
(``scheme: !Partitioned {gain_vz: 0.5}``), as Drake's ``hardware_sim`` picks its
model drivers. Each holds its own parameters and validates them once
(``Validate``); the same config works on every robot.

The loop-wide law settings (gain λ, period, convergence threshold) are not here:
they belong to the scenario (``ServoSettings``), since every scheme shares them.

What a config says of the target, as class attributes
(``drake_vs.loops.scene_checks.check_target_points`` checks them): ``min_points`` (and
``points_for``, why), whether its points must be spread beyond a line (``spread``,
default True: an image-feature scheme, for a rotation about the line of collinear
points changes no image; the pose-based ones set False) or lie on a plane
(``planar``, default False: a homography), ``gain_fields`` (default none), its
own gains, each bound by λ·period < 2 as the scenario's gain is, and ``own_law``
(default False): the scheme has a law of its own and no L̂ for another law.
"""

import dataclasses
import typing

from pydrake.common.schema import Transform

from drake_vs.checks import (
    check_choice,
    check_integer,
    check_non_negative,
    check_positive,
    check_transform,
)
from drake_vs.interaction.analytic import INTERACTION_MODES
from drake_vs.interaction.numerical import PROBE_PATTERNS

__all__ = [
    "BROYDEN_STARTS",
    "Centroid",
    "DEPTH_SOURCES",
    "Hybrid25d",
    "Hybrid25dHomography",
    "HybridTcXg",
    "IbvsEllipse",
    "IbvsLines",
    "IbvsMoments",
    "IbvsPoints",
    "IbvsPolar",
    "IbvsSpherical",
    "IbvsStereo",
    "IbvsUvz",
    "NUMERICAL_MODES",
    "NumericalInteraction",
    "Partitioned",
    "PbvsCstarTc",
    "PbvsCto",
    "SCHEME_CONFIGS",
    "SchemeConfig",
    "Switching",
]

# Where an image-point scheme's L̂ takes its depths Z: the sensor's measurement
# (the projector's exact Z, the depth image) or the goal's Z* (34.2.2).
DEPTH_SOURCES = ("measured", "desired")


# L̂ estimated from the motions observed (34.2.9; NumericalInteraction): by
# probing, then held ("batch", 34.18), or updated every period ("broyden").
NUMERICAL_MODES = ("batch", "broyden")
# Where Broyden starts: from probing, or from the analytic L at the start or the
# goal with the depths × ``depth_scale`` (a coarse guess).
BROYDEN_STARTS = ("probing", "initial_pose", "desired_pose")


@dataclasses.dataclass
class NumericalInteraction:
    """How ``interaction: batch`` or ``broyden`` estimates L̂ (34.2.9).

    Probing, the start phase of the run: ``num_probes`` motions of norm
    ``amplitude`` (m and rad over one period), ``pattern`` "symmetric" (±,
    central differences, O(δ²)) or "one_sided" (O(δ)), each there and back
    (``drake_vs.systems.NumericalInteractionEstimator``). Broyden: the update
    speed ``alpha`` in (0, 1], each update once the motion since the last one
    reaches ``min_motion`` (m and rad; small motions add up, so Δs outgrows the
    features' noise);
    started from probing or (``initial``) from the analytic L at the start or the
    goal with the depths × ``depth_scale``.
    """

    pattern: str = "symmetric"
    amplitude: float = 1e-3
    num_probes: int = 6
    alpha: float = 1.0
    min_motion: float = 1e-9
    initial: str = "probing"
    depth_scale: float = 1.0

    def Validate(self, prefix="scheme.numerical"):
        check_choice(f"{prefix}.pattern", self.pattern, PROBE_PATTERNS)
        if not 0.0 < check_positive(f"{prefix}.amplitude", self.amplitude) <= 0.1:
            raise ValueError(f"{prefix}.amplitude: must be in (0, 0.1] (m, rad), got "
                             f"{self.amplitude!r}")
        check_integer(f"{prefix}.num_probes", self.num_probes, minimum=6, maximum=100)
        if not 0.0 < check_positive(f"{prefix}.alpha", self.alpha) <= 1.0:
            raise ValueError(f"{prefix}.alpha: must be in (0, 1], got {self.alpha!r}")
        check_non_negative(f"{prefix}.min_motion", self.min_motion)
        check_choice(f"{prefix}.initial", self.initial, BROYDEN_STARTS)
        check_positive(f"{prefix}.depth_scale", self.depth_scale)


def _check_interaction(config, prefix):
    numerical = getattr(config, "numerical", None)  # Not every scheme estimates.
    check_choice(f"{prefix}.interaction", config.interaction,
                 INTERACTION_MODES + (NUMERICAL_MODES if numerical else ()))
    if numerical is not None:
        numerical.Validate(f"{prefix}.numerical")
        if config.interaction == "batch" and numerical.initial != "probing":
            raise ValueError(f"{prefix}.numerical.initial: batch estimation probes; "
                             f"{numerical.initial!r} is for broyden")


@dataclasses.dataclass
class IbvsPoints:
    """IBVS on the target's image points (34.12): L̂ of ``interaction`` (34.2.2),
    its Z from ``depth``; with ``planned_duration`` T > 0, toward a planned s*(t)
    from s(0) to s* in T seconds with the feed-forward L̂⁺ ṡ* (34.5.3)."""

    interaction: str = "current"
    depth: str = "measured"
    planned_duration: float = 0.0
    numerical: NumericalInteraction = dataclasses.field(
        default_factory=NumericalInteraction)
    name: typing.ClassVar[str] = "ibvs_points"
    min_points: typing.ClassVar[int] = 3
    points_for: typing.ClassVar[str] = "2 features a point, 6 dof"

    def Validate(self, prefix="scheme"):
        _check_interaction(self, prefix)
        check_choice(f"{prefix}.depth", self.depth, DEPTH_SOURCES)
        check_non_negative(f"{prefix}.planned_duration", self.planned_duration)


@dataclasses.dataclass
class _NoParameters:
    """A scheme with no parameters of its own."""

    def Validate(self, prefix="scheme"):
        pass


@dataclasses.dataclass
class _PoseBased(_NoParameters):
    """A scheme on the target's pose (measured, or by PnP from the image points):
    one point of the target model is enough when the sensor measures the pose."""

    min_points: typing.ClassVar[int] = 1
    points_for: typing.ClassVar[str] = "a target"
    spread: typing.ClassVar[bool] = False


@dataclasses.dataclass
class PbvsCto(_PoseBased):
    """PBVS with s = (ᶜt_o, θu) (34.22–34.23)."""

    name: typing.ClassVar[str] = "pbvs_cto"


@dataclasses.dataclass
class PbvsCstarTc(_PoseBased):
    """PBVS with s = (ᶜ*t_c, θu) (34.24–34.25)."""

    name: typing.ClassVar[str] = "pbvs_cstar_tc"


@dataclasses.dataclass
class Partitioned:
    """The partitioned law (34.4.2): α → ω_z with gain λ_ωz = ``gain_wz``, the
    polygon's area → v_z with λ_vz = ``gain_vz``, the points → the rest."""

    gain_vz: float = 0.5
    gain_wz: float = 0.5
    name: typing.ClassVar[str] = "partitioned"
    min_points: typing.ClassVar[int] = 3
    points_for: typing.ClassVar[str] = "the area of their polygon"
    gain_fields: typing.ClassVar[tuple] = ("gain_vz", "gain_wz")
    own_law: typing.ClassVar[bool] = True

    def Validate(self, prefix="scheme"):
        check_positive(f"{prefix}.gain_vz", self.gain_vz)
        check_positive(f"{prefix}.gain_wz", self.gain_wz)


@dataclasses.dataclass
class Switching:
    """IBVS on the points ⇄ PBVS (ᶜt_o, θu) by the thresholds γ_I, γ_P on the
    Lyapunov functions (34.5.2); the IBVS L̂ of ``interaction``."""

    gamma_I: float = 1.0
    gamma_P: float = 4.0
    interaction: str = "current"
    name: typing.ClassVar[str] = "switching"
    own_law: typing.ClassVar[bool] = True
    min_points: typing.ClassVar[int] = 3
    points_for: typing.ClassVar[str] = "its IBVS law on 6 dof"

    def Validate(self, prefix="scheme"):
        check_positive(f"{prefix}.gamma_I", self.gamma_I)
        check_positive(f"{prefix}.gamma_P", self.gamma_P)
        _check_interaction(self, prefix)


@dataclasses.dataclass
class Hybrid25d(_PoseBased):
    """2.5-D servoing (34.4.1): (x, y, log Z/Z*, θu) of the target's centre, from
    the target pose (measured, or estimated from the image points)."""

    name: typing.ClassVar[str] = "hybrid_25d"


@dataclasses.dataclass
class Hybrid25dHomography(_NoParameters):
    """2.5-D servoing (34.4.1) with ᶜ*R_c and ρ_Z from the homography between the
    current and the desired image points (34.26–34.29): no 3-D model."""

    name: typing.ClassVar[str] = "hybrid_25d_homography"
    min_points: typing.ClassVar[int] = 4
    points_for: typing.ClassVar[str] = "a homography"
    planar: typing.ClassVar[bool] = True


@dataclasses.dataclass
class HybridTcXg(_PoseBased):
    """The hybrid of [40]: (ᶜ*t_c, x_g, θu_z), x_g the image of the centre."""

    name: typing.ClassVar[str] = "hybrid_tc_xg"


@dataclasses.dataclass
class _ImageFeatures:
    """An image-feature scheme on the target points, any L̂ mode."""

    interaction: str = "current"
    numerical: NumericalInteraction = dataclasses.field(
        default_factory=NumericalInteraction)
    min_points: typing.ClassVar[int] = 3
    points_for: typing.ClassVar[str] = "6 dof"

    def Validate(self, prefix="scheme"):
        _check_interaction(self, prefix)


@dataclasses.dataclass
class IbvsPolar(_ImageFeatures):
    """Cylindrical (ρ, θ) image points (34.16)."""

    name: typing.ClassVar[str] = "ibvs_polar"


@dataclasses.dataclass
class IbvsSpherical(_ImageFeatures):
    """The points on the unit sphere of the unified camera model (34.2.8)."""

    name: typing.ClassVar[str] = "ibvs_spherical"


@dataclasses.dataclass
class IbvsUvz(_ImageFeatures):
    """(uZ, vZ, Z) of each point [41], in normalised coordinates (K⁻¹ applied):
    in pixels the pseudo-inverse weighs the error by KᵀK, and that cost has
    attractive local minima for a planar target (13 stalls in 40 random starts,
    measured)."""

    name: typing.ClassVar[str] = "ibvs_uvz"


@dataclasses.dataclass
class IbvsStereo(_ImageFeatures):
    """Stereo IBVS (34.2.5): the points in both cameras of a rig; ``X_LR`` is the
    right camera in the (left, servoed) camera's frame."""

    X_LR: Transform = dataclasses.field(
        default_factory=lambda: Transform(translation=[0.1, 0.0, 0.0]))
    name: typing.ClassVar[str] = "ibvs_stereo"

    def Validate(self, prefix="scheme"):
        super().Validate(prefix)
        check_transform(f"{prefix}.X_LR", self.X_LR)


@dataclasses.dataclass
class IbvsLines(_ImageFeatures):
    """Image lines (ρ, θ) of the target polygon's edges (34.2.7)."""

    name: typing.ClassVar[str] = "ibvs_lines"
    points_for: typing.ClassVar[str] = "the edges of a polygon"


@dataclasses.dataclass
class IbvsMoments(_ImageFeatures):
    """Moments (x_g, y_g, a, α) of the target polygon (34.2.7): 4 of 6 dof."""

    name: typing.ClassVar[str] = "ibvs_moments"
    points_for: typing.ClassVar[str] = "a polygon with an area"


@dataclasses.dataclass
class IbvsEllipse(_ImageFeatures):
    """The ellipse (x_g, y_g, n20, n11, n02) of a circle (34.2.7), fitted to the
    target points on its rim: 5 of 6 dof, all but the rotation about its normal."""

    name: typing.ClassVar[str] = "ibvs_ellipse"
    min_points: typing.ClassVar[int] = 5
    points_for: typing.ClassVar[str] = "a conic through a circle's rim"


@dataclasses.dataclass
class Centroid:
    """Gaze control (Fig. 34.16): s = (x̄, ȳ), the centroid of the image points
    (k = 2), toward the centroid of s*; L̂ the mean of the points' L_x (34.12)
    with the measured depths Z (``depth: measured``) or the goal's Z*
    (``desired``). On 6 dof the law's twist is L̂⁺'s minimum-norm one; on a
    pan-tilt head J_s = L̂ ᶜX_N J(q) is 2×2."""

    depth: str = "measured"
    name: typing.ClassVar[str] = "centroid"
    min_points: typing.ClassVar[int] = 1
    points_for: typing.ClassVar[str] = "a centroid"
    spread: typing.ClassVar[bool] = False

    def Validate(self, prefix="scheme"):
        check_choice(f"{prefix}.depth", self.depth, DEPTH_SOURCES)


SCHEME_CONFIGS = (IbvsPoints, PbvsCto, PbvsCstarTc, Partitioned, Switching, Hybrid25d,
                  Hybrid25dHomography, HybridTcXg, IbvsPolar, IbvsSpherical, IbvsUvz,
                  IbvsStereo, IbvsLines, IbvsMoments, IbvsEllipse, Centroid)

SchemeConfig = typing.Union[SCHEME_CONFIGS]
