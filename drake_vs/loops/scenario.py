"""What every closed-loop scenario shares: the servo settings, the scheme config,
loading from YAML (with the fields that moved named), and the start/goal checks."""

import dataclasses

import yaml
from pydrake.common.yaml import yaml_load_data, yaml_load_file, yaml_load_typed

from drake_vs.checks import check_integer, check_non_negative, check_positive
from drake_vs.features.points import project_points
from drake_vs.loops.scheme_configs import SCHEME_CONFIGS, IbvsPoints, SchemeConfig

__all__ = [
    "ServoSettings",
    "check_points_visible",
    "depth_limit",
    "load_scenario_file",
    "yaml_error_text",
]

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
    law's gain λ and sampling ``period`` [s] are shared by every scheme. A run stops
    when ‖e‖ < ``stop_error`` (``converged``), after ``max_steps`` samples
    (``max_steps``), when a feature is lost (``features_lost``) or when a depth
    exceeds ``divergence_depth_ratio`` × the largest initial or desired depth, or
    a value stops being finite (``diverged``).
    """

    diagram: str = ""
    scheme: SchemeConfig = dataclasses.field(default_factory=IbvsPoints)
    gain: float = 0.5
    period: float = 0.04
    max_steps: int = 1000
    stop_error: float = 1e-6
    divergence_depth_ratio: float = 20.0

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
        check_positive("gain", self.gain)
        check_positive("period", self.period)
        check_positive("divergence_depth_ratio", self.divergence_depth_ratio)
        check_integer("max_steps", self.max_steps, minimum=1)
        check_non_negative("stop_error", self.stop_error)
        if not isinstance(self.scheme, SCHEME_CONFIGS):
            raise ValueError(f"scheme: expected a scheme config (one of "
                             f"{', '.join(c.__name__ for c in SCHEME_CONFIGS)}), got "
                             f"{self.scheme!r}")
        self.scheme.Validate("scheme")


def yaml_error_text(where, error):
    """One line for a YAML parser's (multi-line) error: where, the line, what."""
    mark = getattr(error, "problem_mark", None)
    problem = getattr(error, "problem", None) or str(error).splitlines()[0]
    line = f" line {mark.line + 1}:" if mark is not None else ""
    return f"{where}:{line} {problem}"


def load_scenario_file(schema, *, filename=None, data=None):
    """Loads ``schema`` (a ServoSettings dataclass) from a YAML file or string with
    ``yaml_load_typed``; a field that moved into the scheme config is refused with
    where it lives now."""
    if (filename is None) == (data is None):
        raise ValueError("give exactly one of filename= or data=")
    where = filename if filename is not None else "scenario"
    try:
        raw = (yaml_load_file(str(filename)) if filename is not None
               else yaml_load_data(data))
    except yaml.YAMLError as e:
        raise ValueError(yaml_error_text(where, e)) from None
    if isinstance(raw, dict):
        for name, example in _MOVED_TO_SCHEME.items():
            if name in raw:
                raise ValueError(f"{where}: field '{name}' now lives in the scheme "
                                 f"config, e.g. {example}")
        _check_scheme_entry(where, raw.get("scheme"), raw.get("diagram"))
    try:
        if filename is not None:
            return yaml_load_typed(schema=schema, filename=str(filename))
        return yaml_load_typed(schema=schema, data=data)
    except RuntimeError as e:
        raise ValueError(f"{where}: {e}") from None


def _check_scheme_entry(where, entry, diagram):
    """The raw YAML ``scheme:`` entry: a tagged mapping of a known config's fields."""
    by_name = {config.name: config for config in SCHEME_CONFIGS}
    if isinstance(entry, str):
        name = entry
        if diagram == "arm_ibvs" and name == "hybrid_25d":
            name = "hybrid_25d_homography"  # What the arm's hybrid_25d was.
        tag = by_name[name].__name__ if name in by_name else "IbvsPoints"
        raise ValueError(f"{where}: scheme: give a tagged scheme config, e.g. "
                         f"'scheme: !{tag} {{}}', not the name {entry!r}")
    if not isinstance(entry, dict) or "_tag" not in entry:
        return  # Missing (the default), or an error yaml_load_typed will name.
    by_tag = {f"!{config.__name__}": config for config in SCHEME_CONFIGS}
    config = by_tag.get(entry["_tag"])
    if config is None:
        raise ValueError(f"{where}: scheme: unknown tag {entry['_tag']}; expected one "
                         f"of {', '.join(by_tag)}")
    fields = [f.name for f in dataclasses.fields(config)]
    for key in entry:
        if key != "_tag" and key not in fields:
            raise ValueError(f"{where}: scheme.{key}: {entry['_tag']} has no field "
                             f"{key!r} (its fields: {', '.join(fields) or 'none'})")


def check_points_visible(name, X_CO, p_OP, camera):
    """Raises unless every target point is in front of the camera and in the image."""
    s, Z = project_points(X_CO, p_OP)
    for i, z in enumerate(Z):
        if not z > 0.0:
            raise ValueError(
                f"{name}: target point {i} is behind the camera (Z = {z:.4g} m)")
    inside = camera.contains_normalized(s.reshape(-1, 2))
    for i, ok in enumerate(inside):
        if not ok:
            raise ValueError(
                f"{name}: target point {i} falls outside the "
                f"{camera.width}×{camera.height} image")


def depth_limit(settings, *depths):
    """The depth above which a run counts as ``diverged``."""
    return settings.divergence_depth_ratio * max(float(max(d)) for d in depths)

