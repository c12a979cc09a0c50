"""What every closed-loop scenario shares: the servo settings and their bounds,
the scheme config, and loading from YAML (the raw YAML checked first by
``yaml_checks``, so that a bad value, a duplicated key or a field that moved is
refused naming its field)."""

import dataclasses
import math

import yaml
from pydrake.common.yaml import yaml_load_data, yaml_load_typed

from drake_vs.checks import check_integer, check_non_negative, check_positive, check_range
from drake_vs.loops.law_configs import (
    Adaptive,
    GainConfig,
    LawConfig,
    Lqg,
    Proportional,
    largest_gain,
)
from drake_vs.control.tracking import check_integral_gain
from drake_vs.loops.scheme_configs import SCHEME_CONFIGS, IbvsPoints, SchemeConfig
from drake_vs.loops.stall import LocalMinimumStop
from drake_vs.loops.target_configs import TARGET_CONFIGS, Fixed, TargetConfig
from drake_vs.loops.tracking_configs import (
    TRACKING_CONFIGS,
    Integral,
    NoCompensation,
    TrackingConfig,
)
from drake_vs.loops.yaml_checks import check_unique_keys, check_yaml_types, yaml_error_text

__all__ = ["MAX_STEPS", "PERIOD_RANGE", "ServoSettings", "load_scenario_file"]

# The bounds of the servo fields, each with why (the scene's: scene_checks).
# period [s]: from 10 kHz, ten times the fastest vision loops (1 kHz) and the
# dynamic arm's smallest time_step, to 1 Hz, at which the dynamic arm steps its
# plant period/time_step ≤ 10⁴ times a frame.
PERIOD_RANGE = (1e-4, 1.0)
# At most 10⁶ samples: 2.5–12 min of wall time at the free camera's 150–700 µs a
# step, a 0.3 GB trace for four points (~40 columns of 8 bytes a row), and 9 h
# simulated at the arm's 30 Hz; the shipped scenarios converge in < 1000.
MAX_STEPS = 10**6
# Fields that used to be top-level and now live in a scheme config.
_MOVED_TO_SCHEME = {
    "interaction": "scheme: !IbvsPoints {interaction: mean} (or the scheme's own tag)",
    "depth": "scheme: !IbvsPoints {depth: desired}",
    "planned_duration": "scheme: !IbvsPoints {planned_duration: 4.0}",
    "gain_vz": "scheme: !Partitioned {gain_vz: 0.5}",
    "gain_wz": "scheme: !Partitioned {gain_wz: 0.5}",
    "gamma_I": "scheme: !Switching {gamma_I: 1.0}",
    "gamma_P": "scheme: !Switching {gamma_P: 4.0}",
    "X_LR": "scheme: !IbvsStereo {X_LR: {translation: [0.1, 0, 0]}}",
}


@dataclasses.dataclass
class ServoSettings:
    """The fields of every servo scenario (a diagram's Scenario extends it).

    ``scheme`` is a scheme config picked by its YAML tag (``!IbvsPoints``,
    ``!PbvsCto``, ``!Partitioned``, …; see ``drake_vs.loops.scheme_configs``). The
    law's gain λ — a number, or ``!Adaptive {…}`` for ViSP's adaptive gain
    λ(‖e‖∞) (``law_configs.Adaptive``) — and sampling ``period`` [s] are shared by
    every scheme (``PERIOD_RANGE``; λ·period < 2, λ0 for an adaptive gain, beyond
    which the sampled loop e_{k+1} = (1 − λ·period) e_k diverges). ``law`` is
    ``!Proportional {}`` (v = −λ L̂⁺ e, or the scheme's own law) or ``!Lqg {…}``
    (``law_configs.Lqg``, 34.5.1). A run stops when ‖e‖ < ``stop_error``
    (``converged``), after ``max_steps`` samples (``max_steps``, at most
    ``MAX_STEPS``), when a feature is lost (``features_lost``), when a depth
    exceeds ``divergence_depth_ratio`` (> 1) × the largest initial or desired
    depth or a value stops being finite (``diverged``), or when it has run
    ``max_wall_s`` seconds of wall-clock time (> 0; .inf: no limit).

    A moving target (34.8): ``target`` is its motion from the scene's pose
    (``target_configs``: ``!Fixed {}``, ``!ConstantVelocity {twist}``,
    ``!Sinusoid {…}``, ``!Waypoints {…}``) and ``tracking`` the law's estimate of
    ∂e/∂t (``tracking_configs``: ``!NoCompensation {}``, ``!Integral {gain}``,
    ``!FiniteDifference {}``, ``!Kalman {…}``, ``!KnownTwist {}``). A run with
    ``duration`` > 0 [s] is a tracking run (a moving target needs one): it does
    not stop at ``stop_error``, runs duration/period samples and ends
    ``tracking``, and its summary reports the error over the final
    ``steady_window`` [s]. Lost features do not end it at once: the law holds a
    zero twist, and only features lost for more than ``max_lost_s`` [s] (or at
    its last sample) end it ``features_lost``.

    ``local_minimum`` (a LocalMinimumStop) says when a run that has stopped
    converging with v → 0 away from the goal ends ``local_minimum`` (not in a
    tracking run).
    """

    diagram: str = ""
    scheme: SchemeConfig = dataclasses.field(default_factory=IbvsPoints)
    gain: GainConfig = 0.5
    law: LawConfig = dataclasses.field(default_factory=Proportional)
    period: float = 0.04
    max_steps: int = 1000
    stop_error: float = 1e-6
    divergence_depth_ratio: float = 20.0
    max_wall_s: float = math.inf
    target: TargetConfig = dataclasses.field(default_factory=Fixed)
    tracking: TrackingConfig = dataclasses.field(default_factory=NoCompensation)
    duration: float = 0.0
    steady_window: float = 1.0
    max_lost_s: float = 2.0
    local_minimum: LocalMinimumStop = dataclasses.field(default_factory=LocalMinimumStop)

    @property
    def is_tracking_run(self):
        """Whether the run is a tracking run (``duration`` > 0)."""
        return self.duration > 0.0

    @property
    def convergence_threshold(self):
        """‖e‖ below which a law reports CONVERGED: ``stop_error``, none (0) in a
        tracking run, which goes on to its duration."""
        return 0.0 if self.is_tracking_run else self.stop_error

    @property
    def run_steps(self):
        """The samples a run takes at most: duration/period + 1 for a tracking
        run (t = 0 to ``duration``), else ``max_steps``."""
        if self.is_tracking_run:
            return int(round(self.duration / self.period)) + 1
        return self.max_steps

    @classmethod
    def Load(cls, *, filename=None, data=None):
        """Loads this scenario class from a YAML file or string
        (``load_scenario_file``)."""
        return load_scenario_file(cls, filename=filename, data=data)

    def ValidateServoSettings(self, diagram_name):
        """Checks the shared fields and the scheme's own; raises ValueError naming
        the first bad one."""
        if self.diagram != diagram_name:
            raise ValueError(f"diagram: expected {diagram_name!r}, got {self.diagram!r}")
        if isinstance(self.gain, Adaptive):
            self.gain.Validate("gain")
        else:
            check_positive("gain", self.gain)
        period = check_range("period", self.period, at_least=PERIOD_RANGE[0],
                             at_most=PERIOD_RANGE[1], unit=" s")
        check_range("divergence_depth_ratio", self.divergence_depth_ratio, above=1.0,
                    why="at ≤ 1 the start itself counts as diverged")
        check_integer("max_steps", self.max_steps, minimum=1, maximum=MAX_STEPS)
        check_non_negative("stop_error", self.stop_error)
        check_positive("max_wall_s", self.max_wall_s, allow_inf=True)
        if not isinstance(self.local_minimum, LocalMinimumStop):
            raise ValueError(f"local_minimum: expected {{window_steps, min_decrease, "
                             f"max_descent_ratio}}, got {self.local_minimum!r}")
        self.local_minimum.Validate("local_minimum")
        if not isinstance(self.scheme, SCHEME_CONFIGS):
            raise ValueError(f"scheme: expected a scheme config (one of "
                             f"{', '.join(c.__name__ for c in SCHEME_CONFIGS)}), got "
                             f"{self.scheme!r}")
        self.scheme.Validate("scheme")
        if not isinstance(self.law, (Proportional, Lqg)):
            raise ValueError(f"law: expected !Proportional {{}} or !Lqg {{…}}, got "
                             f"{self.law!r}")
        self.law.Validate("law")
        if isinstance(self.law, Lqg) and getattr(self.scheme, "own_law", False):
            raise ValueError(f"law: !Lqg needs the scheme's L̂, and {self.scheme.name} "
                             f"has a law of its own")
        self._ValidateTracking(period)
        name = "gain.gain_at_zero" if isinstance(self.gain, Adaptive) else "gain"
        gains = {name: largest_gain(self.gain)} | {f"scheme.{name}": getattr(self.scheme, name)
                                       for name in getattr(self.scheme, "gain_fields", ())}
        for name, gain in gains.items():
            if not gain * period < 2.0:
                raise ValueError(
                    f"{name}: must be < 2/period = {2.0 / period:.4g}, got {gain:g}: at "
                    f"λ·period = {gain * period:.3g} ≥ 2 the sampled loop "
                    f"e_(k+1) = (1 − λ·period) e_k diverges")

    def _ValidateTracking(self, period):
        """The moving-target fields (the class docstring)."""
        if not isinstance(self.target, TARGET_CONFIGS):
            raise ValueError(f"target: expected a target motion (one of "
                             f"{', '.join(c.__name__ for c in TARGET_CONFIGS)}), got "
                             f"{self.target!r}")
        self.target.Validate("target")
        if not isinstance(self.tracking, TRACKING_CONFIGS):
            raise ValueError(f"tracking: expected a tracking law (one of "
                             f"{', '.join(c.__name__ for c in TRACKING_CONFIGS)}), got "
                             f"{self.tracking!r}")
        self.tracking.Validate("tracking")
        duration = check_range("duration", self.duration, at_least=0.0,
                               at_most=MAX_STEPS * period, unit=" s",
                               why=f"at most MAX_STEPS = {MAX_STEPS} samples")
        check_range("steady_window", self.steady_window, above=0.0, unit=" s")
        check_range("max_lost_s", self.max_lost_s, at_least=0.0, unit=" s")
        if not isinstance(self.target, Fixed) and duration == 0.0:
            raise ValueError(f"duration: a moving target ({self.target.name}) needs a "
                             f"tracking run, duration > 0 [s]")
        if duration > 0.0 and not self.steady_window <= duration:
            raise ValueError(f"steady_window: must be ≤ duration = {duration:g} s, got "
                             f"{self.steady_window:g}")
        if self.tracking.mode is not None:
            if getattr(self.scheme, "own_law", False):
                raise ValueError(f"tracking: !{type(self.tracking).__name__} feeds "
                                 f"−L̂⁺ ∂ê/∂t to the law v = −λ L̂⁺ e, and "
                                 f"{self.scheme.name} has a law of its own")
            if isinstance(self.law, Lqg):
                raise ValueError(f"tracking: !{type(self.tracking).__name__} needs "
                                 f"law: !Proportional {{}} (the LQG law has its own "
                                 f"filter)")
        if isinstance(self.tracking, Integral):
            gains = ([self.gain.gain_at_zero, self.gain.gain_at_infinity]
                     if isinstance(self.gain, Adaptive) else [self.gain])
            for gain in gains:
                check_integral_gain("tracking.gain", self.tracking.gain, gain, period)


def load_scenario_file(schema, *, filename=None, data=None):
    """Loads ``schema`` (a ServoSettings dataclass) from a YAML file or string with
    ``yaml_load_typed``, after checking the raw YAML: no key given twice
    (``check_unique_keys``), no field that moved into the scheme config (refused
    with where it lives now), no scheme given by its old name, and every value of
    the type of its field (``check_yaml_types``). Raises a one-line ValueError that
    starts with the file (or "scenario") and names the field."""
    if (filename is None) == (data is None):
        raise ValueError("give exactly one of filename= or data=")
    where = filename if filename is not None else "scenario"
    if filename is not None:
        with open(filename) as f:
            data = f.read()
    try:
        check_unique_keys(data)
        raw = yaml_load_data(data)
    except yaml.YAMLError as e:
        raise ValueError(yaml_error_text(where, e)) from None
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None
    if not isinstance(raw, dict):
        raise ValueError(f"{where}: expected a mapping of the scenario's fields, got "
                         f"{raw!r}")
    for name, example in _MOVED_TO_SCHEME.items():
        if name in raw:
            raise ValueError(f"{where}: field '{name}' now lives in the scheme "
                             f"config, e.g. {example}")
    _check_scheme_name(where, raw.get("scheme"), raw.get("diagram"))
    try:
        check_yaml_types(raw, schema)
        return yaml_load_typed(schema=schema, data=data)
    except (ValueError, RuntimeError) as e:
        raise ValueError(f"{where}: {e}") from None


def _check_scheme_name(where, entry, diagram):
    """The raw YAML ``scheme:`` entry is not a scheme's old name (a string)."""
    if isinstance(entry, str):
        by_name = {config.name: config for config in SCHEME_CONFIGS}
        name = entry
        if diagram == "arm_ibvs" and name == "hybrid_25d":
            name = "hybrid_25d_homography"  # What the arm's hybrid_25d was.
        tag = by_name[name].__name__ if name in by_name else "IbvsPoints"
        raise ValueError(f"{where}: scheme: give a tagged scheme config, e.g. "
                         f"'scheme: !{tag} {{}}', not the name {entry!r}")
