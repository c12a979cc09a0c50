"""Running a scenario for the command line: every loop writes the same outputs —
trace.csv, summary.json, plots.png and meshcat.html (a recording that plays
offline) — and may serve its scene live in Meshcat while it runs."""

import os
import sys
import time

from pydrake.geometry import Meshcat, MeshcatParams

from drake_vs.loops.status import RunStatus
from drake_vs.reporting.plots import plot_servo_run
from drake_vs.reporting.trace import write_summary

__all__ = ["OUTPUT_FILES", "run_and_write"]

OUTPUT_FILES = ("trace.csv", "summary.json", "plots.png", "meshcat.html")


def run_and_write(scenario, out_dir, *, build, simulate, live=False):
    """Builds ``scenario`` with ``build(scenario, meshcat=…)`` (a diagram module's
    build, returning a BuiltLoop), runs it with ``simulate(scenario, built=…,
    simulator_hook=…)`` while Meshcat records, and writes OUTPUT_FILES into
    ``out_dir``. With ``live`` the Meshcat URL is printed, the run is paced at
    real time and afterwards (on a terminal) it waits for Enter before the server
    closes. The files are written however the run ended (``simulation_failed``
    and ``interrupted`` included: the runner returns the samples recorded); a
    scenario refused by ``build`` writes nothing. Returns the summary, with
    ``wall_time_s`` and the output paths."""
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    start = time.perf_counter()
    built = build(scenario, meshcat=meshcat)  # Refusals raise here: nothing written.
    os.makedirs(out_dir, exist_ok=True)
    if live:
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
    if built.view is not None:
        eye, target = built.view
        meshcat.SetCameraPose(camera_in_world=eye, target_in_world=target)

    simulators = []

    def prepare(simulator):
        simulators.append(simulator)
        meshcat.StartRecording(frames_per_second=1.0 / scenario.period,
                               set_visualizations_while_recording=live)
        if live:
            simulator.set_target_realtime_rate(1.0)

    result = simulate(scenario, built=built, simulator_hook=prepare)
    meshcat.StopRecording()
    # The final state drawn once more: visualizers that redraw their paths only
    # now and then (CameraPathVisualizer) draw all of it. Not after a failed
    # step, whose context may not be one to draw: the recording keeps what it had.
    if result.summary["status"] != str(RunStatus.SIMULATION_FAILED):
        simulators[0].get_system().ForcedPublish(simulators[0].get_context())
    meshcat.PublishRecording()
    summary = result.summary
    summary["wall_time_s"] = time.perf_counter() - start

    paths = {name: os.path.join(out_dir, name) for name in OUTPUT_FILES}
    result.trace.write_csv(paths["trace.csv"])
    camera = built.camera
    plot_servo_run(
        result.trace,
        desired_pixels=camera.normalized_to_pixel(built.goal.s_star.reshape(-1, 2)),
        image_size=(camera.width, camera.height), X_CdO=built.X_CdO.GetAsMatrix4(),
        path=paths["plots.png"],
        title=f"{built.title}: {summary['status']} after {summary['steps']} steps")
    with open(paths["meshcat.html"], "w") as f:
        f.write(meshcat.StaticHtml())
    summary["outputs"] = paths
    write_summary(paths["summary.json"], summary)
    if live and sys.stdin.isatty():
        # The server lives as long as this Meshcat: keep it for the viewer.
        input(f"Meshcat still serving at {meshcat.web_url()} (the recording plays "
              f"there too); press Enter to exit. ")
    return summary
