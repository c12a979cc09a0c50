"""Running the arm loop for the command line: the trace, summary, plots and a
Meshcat recording (``meshcat.html``, plays offline), optionally served live."""

import os
import sys
import time

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams

from drake_vs.reporting.plots import plot_servo_run
from drake_vs.reporting.trace import write_summary

# Where the Meshcat view looks from, relative to the target: in front, on the +y side
# (where the demo camera starts) and a little above,
# so that the arm, the plate and the camera's path are all in the picture.
_VIEW_EYE_FROM_TARGET = np.array([0.45, 0.85, 0.25])
_VIEW_TARGET_FROM_PLATE = np.array([-0.12, 0.0, 0.3])


def _frame_the_scene(meshcat, X_WO):
    target = X_WO.translation() + _VIEW_TARGET_FROM_PLATE
    meshcat.SetCameraPose(camera_in_world=target + _VIEW_EYE_FROM_TARGET,
                          target_in_world=target)


def run_and_report(scenario, out_dir, *, live=False):
    """Simulates ``scenario`` (diagrams/arm_ibvs.py) and writes trace.csv,
    summary.json, plots.png and meshcat.html into ``out_dir``. With ``live`` the
    Meshcat URL is printed and the run is paced at real time so it can be
    watched, and afterwards (on a terminal) it waits for Enter before the server
    closes. Returns the summary (with ``wall_time_s`` and the output paths)."""
    from drake_vs.diagrams import arm_ibvs

    os.makedirs(out_dir, exist_ok=True)
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    if live:
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
    start = time.perf_counter()
    diagram, info = built = arm_ibvs.build(scenario, meshcat=meshcat)
    _frame_the_scene(meshcat, info["X_WO"])

    def prepare(simulator):
        meshcat.StartRecording(frames_per_second=1.0 / scenario.period,
                               set_visualizations_while_recording=live)
        if live:
            simulator.set_target_realtime_rate(1.0)

    trace, summary = arm_ibvs.simulate(scenario, built, simulator_hook=prepare)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    summary["wall_time_s"] = time.perf_counter() - start

    paths = {name: os.path.join(out_dir, name) for name in
             ("trace.csv", "summary.json", "plots.png", "meshcat.html")}
    trace.write_csv(paths["trace.csv"])
    camera = info["camera"]
    plot_servo_run(
        trace, desired_pixels=camera.normalized_to_pixel(info["s_star"].reshape(-1, 2)),
        image_size=(camera.width, camera.height), X_CdO=info["X_CdO"].GetAsMatrix4(),
        path=paths["plots.png"],
        title=f"arm_ibvs ({scenario.interaction}, {scenario.dynamics}): "
              f"{summary['status']} after {summary['steps']} steps")
    with open(paths["meshcat.html"], "w") as f:
        f.write(meshcat.StaticHtml())
    summary["outputs"] = paths
    write_summary(paths["summary.json"], summary)
    if live and sys.stdin.isatty():
        # The server lives as long as this Meshcat: keep it for the viewer.
        input(f"Meshcat still serving at {meshcat.web_url()} (the recording plays "
              f"there too); press Enter to exit. ")
    return summary
