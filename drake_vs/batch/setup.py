"""What a batch of free-camera scenarios shares, and what each has of its own:
checked once, before any step (a one-line ValueError naming the field)."""

import dataclasses

import numpy as np

from drake_vs.control.law import AdaptiveGain
from drake_vs.loops import scheme_configs as configs
from drake_vs.loops.law_configs import Proportional, law_gain
from drake_vs.loops.ports import Goal
from drake_vs.loops.scene_checks import depth_limit
from drake_vs.loops.target_configs import Fixed
from drake_vs.loops.tracking_configs import NoCompensation

__all__ = ["BATCH_SCHEMES", "BatchSetup", "resolve_batch"]

# The schemes the batched engine runs: those whose L̂ is analytic and whose law is
# the standard v = −λ L̂⁺ e (34.5).
BATCH_SCHEMES = (configs.IbvsPoints, configs.PbvsCto, configs.PbvsCstarTc,
                 configs.Hybrid25d, configs.HybridTcXg, configs.IbvsPolar,
                 configs.IbvsSpherical)
# The fields in which the scenarios of a batch may differ.
PER_SCENARIO_FIELDS = ("X_CO_initial", "X_WC_initial", "gain")


@dataclasses.dataclass
class BatchSetup:
    """A batch resolved: what its scenarios share (the first's scheme, period,
    max_steps, stop_error, local_minimum, speed limits, divergence ratio, its
    free-camera Setup and Goal: s*, Z*, X_CdO, the target model), and per
    scenario (leading axis N) X_WC(0) and X_WO as 4×4, the gain's (λ0, λ∞, λ'0)
    (λ0 = λ∞ for a constant λ) and the depth above which the run diverges.
    Plain values only, so that a part of it can go to a worker process."""

    scheme: object
    period: float
    max_steps: int
    stop_error: float
    local_minimum: object
    max_linear_speed: float
    max_angular_speed: float
    divergence_depth_ratio: float
    setup: object
    goal: Goal
    X_WC_initial: np.ndarray
    X_WO: np.ndarray
    gain: np.ndarray
    depth_limit: np.ndarray

    @property
    def size(self):
        return len(self.X_WO)

    def part(self, indices):
        """The batch of the scenarios ``indices`` alone."""
        return dataclasses.replace(self, X_WC_initial=self.X_WC_initial[indices],
                                   X_WO=self.X_WO[indices], gain=self.gain[indices],
                                   depth_limit=self.depth_limit[indices])


def _refuse_unsupported(scenario):
    """Raises for what the batched engine does not run, naming the field."""
    scheme = scenario.scheme
    if not isinstance(scheme, BATCH_SCHEMES):
        raise ValueError(f"scheme: the batched engine runs "
                         f"{', '.join(c.__name__ for c in BATCH_SCHEMES)}; got "
                         f"{type(scheme).__name__}")
    if getattr(scheme, "interaction", "current") in configs.NUMERICAL_MODES:
        raise ValueError(f"scheme.interaction: the batched engine takes an analytic L̂ "
                         f"(current, desired, mean), got {scheme.interaction!r}")
    if getattr(scheme, "planned_duration", 0.0) > 0.0:
        raise ValueError("scheme.planned_duration: the batched engine servoes on a "
                         "fixed s*; a planned s*(t) is not supported")
    if not isinstance(scenario.law, Proportional):
        raise ValueError("law: the batched engine runs the law v = −λ L̂⁺ e "
                         "(!Proportional), not !Lqg")
    if not isinstance(scenario.target, Fixed):
        raise ValueError("target: the batched engine needs a fixed target")
    if not isinstance(scenario.tracking, NoCompensation):
        raise ValueError("tracking: the batched engine runs no tracking law")
    if scenario.duration > 0.0:
        raise ValueError("duration: the batched engine runs no tracking run")
    if scenario.feature_noise_px > 0.0:
        raise ValueError("feature_noise_px: the batched engine measures no noise")
    if scenario.occlusion.duration > 0.0:
        raise ValueError("occlusion: the batched engine simulates no occlusion")


def _same(a, b):
    """Whether two field values are equal (Transforms by their matrices)."""
    if hasattr(a, "GetDeterministicValue") and hasattr(b, "GetDeterministicValue"):
        return np.array_equal(a.GetDeterministicValue().GetAsMatrix4(),
                              b.GetDeterministicValue().GetAsMatrix4())
    return a == b


def _gain_numbers(gain):
    """(λ0, λ∞, λ'0) of a scenario's gain."""
    gain = law_gain(gain)
    if isinstance(gain, AdaptiveGain):
        return gain.gain_at_zero, gain.gain_at_infinity, gain.slope_at_zero
    return gain, gain, 0.0


def resolve_batch(scenarios):
    """Validates the scenarios (``free_camera.resolve`` for the first and for any
    with a gain of its own, ``free_camera.resolve_start`` for the others),
    refuses what the engine does not run and scenarios that differ beyond
    PER_SCENARIO_FIELDS, and returns the BatchSetup."""
    from drake_vs.diagrams import free_camera  # Layer 5: only when resolving.

    scenarios = list(scenarios)
    if not scenarios:
        raise ValueError("scenarios: give at least one")
    first = scenarios[0]
    X_WC, X_WO, gains, limits = [], [], [], []
    for i, scenario in enumerate(scenarios):
        if not isinstance(scenario, free_camera.Scenario):
            raise ValueError(f"scenarios[{i}]: expected a free_camera.Scenario, got "
                             f"{type(scenario).__name__}")
        for field in dataclasses.fields(first):
            if field.name not in PER_SCENARIO_FIELDS and not _same(
                    getattr(scenario, field.name), getattr(first, field.name)):
                raise ValueError(f"{field.name}: scenarios[{i}] differs from "
                                 f"scenarios[0]; a batch shares all but "
                                 f"{', '.join(PER_SCENARIO_FIELDS)}")
        # What the batch shares is checked once; a scenario with a gain of its
        # own is checked whole (λ·period < 2, …), the others for their start.
        if i == 0 or not _same(scenario.gain, first.gain):
            setup = free_camera.resolve(scenario)
        else:
            setup = free_camera.resolve_start(scenario, first_setup)
        if i == 0:
            _refuse_unsupported(scenario)
        goal = Goal.FromModel(setup.p_OP, setup.X_CdO, setup.X_CO_initial)
        X_WC.append(setup.X_WC_initial.GetAsMatrix4())
        X_WO.append(setup.X_WC_initial.multiply(setup.X_CO_initial).GetAsMatrix4())
        gains.append(_gain_numbers(scenario.gain))
        limits.append(depth_limit(scenario, goal.Z_initial, goal.Z_star))
        if i == 0:
            first_setup, first_goal = setup, goal
    return BatchSetup(
        scheme=first.scheme, period=first.period, max_steps=first.max_steps,
        stop_error=first.stop_error, local_minimum=first.local_minimum,
        max_linear_speed=first.max_linear_speed, max_angular_speed=first.max_angular_speed,
        divergence_depth_ratio=first.divergence_depth_ratio, setup=first_setup,
        goal=first_goal, X_WC_initial=np.array(X_WC), X_WO=np.array(X_WO),
        gain=np.array(gains, dtype=float), depth_limit=np.array(limits))
