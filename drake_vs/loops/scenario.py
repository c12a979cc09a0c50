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
from drake_vs.loops.scheme_configs import SCHEME_CONFIGS, IbvsPoints, SchemeConfig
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
        name = "gain.gain_at_zero" if isinstance(self.gain, Adaptive) else "gain"
        gains = {name: largest_gain(self.gain)} | {f"scheme.{name}": getattr(self.scheme, name)
                                       for name in getattr(self.scheme, "gain_fields", ())}
        for name, gain in gains.items():
            if not gain * period < 2.0:
                raise ValueError(
                    f"{name}: must be < 2/period = {2.0 / period:.4g}, got {gain:g}: at "
                    f"λ·period = {gain * period:.3g} ≥ 2 the sampled loop "
                    f"e_(k+1) = (1 − λ·period) e_k diverges")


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
