"""Benchmarks of the eye-in-hand arm loop (``make bench``): figures, not pass/fail.

The scenario is diagrams/arm_ibvs.yaml with the camera at 30 Hz, run for a fixed
number of control ticks (stop_error 0, so it never stops early), at 320×240 and
640×480, ``dynamics: dynamic`` (the demo's) and ``kinematic``. Per mode
(``{W}x{H}_{dynamics}``), in wall seconds per simulated second:

* ``arm_non_render_s_per_s``: loop − render-only, what the loop costs beyond its
  images, so that a faster renderer is never penalised (median of the runs' own
  differences);
* ``arm_loop_s_per_s``: the closed loop (``simulate`` on a prebuilt diagram, each
  run in a fresh context; build and teach excluded; median of REPEATS);
* ``arm_render_only_s_per_s``: the same images alone: the kinematic station and
  the same RgbdSensor, q set to each trace sample, ``color_image`` and
  ``depth_image_32f`` evaluated (the loop renders both each tick) and timed;
* ``arm_part_s_per_s``: the parts, timed in one run stepped as the runner steps
  it: ``plant`` (``AdvanceTo``: the plant's steps and ∫q̇; ~0 kinematic),
  ``detector`` (its outputs, on images already rendered), ``law_mapper`` (the
  tick's update: estimator, law, mapper, diagnostics), ``rest`` (non-render − the
  three: the runner's reads and trace, X_CO, set-up); and that stepping's own
  non-render total, for comparison;
* ``arm_detections_per_tick``: detections / ticks (1 unless a tick renders twice).

Per size: ``arm_render_first_frame_ms``, ``arm_render_frame_ms`` (colour + depth),
``arm_detector_frame_ms``. Then ``arm_plant_replay_s_per_s``: the dynamic station
alone replaying the loop's q̇ tick by tick, at time_step 1 ms, 2 ms (the demo's)
and T/4 (T the period). ``--time-step`` runs the modes at another plant
time_step, ``--renderer gl`` with RenderEngineGl (under ``xvfb-run -a``).
``--profile`` prints the top cProfile entries of one 640×480 dynamic run instead.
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


def arm_scenario(size, dynamics, steps, time_step=None, renderer="vtk"):
    scenario = load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml")
    scenario.image_size = list(size)
    scenario.dynamics = dynamics
    scenario.period = 1.0 / 30.0
    scenario.max_steps = steps
    scenario.stop_error = 0.0  # Never CONVERGED: a fixed-length run.
    scenario.renderer = renderer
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


def loop_parts(built, scenario):
    """(plant, detector, law_mapper, all − images) wall seconds of one run stepped
    as the runner steps it: AdvanceTo(k T) (the plant's steps), the two images,
    the detector's outputs, then the events at t_k and the twist they give;
    ``all`` is the whole stepping."""
    diagram = built.diagram
    sensor = diagram.GetSubsystemByName("rgbd_sensor_wrist")
    context = diagram.CreateDefaultContext()
    simulator = Simulator(diagram, context)
    simulator.Initialize()
    sensor_context = sensor.GetMyContextFromRoot(context)
    images = [sensor.GetOutputPort(name) for name in ("color_image", "depth_image_32f")]
    detected = [diagram.GetOutputPort(name)
                for name in ("features", "depths", "visibility", "image_points")]
    commanded = [diagram.GetOutputPort(name)
                 for name in ("camera_twist", "error", "status")]
    plant = detector = law_mapper = rendered = 0.0
    start = time.perf_counter()
    for k in range(scenario.max_steps):
        t0 = time.perf_counter()
        if k > 0:
            simulator.AdvanceTo(k * scenario.period)
        t1 = time.perf_counter()
        for port in images:
            port.Eval(sensor_context)
        t2 = time.perf_counter()
        for port in detected:
            port.Eval(context)
        t3 = time.perf_counter()
        simulator.AdvancePendingEvents()
        for port in commanded:
            port.Eval(context)
        t4 = time.perf_counter()
        plant, detector, law_mapper = (plant + t1 - t0, detector + t3 - t2,
                                       law_mapper + t4 - t3)
        rendered += t2 - t1
    return plant, detector, law_mapper, time.perf_counter() - start - rendered


def measure_mode(render, scenario, repeats):
    """(the figures of one mode (module docstring), a dict; the last run's q; each
    run's render-only frame times; the BuiltLoop; the last rendered images)."""
    built = build(scenario, taught=teach(scenario))
    walls, render_walls, parts, frames = [], [], [], []
    for repeat in range(repeats):
        # Loop, render-only and the parts in turn, so that all see the same load.
        start = time.perf_counter()
        if repeat == 0:  # The counting wrapper costs a call per frame.
            detections, result = count_detections(lambda: simulate(scenario, built=built))
        else:
            result = simulate(scenario, built=built)
        walls.append(time.perf_counter() - start)
        if result.summary["status"] != "max_steps":
            raise RuntimeError(f"the run stopped early: {result.summary['status']}")
        qs = q_of(result.trace)
        times, images = render.frame_times(qs)
        render_walls.append(times.sum())
        frames.append(times)
        parts.append(loop_parts(built, scenario))
    sim_s = result.summary["final_time"]
    loop = statistics.median(walls) / sim_s
    render_only = statistics.median(render_walls) / sim_s
    plant, detector, law_mapper, stepped = (statistics.median(p) / sim_s
                                            for p in zip(*parts))
    # Paired (each loop with the render-only run right after it): under load the
    # difference of the two medians is noisier.
    non_render = statistics.median(np.subtract(walls, render_walls)) / sim_s
    return dict(
        sim_s=sim_s, ticks=len(qs), loop=loop, render_only=render_only,
        non_render=non_render, plant=plant, detector=detector, law_mapper=law_mapper,
        rest=non_render - plant - detector - law_mapper, stepped=stepped,
        detections_per_tick=detections / len(qs), walls=walls), qs, frames, built, images


def main(steps, repeats, time_step=None, renderer="vtk"):
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {os.cpu_count()} CPUs (os.cpu_count()), load average "
          f"{load:.2f} at start; {steps} ticks at 30 Hz, median of {repeats}; "
          f"figures in wall s per simulated s; the plant's time_step: "
          f"{time_step or 'the scenario value'}; renderer {renderer}")
    physics_qs = None
    for size in SIZES:
        W, H = size
        render = RenderOnly(arm_scenario(size, "kinematic", steps, renderer=renderer))
        frames = []
        for dynamics in DYNAMICS:
            mode = f"{W}x{H}_{dynamics}"
            scenario = arm_scenario(size, dynamics, steps, time_step, renderer)
            f, qs, mode_frames, built, images = measure_mode(render, scenario, repeats)
            frames.extend(mode_frames)
            print(f"arm_non_render_s_per_s: {mode} {f['non_render']:.3f}")
            print(f"arm_loop_s_per_s: {mode} {f['loop']:.3f}   ({f['ticks']} ticks, "
                  f"{f['sim_s']:.3f} s simulated; runs "
                  f"{', '.join(f'{w:.2f}' for w in f['walls'])} s)")
            print(f"arm_render_only_s_per_s: {mode} {f['render_only']:.3f}")
            print(f"arm_part_s_per_s: {mode} plant {f['plant']:.3f} detector "
                  f"{f['detector']:.3f} law_mapper {f['law_mapper']:.3f} "
                  f"rest {f['rest']:.3f}   (the bare stepping less its own images: "
                  f"{f['stepped']:.3f})")
            print(f"arm_detections_per_tick: {mode} {f['detections_per_tick']:.3f}")
            if dynamics == "dynamic" and physics_qs is None:
                physics_qs = qs
        first = [times[0] for times in frames]
        others = [t for times in frames for t in times[1:]]
        print(f"arm_render_first_frame_ms: {W}x{H} {1e3 * statistics.median(first):.1f}")
        print(f"arm_render_frame_ms: {W}x{H} {1e3 * statistics.median(others):.1f}")
        print(f"arm_detector_frame_ms: {W}x{H} "
              f"{1e3 * detector_frame_s(built.camera, images):.2f}")
    period = arm_scenario(SIZES[0], "dynamic", steps).period
    for label, time_step in (("1ms", 1e-3), ("2ms", 2e-3), ("T/4", period / 4)):
        scenario = arm_scenario(SIZES[0], "dynamic", steps, time_step=time_step)
        print(f"arm_plant_replay_s_per_s: dt {label} "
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
    parser.add_argument("--time-step", type=float, default=None,
                        help="the dynamic plant's time_step [s] for the modes "
                             "(default: the scenario's)")
    parser.add_argument("--renderer", default="vtk", choices=("vtk", "gl"),
                        help="the camera's renderer (gl: under xvfb-run -a)")
    parser.add_argument("--profile", action="store_true",
                        help="cProfile one 640×480 dynamic run instead")
    args = parser.parse_args()
    if args.profile:
        profile(args.steps)
    else:
        main(args.steps, args.repeats, args.time_step, args.renderer)
