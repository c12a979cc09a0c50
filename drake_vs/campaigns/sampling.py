"""A campaign's runs: their seeds, the start parameters drawn (or the grid
points), the start pose they give relative to the desired one, the generated
faults, and the base scenario with a run's overrides applied by dotted path."""

import copy
import dataclasses
import itertools
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform

from drake_vs.campaigns.config import START_BOUNDS
from drake_vs.spatial import homogeneous, rotation_from_theta_u

__all__ = ["RunSpec", "apply_overrides", "draw_faults", "draw_start", "plan_runs",
           "noise_seed", "run_seeds", "start_pose", "start_count"]

START_COLUMNS = tuple(START_BOUNDS)
# A parameter not given: no turn, no offset, the desired distance (a factor 1).
_UNSET = {"roll_deg": 0.0, "tilt_deg": 0.0, "tilt_direction_deg": 0.0, "distance": None,
          "lateral_m": 0.0, "lateral_direction_deg": 0.0}


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One row: ``run_id`` (its place in rows.csv), the start it draws
    (``start_id``, whose seed it uses), and the variant and fault level indices."""

    run_id: int
    start_id: int
    variant: int
    fault: int


def start_count(campaign):
    """How many starts: ``runs``, or the grid's points."""
    if not campaign.grid:
        return campaign.runs
    return math.prod(max(1, len(getattr(campaign.start, name))) for name in START_COLUMNS)


def plan_runs(campaign):
    """Every RunSpec, by run_id: variant-major, then fault level, then start (so
    that a chunk holds one variant and level, which the batched engine runs
    together)."""
    starts = start_count(campaign)
    faults = max(1, len(campaign.faults))
    specs = []
    for v in range(max(1, len(campaign.variants))):
        for f in range(faults):
            offset = (v * faults + f) * starts
            specs.extend(RunSpec(offset + i, i, v, f) for i in range(starts))
    return specs


def run_seeds(campaign_seed, start_id):
    """The start's, the faults' and the noise's SeedSequences: all from
    SeedSequence([campaign_seed, start_id]), so that a row does not depend on the
    order, chunking, worker count or backend that ran it."""
    return np.random.SeedSequence([campaign_seed, start_id]).spawn(3)


def draw_start(campaign, start_id):
    """The start parameters of ``start_id`` (a dict by START_COLUMNS; distance None
    for the desired one). Random: one uniform draw per parameter whether or not
    it varies, so adding a range leaves the other draws unchanged."""
    start = campaign.start
    if campaign.grid:
        axes = [getattr(start, name) or [_UNSET[name]] for name in START_COLUMNS]
        point = next(itertools.islice(itertools.product(*axes), start_id, None))
        return dict(zip(START_COLUMNS, point))
    u = np.random.default_rng(run_seeds(campaign.seed, start_id)[0]).random(
        len(START_COLUMNS))
    values = {}
    for name, u_i in zip(START_COLUMNS, u):
        bounds = getattr(start, name)
        if not bounds:
            values[name] = _UNSET[name]
        else:
            lo, hi = bounds[0], bounds[-1]
            values[name] = float(lo + u_i * (hi - lo))
    return values


def start_pose(params, X_CdO, p_OP, *, distance_is_factor=True):
    """The start ᶜˢX_O (4×4) of ``params`` (draw_start) relative to the desired
    ᶜᵈX_O: the camera turned by roll about its optical axis, then tilted about an
    image-plane axis, both about the target centre, which it sees at the depth
    ``distance`` (or that factor of its desired depth) and ``lateral_m`` off the
    optical axis (34.2.3–34.2.4's test cases)."""
    X_CdO = np.asarray(X_CdO, dtype=float)
    p_Oc = np.mean(np.asarray(p_OP, dtype=float), axis=0)
    Z_desired = (X_CdO[:3, :3] @ p_Oc + X_CdO[:3, 3])[2]
    distance = params["distance"]
    if distance is None:
        Z = Z_desired
    else:
        Z = distance * Z_desired if distance_is_factor else distance
    phi = math.radians(params["tilt_direction_deg"])
    R_tilt = rotation_from_theta_u(math.radians(params["tilt_deg"])
                                   * np.array([math.cos(phi), math.sin(phi), 0.0]))
    R_roll = rotation_from_theta_u([0.0, 0.0, math.radians(params["roll_deg"])])
    R_CdCs = R_tilt @ R_roll
    psi = math.radians(params["lateral_direction_deg"])
    p_Csc = np.array([params["lateral_m"] * math.cos(psi),
                      params["lateral_m"] * math.sin(psi), Z])
    R_CsO = R_CdCs.T @ X_CdO[:3, :3]
    return homogeneous(R_CsO, p_Csc - R_CsO @ p_Oc)


def draw_faults(campaign_seed, start_id, level):
    """The generated faults of a fault level for this start: ``camera_mount.error``
    (a Transform of the level's translation [mm] and rotation [deg] sizes in
    directions drawn uniformly on the sphere) and ``intrinsics_error`` (± the
    level's fraction, the sign drawn); the same directions at every level of a
    start, so that levels differ only in size. Returns {dotted path: value}."""
    rng = np.random.default_rng(run_seeds(campaign_seed, start_id)[1])
    directions = rng.standard_normal((2, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    sign = 1.0 if rng.random() < 0.5 else -1.0
    faults = {}
    if level.camera_mount_error_mm > 0 or level.camera_mount_error_deg > 0:
        theta_u = math.radians(level.camera_mount_error_deg) * directions[1]
        faults["camera_mount.error"] = Transform(RigidTransform(homogeneous(
            rotation_from_theta_u(theta_u), 1e-3 * level.camera_mount_error_mm
            * directions[0])))
    if level.intrinsics_error > 0:
        faults["intrinsics_error"] = sign * level.intrinsics_error
    return faults


def noise_seed(campaign_seed, start_id):
    """A scenario noise_seed (in [0, 2⁶³)) from the run's seed."""
    state = run_seeds(campaign_seed, start_id)[2].generate_state(1, np.uint64)[0]
    return int(state >> np.uint64(1))


def _walk(scenario, path, where):
    names = path.split(".")
    chain = [scenario]
    for name in names[:-1]:
        if not hasattr(chain[-1], name) or not dataclasses.is_dataclass(
                getattr(chain[-1], name)):
            raise ValueError(f"{where}: {path}: {name!r} is not a field with fields "
                             f"of {type(chain[-1]).__name__}")
        chain.append(getattr(chain[-1], name))
    if not dataclasses.is_dataclass(chain[-1]) or names[-1] not in {
            f.name for f in dataclasses.fields(chain[-1])}:
        raise ValueError(f"{where}: {path}: no field {names[-1]!r} in "
                         f"{type(chain[-1]).__name__}")
    return names, chain


def _set_path(scenario, names, chain, value):
    """``scenario`` with the field at ``names`` replaced (copies along the chain)."""
    for name, parent in zip(reversed(names), reversed(chain)):
        value = dataclasses.replace(parent, **{name: value})
    return value


def apply_overrides(scenario, overrides, where):
    """A copy of ``scenario`` with each (dotted path, YAML text ``leaf: …``) of
    ``overrides`` (config.Variant.overrides) loaded into the field it names by
    yaml_load_typed (so a tag such as ``!Adaptive {…}`` picks its class), or a
    plain value for the generated faults. The diagram's build re-validates."""
    scenario = copy.deepcopy(scenario)
    for path, text in overrides:
        names, chain = _walk(scenario, path, where)
        parent = chain[-1]
        if isinstance(text, str):
            try:
                loaded = yaml_load_typed(schema=type(parent), data=text,
                                         defaults=parent)
            except RuntimeError as e:
                raise ValueError(f"{where}: {path}: {str(e).splitlines()[0]}") from None
            value = getattr(loaded, names[-1])
        else:
            value = text
        scenario = _set_path(scenario, names, chain, value)
    return scenario
