"""Benchmarks of the eye-in-hand arm loop (``make bench``): figures, not pass/fail.

The scenario is diagrams/arm_ibvs.yaml with the camera at 30 Hz, run for a fixed
number of control ticks (stop_error 0, so it never stops early), at 320×240 and
640×480, with ``dynamics: dynamic`` (the demo's) and ``kinematic``. Per image size
and dynamics (prefix ``arm_ibvs_{W}x{H}_{dynamics}``):

_wall_per_sim_s               wall seconds per simulated second of the closed loop
                              (``simulate`` on a prebuilt diagram; build and teach
                              excluded; median of REPEATS runs, each in a fresh
                              context, so each includes its renderer's first frame);
_render_only_wall_per_sim_s   the rendering alone along the same camera path: a
                              diagram with only the kinematic station and the same
                              RgbdSensor; q set to each trace sample and
                              ``color_image`` and ``depth_image_32f`` evaluated (the
                              loop renders both each tick); only the evaluations
                              are timed; divided by the same simulated time;
_render_share                 render-only / loop;
_loop_over_render             loop / render-only (the goal: ≤ 1.25);
_detector_wall_per_sim_s      FeatureDetector (colour + depth) on a rendered frame,
                              per frame × frames / simulated time;
_physics_wall_per_sim_s       (dynamic) the dynamic station alone (plant, PD,
                              ∫q̇), replaying the loop's q̇ tick by tick, no camera;
_other_wall_per_sim_s         loop − render − detector (− physics): estimator,
                              controller, mapper, simulator and trace overhead,
                              and any frame rendered and detected twice;
_detections_per_tick          detections (each of a freshly rendered frame) in one
                              loop run / its ticks: 1 unless a tick renders twice.

Per image size: ``arm_ibvs_{W}x{H}_render_first_frame_ms`` (colour + depth in a
fresh context: the renderer's set-up, paid once per run) and
``arm_ibvs_{W}x{H}_render_frame_ms`` (the median of the others), and
``arm_ibvs_{W}x{H}_detector_frame_ms``. Also ``arm_station_dynamic_dt{1,2}ms_
wall_per_sim_s``: the physics figure at time_step 1e-3 and 2e-3.

``--profile`` instead prints the top cProfile entries (cumulative time) of one
640×480 dynamic run.
"""

import argparse
import cProfile
import os
import pathlib
import pstats
import statistics
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_vs.diagrams.arm_ibvs import build, load_scenario, resolve, simulate, teach
from drake_vs.scenes.arm_station import AddArmStation
from drake_vs.scenes.rgbd_camera import AddRgbdCamera
from drake_vs.systems import FeatureDetector
from drake_vs.vision import disks

DIAGRAMS = pathlib.Path(__file__).resolve().parents[1] / "diagrams"
SIZES = ((320, 240), (640, 480))
DYNAMICS = ("dynamic", "kinematic")
STEPS = 90        # 90 ticks at 30 Hz: 89 periods = 2.97 s simulated.
REPEATS = 3
DETECTOR_REPEATS = 30


def arm_scenario(size, dynamics, steps, time_step=None):
    scenario = load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml")
    scenario.image_size = list(size)
    scenario.dynamics = dynamics
    scenario.period = 1.0 / 30.0
    scenario.max_steps = steps
    scenario.stop_error = 0.0  # Never CONVERGED: a fixed-length run.
    if time_step is not None:
        scenario.time_step = time_step
    return scenario


def q_of(trace):
    return np.column_stack([trace[f"q{i}"] for i in range(1, 7)])


class RenderOnly:
    """The kinematic station and the loop's RgbdSensor, nothing else."""

    def __init__(self, scenario):
        r = resolve(scenario)
        builder = DiagramBuilder()
        station = AddArmStation(builder, X_WO=r.X_WO, q_initial=r.q_initial)
        self.sensor = AddRgbdCamera(builder, r.camera_config,
                                    plant=station.plant, scene_graph=station.scene_graph)
        builder.ExportInput(station.velocity_command, "unused_velocity")
        self.diagram = builder.Build()
        self.integrator = self.diagram.GetSubsystemByName("velocity_integrator")

    def frame_times(self, qs):
        """Wall seconds of colour + depth at each q, in a fresh context; also the
        last images."""
        context = self.diagram.CreateDefaultContext()
        self.diagram.get_input_port(0).FixValue(context, np.zeros(6))
        integrator_context = self.integrator.GetMyMutableContextFromRoot(context)
        sensor_context = self.sensor.GetMyContextFromRoot(context)
        color = self.sensor.GetOutputPort("color_image")
        depth = self.sensor.GetOutputPort("depth_image_32f")
        times = []
        for q in qs:
            self.integrator.set_integral_value(integrator_context, q)
            start = time.perf_counter()
            color.Eval(sensor_context)
            depth.Eval(sensor_context)
            times.append(time.perf_counter() - start)
        return np.array(times), (color.Eval(sensor_context), depth.Eval(sensor_context))


def detector_frame_s(camera, images, repeats=DETECTOR_REPEATS):
    """Median wall seconds of one FeatureDetector detection (colour + depth)."""
    detector = FeatureDetector(camera=camera)
    context = detector.CreateDefaultContext()
    color, depth = images
    features = detector.GetOutputPort("features")
    times = []
    for _ in range(repeats):
        detector.GetInputPort("color_image").FixValue(context, color)
        detector.GetInputPort("depth_image_32f").FixValue(context, depth)
        start = time.perf_counter()
        features.Eval(context)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def count_detections(run):
    """(how many times ``run()`` calls detect_disks, what it returned); the
    FeatureDetector looks detect_disks up in its module at each call."""
    original, count = disks.detect_disks, [0]

    def counted(*args, **kwargs):
        count[0] += 1
        return original(*args, **kwargs)

    disks.detect_disks = counted
    try:
        result = run()
    finally:
        disks.detect_disks = original
    return count[0], result


def physics_wall_per_sim_s(scenario, qs, repeats):
    """The dynamic station alone, its q̇ command replayed tick by tick (the finite
    differences of the loop's measured q), per simulated second."""
    r = resolve(scenario)
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=r.X_WO, q_initial=r.q_initial,
                            dynamics="dynamic", time_step=scenario.time_step,
                            pd_gains=scenario.pd_gains)
    builder.ExportInput(station.velocity_command, "velocity_command")
    builder.ExportOutput(station.position, "q")
    diagram = builder.Build()
    T = scenario.period
    qdots = np.diff(qs, axis=0) / T
    ratios = []
    for _ in range(repeats):
        context = diagram.CreateDefaultContext()
        simulator = Simulator(diagram, context)
        port = diagram.get_input_port(0)
        port.FixValue(context, qdots[0])
        simulator.Initialize()
        start = time.perf_counter()
        for k, qdot in enumerate(qdots):
            port.FixValue(context, qdot)
            simulator.AdvanceTo((k + 1) * T)
            diagram.GetOutputPort("q").Eval(context)
        ratios.append((time.perf_counter() - start) / (len(qdots) * T))
    return statistics.median(ratios)


def main(steps, repeats):
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {os.cpu_count()} CPUs (os.cpu_count()), load average "
          f"{load:.2f} at start; {steps} ticks at 30 Hz, median of {repeats}")
    physics_qs = None
    for size in SIZES:
        W, H = size
        render = RenderOnly(arm_scenario(size, "kinematic", steps))
        first_frames, frames, detector_s = [], [], None
        for dynamics in DYNAMICS:
            name = f"arm_ibvs_{W}x{H}_{dynamics}"
            scenario = arm_scenario(size, dynamics, steps)
            built = build(scenario, taught=teach(scenario))
            walls, render_walls = [], []
            for repeat in range(repeats):
                # Loop and render-only in turn, so that both see the same load.
                start = time.perf_counter()
                if repeat == 0:  # The counting wrapper costs a call per frame.
                    detections, result = count_detections(
                        lambda: simulate(scenario, built=built))
                else:
                    result = simulate(scenario, built=built)
                trace, summary = result.trace, result.summary
                walls.append(time.perf_counter() - start)
                if summary["status"] != "max_steps":
                    raise RuntimeError(f"the run stopped early: {summary['status']}")
                sim_s = summary["final_time"]
                qs = q_of(trace)
                times, images = render.frame_times(qs)
                render_walls.append(times.sum())
                first_frames.append(times[0])
                frames.extend(times[1:])
            if detector_s is None:
                detector_s = detector_frame_s(built.camera, images)
            loop = statistics.median(walls) / sim_s
            render_only = statistics.median(render_walls) / sim_s
            detector = detector_s * len(qs) / sim_s
            other = loop - render_only - detector
            print(f"{name}_sim_s: {sim_s:.3f}   ({len(qs)} frames)")
            print(f"{name}_wall_per_sim_s: {loop:.3f}"
                  f"   (runs {', '.join(f'{w:.2f}' for w in walls)} s)")
            print(f"{name}_render_only_wall_per_sim_s: {render_only:.3f}")
            print(f"{name}_render_share: {render_only / loop:.3f}")
            print(f"{name}_loop_over_render: {loop / render_only:.3f}")
            print(f"{name}_detector_wall_per_sim_s: {detector:.3f}")
            print(f"{name}_detections_per_tick: {detections / len(qs):.3f}")
            if dynamics == "dynamic":
                physics = physics_wall_per_sim_s(scenario, qs, repeats)
                other -= physics
                print(f"{name}_physics_wall_per_sim_s: {physics:.3f}")
                physics_qs = qs
            print(f"{name}_other_wall_per_sim_s: {other:.3f}")
        print(f"arm_ibvs_{W}x{H}_render_first_frame_ms: "
              f"{1e3 * statistics.median(first_frames):.1f}")
        print(f"arm_ibvs_{W}x{H}_render_frame_ms: {1e3 * statistics.median(frames):.1f}")
        print(f"arm_ibvs_{W}x{H}_detector_frame_ms: {1e3 * detector_s:.2f}")
    for time_step in (1e-3, 2e-3):
        scenario = arm_scenario(SIZES[0], "dynamic", steps, time_step=time_step)
        print(f"arm_station_dynamic_dt{1e3 * time_step:.0f}ms_wall_per_sim_s: "
              f"{physics_wall_per_sim_s(scenario, physics_qs, repeats):.3f}")


def profile(steps, top=30):
    scenario = arm_scenario((640, 480), "dynamic", steps)
    built = build(scenario, taught=teach(scenario))
    simulate(scenario, built=built)  # Warm (imports, first-call costs).
    profiler = cProfile.Profile()
    profiler.enable()
    simulate(scenario, built=built)
    profiler.disable()
    stats = pstats.Stats(profiler)
    stats.sort_stats("cumulative").print_stats(top)
    stats.sort_stats("tottime").print_stats(top)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=STEPS)
    parser.add_argument("--repeats", type=int, default=REPEATS)
    parser.add_argument("--profile", action="store_true",
                        help="cProfile one 640×480 dynamic run instead")
    args = parser.parse_args()
    if args.profile:
        profile(args.steps)
    else:
        main(args.steps, args.repeats)
