"""Running a chunk of a campaign's runs: each run's scenario (the base with its
variant, fault level, generated faults, start pose and noise seed), then the
Drake loop of its diagram (``diagram``) or the batched free-camera engine
(``batched``), one row per run whatever happens to it."""

import copy
import dataclasses
import functools
import importlib
import math
import time

import numpy as np
from pydrake.common.schema import Transform
from pydrake.math import RigidTransform

from drake_vs.campaigns.rows import MEASURED, failed_row, row_from_run
from drake_vs.campaigns.sampling import (
    apply_overrides,
    draw_faults,
    draw_start,
    noise_seed,
    start_pose,
)

__all__ = ["Unreachable", "check_campaign_scenarios", "crashed_chunk", "run_chunk",
           "run_scenario"]

BASE_VARIANT = "base"
NO_FAULT = "none"


class Unreachable(ValueError):
    """The arm cannot put its camera at a run's start pose."""


@functools.lru_cache(maxsize=4)
def _diagram(diagram):
    from drake_vs.diagrams import DIAGRAMS

    return importlib.import_module(DIAGRAMS[diagram])


@functools.lru_cache(maxsize=4)
def _base(scenario_path, diagram):
    return _diagram(diagram).load_scenario(filename=scenario_path)


@functools.lru_cache(maxsize=4)
def _arm_station(X_WO_matrix):
    """A kinematic station for the camera IK (one per worker and plate pose)."""
    from pydrake.systems.framework import DiagramBuilder

    from drake_vs.scenes.arm import VIPER850_Q_READY
    from drake_vs.scenes.arm_station import AddArmStation

    return AddArmStation(DiagramBuilder(), X_WO=RigidTransform(np.array(X_WO_matrix)),
                         q_initial=VIPER850_Q_READY)


def _overrides(campaign, spec):
    variant = campaign.variants[spec.variant] if campaign.variants else None
    level = campaign.faults[spec.fault] if campaign.faults else None
    return variant, level


def _arm_start(scenario, X_CsO):
    """q_initial for the camera at ᶜˢX_O, by the camera IK from the base's
    q_initial; Unreachable if it does not converge or leaves the joint range."""
    from drake_vs.scenes.arm import VIPER850_POSITION_LOWER, VIPER850_POSITION_UPPER
    from drake_vs.scenes.camera_ik import solve_camera_ik

    X_WO = scenario.X_WO.GetDeterministicValue().GetAsMatrix4()
    station = _arm_station(tuple(map(tuple, X_WO)))
    try:
        q = solve_camera_ik(station.plant, station.arm, station.camera_frame,
                            station.plate_frame, RigidTransform(X_CsO),
                            scenario.q_initial)
    except ValueError as e:
        raise Unreachable(str(e)) from None
    # Turns of a revolute joint are equivalent: take the one inside the range.
    lower, upper = np.array(VIPER850_POSITION_LOWER), np.array(VIPER850_POSITION_UPPER)
    q = np.where(q > upper, q - 2 * math.pi * np.ceil((q - upper) / (2 * math.pi)), q)
    q = np.where(q < lower, q + 2 * math.pi * np.ceil((lower - q) / (2 * math.pi)), q)
    if np.any(q < lower) or np.any(q > upper):
        raise Unreachable("the start pose needs a joint outside its range")
    return [float(v) for v in q]


def _overridden(campaign, spec):
    """A copy of the base scenario with the run's variant, fault level and
    generated faults applied (in that order)."""
    scenario = copy.deepcopy(_base(campaign.scenario_path, campaign.diagram))
    variant, level = _overrides(campaign, spec)
    if variant is not None:
        scenario = apply_overrides(scenario, variant.overrides, f"variants[{spec.variant}]")
    if level is not None:
        where = f"faults[{spec.fault}]"
        scenario = apply_overrides(scenario, level.overrides, where)
        generated = draw_faults(campaign.seed, spec.start_id, level)
        scenario = apply_overrides(scenario, list(generated.items()), where)
    return scenario


def run_scenario(campaign, spec):
    """The scenario of run ``spec`` and its drawn start parameters. Raises
    ValueError for an override the scenario refuses, Unreachable for an arm start
    beyond the IK."""
    scenario = _overridden(campaign, spec)
    params = draw_start(campaign, spec.start_id)
    seed = noise_seed(campaign.seed, spec.start_id)
    changes = {}
    # A noise seed only where noise is drawn: the batched engine runs together
    # scenarios that differ in their start and gain only.
    if getattr(scenario, "feature_noise_px", 0.0) > 0.0 and hasattr(scenario, "noise_seed"):
        changes["noise_seed"] = seed
    if dataclasses.is_dataclass(getattr(scenario, "faults", None)) and hasattr(
            scenario.faults, "noise_seed"):
        changes["faults"] = dataclasses.replace(scenario.faults, noise_seed=seed)
    if not campaign.start.is_base:
        X_CdO = scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4()
        if campaign.diagram == "free_camera":
            X_CsO = start_pose(params, X_CdO, scenario.target_points,
                               distance_is_factor=campaign.start.distance_is_factor)
            changes["X_CO_initial"] = Transform(RigidTransform(X_CsO))
        elif campaign.diagram == "arm_ibvs":
            from drake_vs.scenes.arm import TARGET_POINTS_O

            X_CsO = start_pose(params, X_CdO, TARGET_POINTS_O,
                               distance_is_factor=campaign.start.distance_is_factor)
            changes["q_initial"] = _arm_start(scenario, X_CsO)
        else:
            raise ValueError(f"start: drawing starts is for free_camera and arm_ibvs, "
                             f"not {campaign.diagram}")
    if changes:
        scenario = dataclasses.replace(scenario, **changes)
    return scenario, params, seed


def _label(campaign, spec, params, seed):
    variant, level = _overrides(campaign, spec)
    return {"run_id": spec.run_id, "start_id": spec.start_id, "seed": seed,
            "variant": variant.name if variant else BASE_VARIANT,
            "fault": level.name if level else NO_FAULT,
            **{k: (math.nan if v is None else v) for k, v in params.items()}}


def _prepare(campaign, spec):
    """(scenario or None, row so far): a run that cannot start is a row already:
    ``unreachable`` (an arm start beyond the camera IK), ``refused`` (a scenario
    its diagram refuses, e.g. the target not all in view at the start) or
    ``crashed``."""
    params, seed = draw_start(campaign, spec.start_id), noise_seed(campaign.seed,
                                                                     spec.start_id)
    try:
        scenario, params, seed = run_scenario(campaign, spec)
        _diagram(campaign.diagram).resolve(scenario)
        return scenario, _label(campaign, spec, params, seed)
    except Unreachable as e:
        return None, {**_label(campaign, spec, params, seed), **failed_row("unreachable", e)}
    except ValueError as e:
        return None, {**_label(campaign, spec, params, seed), **failed_row("refused", e)}
    except Exception as e:  # noqa: BLE001 — a crash is a row, never lost.
        return None, {**_label(campaign, spec, params, seed), **failed_row("crashed", e)}


def _diagram_row(campaign, scenario, label):
    module = _diagram(campaign.diagram)
    start = time.perf_counter()
    try:
        built = module.build(scenario)
    except ValueError as e:  # E.g. the arm's goal not taught: refused, not crashed.
        return {**label, **failed_row("refused", e), "wall_s": time.perf_counter() - start}
    except Exception as e:  # noqa: BLE001 — a crash is a row, never lost.
        return {**label, **failed_row("crashed", e), "wall_s": time.perf_counter() - start}
    try:
        result = module.simulate(scenario, built=built)
    except Exception as e:  # noqa: BLE001 — a crash is a row, never lost.
        return {**label, **failed_row("crashed", e), "wall_s": time.perf_counter() - start}
    if result.summary["status"] == "interrupted":
        # The runner keeps a Ctrl-C'd run's samples; the campaign stops instead,
        # and a resume runs the whole chunk again.
        raise KeyboardInterrupt
    try:
        row = row_from_run(result, built)
    except Exception as e:  # noqa: BLE001 — a crash is a row, never lost.
        row = failed_row("crashed", e)
    return {**label, **row, "wall_s": time.perf_counter() - start}


def _batched_rows(prepared):
    """The batched engine on the prepared runs of a chunk, one call per variant
    and fault level in it, so that its batches are the chunk's whatever the
    backend."""
    rows, groups = {}, {}
    for scenario, label in prepared:
        if scenario is None:
            rows[label["run_id"]] = label
        else:
            groups.setdefault((label["variant"], label["fault"]), []).append(
                (scenario, label))
    for group in groups.values():
        for row in _batched_group(group):
            rows[row["run_id"]] = row
    return [rows[label["run_id"]] for _, label in prepared]


def _batched_group(ready):
    start = time.perf_counter()
    try:
        from drake_vs.batch import simulate_summaries

        summaries = simulate_summaries([scenario for scenario, _ in ready], workers=1)
        measured = [{name: summary.get(name, math.nan) for name in MEASURED}
                    | {"message": str(summary.get("message") or "").splitlines()[0]
                       if summary.get("message") else ""} for summary in summaries]
    except KeyboardInterrupt:
        raise
    except Exception as e:  # noqa: BLE001 — a crash is a row, never lost.
        measured = [failed_row("crashed", e)] * len(ready)
    wall = (time.perf_counter() - start) / max(1, len(ready))
    return [{**label, **row, "wall_s": wall} for (_, label), row in zip(ready, measured)]


def run_chunk(campaign, specs):
    """The rows of the RunSpecs ``specs`` (a chunk), in their order."""
    prepared = [_prepare(campaign, spec) for spec in specs]
    if campaign.engine == "batched":
        return _batched_rows(prepared)
    return [label if scenario is None else _diagram_row(campaign, scenario, label)
            for scenario, label in prepared]


def crashed_chunk(campaign, specs, error):
    """The rows of a chunk whose task failed as a whole: ``crashed`` each."""
    return [{**_label(campaign, spec, draw_start(campaign, spec.start_id),
                      noise_seed(campaign.seed, spec.start_id)),
             **failed_row("crashed", error), "wall_s": math.nan} for spec in specs]


def check_campaign_scenarios(campaign):
    """Resolves the base with every variant × fault level (and its generated
    faults, for the first start), so that a bad override is refused at build
    time naming the entry and field. Raises ValueError."""
    from drake_vs.campaigns.sampling import RunSpec

    module = _diagram(campaign.diagram)
    for v in range(max(1, len(campaign.variants))):
        for f in range(max(1, len(campaign.faults))):
            spec = RunSpec(0, 0, v, f)
            variant, level = _overrides(campaign, spec)
            where = (f"faults[{f}] ({level.name})" if level else
                     f"variants[{v}] ({variant.name})" if variant else "scenario")
            scenario = _overridden(campaign, spec)
            try:
                module.resolve(scenario)
                if campaign.engine == "batched":
                    try:
                        from drake_vs.batch import resolve_batch
                    except ImportError as e:
                        raise ValueError(f"engine: 'batched' needs drake_vs.batch, "
                                         f"which does not import here ({e})") from None
                    resolve_batch([scenario])
            except ValueError as e:
                raise ValueError(f"{where}: {e}") from None
