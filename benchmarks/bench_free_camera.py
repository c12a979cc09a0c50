"""Benchmarks of the free-camera loop (``make bench``): figures, not pass/fail.

free_camera_ibvs_step_us      median wall time of one closed-loop control step of
                              the tutorial scenario (Simulator.AdvanceTo to the
                              next sample and its events: camera, projector, L̂
                              estimator, controller), no trace recording;
free_camera_ibvs_floor_step_us   the same step of the same diagram (systems,
                              ports, state, events, connections) with every
                              Python callback empty (free_camera_floor.py):
                              Drake's dispatch and the callback round trips alone;
                              then the step's ratio to it, and where the step's
                              time goes, callback by callback (each without the
                              callbacks it triggers);
free_camera_ibvs_floor_with_data_flow_step_us   the floor's diagram whose callbacks
                              evaluate their systems' inputs first: the ports'
                              data flow without the math;
free_camera_ibvs_whole_run_step_us   one AdvanceTo over the whole run, divided by
                              the number of steps (no per-step Python loop);
free_camera_ibvs_traced_step_us   the same through ``simulate``, which also reads
                              every row of the trace out of the diagram;
free_camera_ibvs_math_us      the layer-2 math of one step alone (projection, L̂,
                              pseudo-inverse, law, exponential), no Drake;
and the same step figure (``free_camera_{scheme}_step_us``) for every other scheme,
from its ``diagrams/free_camera_{scheme}.yaml``.
"""

import pathlib
import statistics
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_vs.control.law import pseudo_inverse
from drake_vs.control.servo import servo_step
from drake_vs.diagrams.free_camera import build, load_scenario, simulate
from drake_vs.features.points import project_points
from drake_vs.interaction.analytic import PointInteractionEstimator
from drake_vs.loops import scheme_configs
from drake_vs.spatial import inverse_pose, se3_exp
from free_camera_floor import callback_times, empty_callbacks, pulling_callbacks

DIAGRAMS = pathlib.Path(__file__).resolve().parents[1] / "diagrams"
REPEATS = 5


def step_times_us(scenario, diagram=None):
    """Per-step wall times (µs) of the closed loop over REPEATS runs of the scenario
    (of ``diagram`` if given, else the scenario's)."""
    if diagram is None:
        diagram = build(scenario).diagram
    times = []
    for _ in range(REPEATS):
        simulator = Simulator(diagram)
        simulator.Initialize()
        for k in range(scenario.max_steps):
            start = time.perf_counter()
            simulator.AdvanceTo(k * scenario.period)
            simulator.AdvancePendingEvents()
            times.append(time.perf_counter() - start)
    return 1e6 * np.array(times)


def whole_run_step_us(scenario):
    """Wall time of one Simulator.AdvanceTo over the whole run, per control step."""
    diagram = build(scenario).diagram
    per_step = []
    for _ in range(REPEATS):
        simulator = Simulator(diagram)
        simulator.Initialize()
        start = time.perf_counter()
        simulator.AdvanceTo((scenario.max_steps - 1) * scenario.period)
        per_step.append((time.perf_counter() - start) / scenario.max_steps)
    return 1e6 * statistics.median(per_step)


def traced_step_us(scenario):
    built = build(scenario)
    per_step = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        trace = simulate(scenario, built=built).trace
        per_step.append((time.perf_counter() - start) / len(trace))
    return 1e6 * statistics.median(per_step)


def math_step_us(scenario, n=2000):
    """The numpy work of one IBVS step, in a tight loop."""
    p_OP = np.array(scenario.target_points)
    X_CO = scenario.X_CO_initial.GetDeterministicValue().GetAsMatrix4()
    s_star, Z_star = project_points(
        scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4(), p_OP)
    estimator = PointInteractionEstimator(scenario.scheme.interaction, s_star, Z_star)
    times = []
    for _ in range(n):
        start = time.perf_counter()
        s, Z = project_points(X_CO, p_OP)
        L_pinv, rank, sv = pseudo_inverse(estimator(s, Z))
        command = servo_step(s, s_star, L_pinv, scenario.gain,
                             visible=np.ones(len(Z)), condition_number=sv[0] / sv[-1])
        X_CO = inverse_pose(se3_exp(command.camera_twist, scenario.period)) @ X_CO
        times.append(time.perf_counter() - start)
    return 1e6 * statistics.median(times)


def print_breakdown(scenario, diagram, num_steps):
    """Each callback's time per step (µs, its own, not the callbacks it
    triggers), over the same runs as the step figure; the rest is Drake's."""
    with callback_times(diagram) as totals:
        timed = build(scenario).diagram
        total = np.sum(step_times_us(scenario, timed))
    per_step = {key: 1e6 * seconds / num_steps for key, (seconds, _) in totals.items()}
    for key, us in sorted(per_step.items(), key=lambda item: -item[1]):
        print(f"  {key}: {us:.1f} µs/step ({totals[key][1] / num_steps:.2f} calls)")
    print(f"  outside the callbacks: {total / num_steps - sum(per_step.values()):.1f}"
          " µs/step (timers included)")


def main():
    tutorial = load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")
    tutorial.max_steps = 648  # The whole converging run (ViSP: 648 rows).
    steps = step_times_us(tutorial)
    print(f"free_camera_ibvs_step_us: {np.median(steps):.1f}"
          f"   (mean {steps.mean():.1f}, p90 {np.percentile(steps, 90):.1f},"
          f" {len(steps)} steps)")
    diagram = build(tutorial).diagram
    with empty_callbacks(diagram):
        floor = np.median(step_times_us(tutorial, build(tutorial).diagram))
    with pulling_callbacks(diagram):
        pulled = np.median(step_times_us(tutorial, build(tutorial).diagram))
    print(f"free_camera_ibvs_floor_step_us: {floor:.1f}"
          f"   (step/floor {np.median(steps) / floor:.2f})")
    print(f"free_camera_ibvs_floor_with_data_flow_step_us: {pulled:.1f}"
          f"   (step/that {np.median(steps) / pulled:.2f})")
    print_breakdown(tutorial, diagram, len(steps))
    print(f"free_camera_ibvs_whole_run_step_us: {whole_run_step_us(tutorial):.1f}")
    print(f"free_camera_ibvs_traced_step_us: {traced_step_us(tutorial):.1f}")
    print(f"free_camera_ibvs_math_us: {math_step_us(tutorial):.1f}")
    # Every other scheme from its YAML (the tutorial start, or its own).
    for config in scheme_configs.SCHEME_CONFIGS:
        path = DIAGRAMS / f"free_camera_{config.name}.yaml"
        if config.name == "ibvs_points" or not path.exists():
            continue
        scenario = load_scenario(filename=path)
        scenario.max_steps = 648
        print(f"free_camera_{config.name}_step_us: "
              f"{np.median(step_times_us(scenario)):.1f}")


if __name__ == "__main__":
    main()
