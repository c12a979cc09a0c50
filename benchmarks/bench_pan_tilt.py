"""Benchmark of the pan-tilt gaze-control loop (``make bench``): figures, not
pass/fail.

For each tracking law (34.8) on the two shipped moving-target scenarios,
diagrams/pan_tilt_constant_velocity.yaml and diagrams/pan_tilt_sinusoid.yaml
(each 8 s at 20 Hz, the rendered 320×240 head camera, joint_law: direct), the
table gives the summary's ``steady_pixel_error_rms`` (the RMS distance [px] of
the disks' centroid to the image centre over the final ``steady_window``), the
run's status, and the wall time per control step (``simulate`` on a prebuilt
diagram: render + detection + scheme + law + mapper + trace; build excluded).
"""

import pathlib
import time

from drake_vs.diagrams.pan_tilt import build, load_scenario, simulate

DIAGRAMS = pathlib.Path(__file__).resolve().parents[1] / "diagrams"
PATHS = ("pan_tilt_constant_velocity", "pan_tilt_sinusoid")
LAWS = ("!NoCompensation {}", "!Integral {gain: 0.02}", "!FiniteDifference {}",
        "!Kalman {}", "!KnownTwist {}")


def scenario_with(path, tracking):
    """The shipped scenario ``path`` with its ``tracking:`` line replaced."""
    lines = [line for line in (DIAGRAMS / f"{path}.yaml").read_text().splitlines()
             if not line.startswith("tracking:")]
    return load_scenario(data="\n".join(lines + [f"tracking: {tracking}"]))


def main():
    print(f"{'path':28s} {'tracking':24s} {'status':10s} {'steady_px':>10s} "
          f"{'ms/step':>8s}")
    for path in PATHS:
        for law in LAWS:
            scenario = scenario_with(path, law)
            built = build(scenario)
            start = time.perf_counter()
            summary = simulate(scenario, built=built).summary
            wall = time.perf_counter() - start
            print(f"{path:28s} {law:24s} {summary['status']:10s} "
                  f"{summary['steady_pixel_error_rms']:10.3f} "
                  f"{1e3 * wall / summary['steps']:8.1f}", flush=True)


if __name__ == "__main__":
    main()
