"""A campaign's config: the base scenario, the start-pose distribution (34.2.4's
convergence neighbourhood in the parameters of 34.2: the turn about and off the
optical axis, the distance, the lateral offset), the variants and fault levels,
and loading it from YAML with one-line errors naming the field."""

import dataclasses
import pathlib

import yaml
from pydrake.common.yaml import yaml_load_file, yaml_load_typed

from drake_vs.checks import check_choice, check_finite, check_integer, check_range
from drake_vs.loops.yaml_checks import check_unique_keys, yaml_error_text

__all__ = ["ENGINES", "Campaign", "FaultLevel", "StartDistribution", "Variant",
           "load_campaign"]

ENGINES = ("batched", "diagram")
# A chunk is one task for a worker: large enough that the batched engine's
# vectorisation pays and a process start (~2 s for pydrake) is amortised, small
# enough that an interrupted campaign loses little.
DEFAULT_CHUNK_SIZE = {"batched": 500, "diagram": 4}
MAX_RUNS = 10**7
# The diagrams whose start a campaign draws: the free camera's X_CO_initial, the
# eye-in-hand arm's q_initial (by the camera IK).
STARTS_FOR = ("free_camera", "arm_ibvs")
# The start parameters and their bounds (uniform ranges or grid values): turns
# within a full turn either way; a tilt below 89°, beyond which the target plane
# is seen edge-on; a distance (factor or depth [m]) in (0, 100], and a lateral
# offset up to 10 m, beyond which no shipped camera sees the target.
START_BOUNDS = {
    "roll_deg": (-360.0, 360.0), "tilt_deg": (0.0, 89.0),
    "tilt_direction_deg": (-360.0, 360.0), "distance": (1e-3, 100.0),
    "lateral_m": (0.0, 10.0), "lateral_direction_deg": (-360.0, 360.0)}


@dataclasses.dataclass
class StartDistribution:
    """The start camera pose Cs relative to the desired one Cd, each parameter a
    uniform range [lo, hi] (random campaigns; [v] fixes it) or a list of values
    (``grid: true``); [] keeps the parameter at zero (and all empty: the base
    scenario's own start).

    ``roll_deg``: rotation about the optical axis; ``tilt_deg``: rotation off it,
    about the image-plane axis at ``tilt_direction_deg`` from x_C, through the
    target centre; ``distance``: the start depth of the target centre [m], or a
    factor of the desired one with ``distance_is_factor``; ``lateral_m``: the
    target centre's offset from the optical axis, at ``lateral_direction_deg``.
    """

    roll_deg: list[float] = dataclasses.field(default_factory=list)
    tilt_deg: list[float] = dataclasses.field(default_factory=list)
    tilt_direction_deg: list[float] = dataclasses.field(default_factory=list)
    distance: list[float] = dataclasses.field(default_factory=list)
    distance_is_factor: bool = True
    lateral_m: list[float] = dataclasses.field(default_factory=list)
    lateral_direction_deg: list[float] = dataclasses.field(default_factory=list)

    @property
    def is_base(self):
        """No parameter given: every run starts where the base scenario does."""
        return not any(getattr(self, name) for name in START_BOUNDS)

    def Validate(self, prefix, grid):
        for name, (lo, hi) in START_BOUNDS.items():
            values = getattr(self, name)
            field = f"{prefix}.{name}"
            for i, value in enumerate(values):
                check_range(f"{field}[{i}]", value, at_least=lo, at_most=hi)
            if not grid and len(values) > 2:
                raise ValueError(f"{field}: expected a range [lo, hi] or [value], got "
                                 f"{len(values)} values (grid values need grid: true)")
            if not grid and len(values) == 2 and not values[0] <= values[1]:
                raise ValueError(f"{field}: expected lo ≤ hi, got {values}")


@dataclasses.dataclass
class Variant:
    """A named set of overrides of the base scenario's fields (``set:``, dotted
    paths, kept as (path, YAML text ``leaf: value``) in ``overrides``)."""

    name: str = ""
    overrides: list = dataclasses.field(default_factory=list)  # [(path, yaml text)]


@dataclasses.dataclass
class FaultLevel(Variant):
    """A fault level: overrides, plus ``camera_mount_error_mm`` /
    ``camera_mount_error_deg`` (``camera_mount.error`` of that size, its directions
    drawn from the run's seed) and ``intrinsics_error`` (± that fraction, the sign
    drawn)."""

    camera_mount_error_mm: float = 0.0
    camera_mount_error_deg: float = 0.0
    intrinsics_error: float = 0.0


@dataclasses.dataclass
class Campaign:
    """A campaign: ``runs`` starts drawn from ``start`` (or its grid, with
    ``grid: true``), each run once per variant and fault level, with ``engine``
    on the ``scenario`` base; run i's draws come from SeedSequence([seed, i]).
    ``chunk_size`` runs make one task (0: DEFAULT_CHUNK_SIZE of the engine)."""

    name: str = ""
    scenario: str = ""
    engine: str = "diagram"
    seed: int = 0
    runs: int = 0
    grid: bool = False
    chunk_size: int = 0
    start: StartDistribution = dataclasses.field(default_factory=StartDistribution)
    variants: list[Variant] = dataclasses.field(default_factory=list)
    faults: list[FaultLevel] = dataclasses.field(default_factory=list)
    # Resolved by load_campaign: the base scenario's file and diagram.
    scenario_path: str = ""
    diagram: str = ""


_TOP = [f.name for f in dataclasses.fields(Campaign)][:10]
_ENTRY = {"variants": ("name", "set"),
          "faults": ("name", "set", "camera_mount_error_mm", "camera_mount_error_deg",
                     "intrinsics_error")}


def _resolve_scenario(path, where):
    """The base scenario file: relative to the campaign file, else in the
    installed drake_vs.diagrams package (a campaign named as its base scenario
    is not its own base)."""
    import drake_vs.diagrams

    for folder in (pathlib.Path(where).parent, pathlib.Path(drake_vs.diagrams.__file__).parent):
        candidate = folder / path
        if candidate.is_file() and candidate.resolve() != pathlib.Path(where).resolve():
            return candidate.resolve()
    raise ValueError(f"scenario: {path!r} is neither next to the campaign nor a "
                     f"shipped scenario")


def _entries(node, key):
    """The ``set:`` overrides of each entry of the ``key`` list, as (path, YAML text)."""
    result = []
    for i, entry in enumerate(node.value if isinstance(node, yaml.SequenceNode) else []):
        overrides = []
        for k, v in entry.value if isinstance(entry, yaml.MappingNode) else []:
            if k.value not in _ENTRY[key]:
                raise ValueError(f"{key}[{i}].{k.value}: unknown field (expected one of "
                                 f"{', '.join(_ENTRY[key])})")
            if k.value == "set":
                if not isinstance(v, yaml.MappingNode):
                    raise ValueError(f"{key}[{i}].set: expected a mapping of dotted "
                                     f"field paths to values")
                for path, value in v.value:
                    leaf = yaml.ScalarNode("tag:yaml.org,2002:str",
                                           str(path.value).split(".")[-1])
                    text = yaml.serialize(yaml.MappingNode("tag:yaml.org,2002:map",
                                                           [(leaf, value)]))
                    overrides.append((str(path.value), text))
        result.append(overrides)
    return result


def load_campaign(filename):
    """Loads and checks a campaign YAML; returns a Campaign. Raises a one-line
    ValueError starting with the file and naming the field."""
    try:
        with open(filename) as f:
            text = f.read()
    except OSError as e:
        raise ValueError(f"{filename}: {e.strerror}") from None
    try:
        check_unique_keys(text)
        root = yaml.compose(text)
        if not isinstance(root, yaml.MappingNode):
            raise ValueError("expected a mapping of the campaign's fields")
        nodes = {k.value: v for k, v in root.value}
        for key in nodes:
            if key not in _TOP:
                raise ValueError(f"{key}: unknown field (expected one of "
                                 f"{', '.join(_TOP)})")
        start = nodes.get("start")
        if isinstance(start, yaml.MappingNode):
            fields = [f.name for f in dataclasses.fields(StartDistribution)]
            for k, _ in start.value:
                if k.value not in fields:
                    raise ValueError(f"start.{k.value}: unknown field (expected one of "
                                     f"{', '.join(fields)})")
        sets = {key: _entries(nodes.get(key), key) for key in _ENTRY}
        campaign = yaml_load_typed(schema=Campaign, data=text,
                                   allow_yaml_with_no_schema=True)
    except yaml.YAMLError as e:
        raise ValueError(yaml_error_text(filename, e)) from None
    except (ValueError, RuntimeError) as e:
        raise ValueError(f"{filename}: {str(e).splitlines()[0]}") from None
    for key in _ENTRY:
        for entry, overrides in zip(getattr(campaign, key), sets[key]):
            entry.overrides = overrides
    try:
        _validate(campaign, filename)
    except ValueError as e:
        raise ValueError(f"{filename}: {e}") from None
    return campaign


def _validate(campaign, filename):
    from drake_vs.diagrams import DIAGRAMS

    if not isinstance(campaign.name, str) or not campaign.name:
        raise ValueError("name: expected a non-empty name")
    check_choice("engine", campaign.engine, ENGINES)
    check_integer("seed", campaign.seed, minimum=0, maximum=2**63 - 1)
    if not isinstance(campaign.scenario, str) or not campaign.scenario:
        raise ValueError("scenario: expected the path of a scenario YAML")
    campaign.scenario_path = str(_resolve_scenario(campaign.scenario, filename))
    raw = yaml_load_file(campaign.scenario_path) or {}
    campaign.diagram = raw.get("diagram") if isinstance(raw, dict) else None
    if campaign.diagram not in DIAGRAMS:
        raise ValueError(f"scenario: its field 'diagram' must be one of "
                         f"{sorted(DIAGRAMS)}, got {campaign.diagram!r}")
    if campaign.engine == "batched" and campaign.diagram != "free_camera":
        raise ValueError(f"engine: 'batched' runs free_camera scenarios only, the base "
                         f"is {campaign.diagram}")
    campaign.start.Validate("start", campaign.grid)
    if not campaign.start.is_base and campaign.diagram not in STARTS_FOR:
        raise ValueError(f"start: drawn starts are for {' and '.join(STARTS_FOR)} "
                         f"scenarios, the base is {campaign.diagram}")
    if campaign.grid:
        if campaign.runs != 0:
            raise ValueError("runs: a grid campaign has one run per grid point; "
                             "leave runs out")
        if campaign.start.is_base:
            raise ValueError("grid: true needs grid values in start")
    else:
        check_integer("runs", campaign.runs, minimum=1, maximum=MAX_RUNS)
    if campaign.chunk_size == 0:
        campaign.chunk_size = DEFAULT_CHUNK_SIZE[campaign.engine]
    check_integer("chunk_size", campaign.chunk_size, minimum=1, maximum=100_000)
    for key in _ENTRY:
        names = [entry.name for entry in getattr(campaign, key)]
        for i, name in enumerate(names):
            if not isinstance(name, str) or not name:
                raise ValueError(f"{key}[{i}].name: expected a non-empty name")
            if name in names[:i]:
                raise ValueError(f"{key}[{i}].name: {name!r} given twice")
    for i, level in enumerate(campaign.faults):
        for name, hi in (("camera_mount_error_mm", 100.0), ("camera_mount_error_deg", 45.0),
                         ("intrinsics_error", 0.49)):
            value = getattr(level, name)
            check_finite(f"faults[{i}].{name}", value)
            check_range(f"faults[{i}].{name}", value, at_least=0.0, at_most=hi)
