"""RenderEngineVtk against RenderEngineGl on the arm's wrist camera: figures, not
pass/fail. Needs an X display for GL: ``xvfb-run -a python
benchmarks/bench_arm_renderers.py``.

Each (renderer, image size) is measured in a child process of its own: with both
engines rendering in one process, GL's first ``glXMakeCurrent`` after VTK's EGL
context ended the process with an X error (BadAccess), and VTK after GL rendered
empty images (``eglMakeCurrent`` failed). The child renders ``color_image`` then
``depth_image_32f`` of the kinematic station at FRAMES configurations near the
demo's start (the first, the renderer's set-up, is left out of the medians) and
detects the disks in each colour image. Per size and renderer, over ROUNDS
children run in turn (so both see the same load):

arm_render_color_ms, arm_render_depth_ms, arm_render_frame_ms   medians of the
                              children's medians (colour, depth, both);
arm_render_gl_minus_vtk_px    the detected disk centres, GL − VTK, at the same
                              configurations: mean (u, v) and max |·| [px].
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np
from pydrake.geometry import MakeRenderEngineGl, RenderEngineGlParams
from pydrake.systems.framework import DiagramBuilder

from drake_vs.diagrams.arm_ibvs import load_scenario, resolve
from drake_vs.scenes.arm_station import AddArmStation
from drake_vs.scenes.rgbd_camera import AddRgbdCamera
from drake_vs.vision import disks

DIAGRAMS = pathlib.Path(__file__).resolve().parents[1] / "diagrams"
SIZES = ((320, 240), (640, 480))
RENDERERS = ("vtk", "gl")
FRAMES = 61
ROUNDS = 5


def child(renderer, size, frames):
    """Prints one JSON line: the per-frame colour and depth seconds and the
    detected centres (null where a disk is not found)."""
    scenario = load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml")
    scenario.image_size = list(size)
    r = resolve(scenario)
    builder = DiagramBuilder()
    station = AddArmStation(builder, X_WO=r.X_WO, q_initial=r.q_initial)
    config = r.camera_config
    if renderer == "gl":
        station.scene_graph.AddRenderer("gl", MakeRenderEngineGl(RenderEngineGlParams()))
        config.renderer_name, config.renderer_class = "gl", "RenderEngineGl"
    sensor = AddRgbdCamera(builder, config, plant=station.plant,
                           scene_graph=station.scene_graph)
    builder.ExportInput(station.velocity_command, "unused_velocity")
    diagram = builder.Build()
    integrator = diagram.GetSubsystemByName("velocity_integrator")
    context = diagram.CreateDefaultContext()
    diagram.get_input_port(0).FixValue(context, np.zeros(6))
    integrator_context = integrator.GetMyMutableContextFromRoot(context)
    sensor_context = sensor.GetMyContextFromRoot(context)
    color = sensor.GetOutputPort("color_image")
    depth = sensor.GetOutputPort("depth_image_32f")
    color_s, depth_s, uv = [], [], []
    for k in range(frames):
        # A small wobble about the start: the disks stay in view.
        integrator.set_integral_value(integrator_context,
                                      r.q_initial + 0.02 * np.sin(0.1 * k + np.arange(6)))
        t0 = time.perf_counter()
        image = color.Eval(sensor_context)
        t1 = time.perf_counter()
        depth.Eval(sensor_context)
        t2 = time.perf_counter()
        color_s.append(t1 - t0)
        depth_s.append(t2 - t1)
        found = disks.detect_disks(image.data)
        uv.append([c.tolist() if f else None for c, f in zip(found.uv, found.found)])
    print(json.dumps({"color_s": color_s, "depth_s": depth_s, "uv": uv}))


def run_child(renderer, size, frames):
    out = subprocess.run(
        [sys.executable, __file__, "--child", renderer, f"{size[0]}x{size[1]}",
         "--frames", str(frames)], capture_output=True, text=True, timeout=600)
    lines = [line for line in out.stdout.splitlines() if line.startswith("{")]
    if out.returncode != 0 or not lines:
        raise RuntimeError(f"{renderer} {size}: exit {out.returncode}: "
                           f"{out.stderr.strip().splitlines()[-3:]}")
    return json.loads(lines[-1])


def centre_difference(a, b):
    """(mean (u, v), max |·|) of b − a over the centres found in both [px]."""
    d = np.array([np.subtract(q, p) for fa, fb in zip(a, b) for p, q in zip(fa, fb)
                  if p is not None and q is not None])
    return d.mean(axis=0), np.abs(d).max()


def main(frames, rounds):
    if not os.environ.get("DISPLAY"):
        print("arm_render: no DISPLAY, RenderEngineGl cannot start here; run "
              "under xvfb-run -a")
        return
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at "
          f"start; {frames} frames a child, {rounds} children per renderer and size")
    for size in SIZES:
        W, H = size
        medians = {name: {"color": [], "depth": [], "frame": []} for name in RENDERERS}
        last = {}
        for _ in range(rounds):
            for renderer in RENDERERS:
                result = last[renderer] = run_child(renderer, size, frames)
                color, depth = (np.array(result[k][1:]) for k in ("color_s", "depth_s"))
                for key, values in (("color", color), ("depth", depth),
                                    ("frame", color + depth)):
                    medians[renderer][key].append(np.median(values))
        for renderer in RENDERERS:
            m = {k: 1e3 * statistics.median(v) for k, v in medians[renderer].items()}
            print(f"arm_render_color_ms: {W}x{H} {renderer} {m['color']:.2f}")
            print(f"arm_render_depth_ms: {W}x{H} {renderer} {m['depth']:.2f}")
            print(f"arm_render_frame_ms: {W}x{H} {renderer} {m['frame']:.2f}   (children "
                  f"{', '.join(f'{1e3 * x:.1f}' for x in medians[renderer]['frame'])})")
        mean, worst = centre_difference(last["vtk"]["uv"], last["gl"]["uv"])
        print(f"arm_render_gl_minus_vtk_px: {W}x{H} mean ({mean[0]:+.4f}, "
              f"{mean[1]:+.4f}) max {worst:.4f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=FRAMES)
    parser.add_argument("--rounds", type=int, default=ROUNDS)
    parser.add_argument("--child", nargs=2, metavar=("RENDERER", "WxH"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        renderer, size = args.child
        child(renderer, tuple(int(v) for v in size.split("x")), args.frames)
    else:
        main(args.frames, args.rounds)
