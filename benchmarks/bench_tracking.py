"""The tracking laws of 34.8 on a moving target (``make bench``): figures, not
pass/fail.

Free camera (diagrams/free_camera_tracking_*.yaml, exact projection):
- a target at 2 cm/s across the optical axis at 0.75 m, λ = 0.5, 1, 2: the
  steady ‖e‖ (mean over the last 2 s of 30 s) for each law, and for
  !NoCompensation its ratio to ‖b/λ‖, b = −L ᶜV_O V_O at the desired pose;
- a ±2 cm sinusoid at 0.2 and 1 Hz, λ = 1: the steady RMS pixel error;
- the constant velocity with 0.5 px of feature noise: the RMS of the true and the
  measured pixel error.
Rendered arm (diagrams/arm_tracking_*.yaml, the detector's own noise): the steady
RMS pixel error for each law on the constant velocity and the sinusoid, and the
wall time a step.
"""

import time

import numpy as np

from drake_vs.control.tracking import known_error_rate
from drake_vs.diagrams import arm_ibvs, free_camera
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.spatial import homogeneous

DIAGRAMS = free_camera.__file__.rsplit("/", 1)[0]
LAWS = ("!NoCompensation {}", "!Integral {gain: 0.01}", "!FiniteDifference {}",
        "!Kalman {}", "!KnownTwist {}")
# µ = λ²Δt/4 (critically damped) for each λ of the constant-velocity table.
INTEGRAL_FOR_GAIN = {0.5: 0.0025, 1.0: 0.01, 2.0: 0.04}


def _text(name):
    with open(f"{DIAGRAMS}/{name}") as f:
        return f.read()


def _with(text, **fields):
    """``text`` with top-level fields replaced (appended: the last one wins in
    the runs below, so the original lines are removed first)."""
    lines = [line for line in text.splitlines()
             if line.split(":")[0] not in fields]
    return "\n".join(lines + [f"{k}: {v}" for k, v in fields.items()]) + "\n"


def _law_name(law):
    return law.split()[0].lstrip("!")


def _free_camera_constant_velocity():
    base = _text("free_camera_tracking_constant_velocity.yaml")
    s, Z = project_points(homogeneous(np.eye(3), [0, 0, 0.75]),
                          np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0],
                                    [-0.1, 0.1, 0]]))
    b = known_error_rate(point_interaction_matrix(s, Z),
                         homogeneous(np.eye(3), [0, 0, 0.75]), [0.02, 0, 0, 0, 0, 0])
    print("free camera, 2 cm/s across the optical axis: steady ‖e‖ (last 2 s of 30 s)")
    print(f"{'law':>18} " + " ".join(f"{'λ=' + str(g):>11}" for g in INTEGRAL_FOR_GAIN))
    for law in LAWS:
        row = []
        for gain, mu in INTEGRAL_FOR_GAIN.items():
            tracking = law.replace("0.01", str(mu))
            summary = free_camera.simulate(free_camera.load_scenario(data=_with(
                base, gain=gain, tracking=tracking, duration=30.0))).summary
            row.append(summary["steady_error_mean"])
        print(f"{_law_name(law):>18} " + " ".join(f"{v:11.3g}" for v in row))
        if law.startswith("!NoCompensation"):
            ratios = [v / (np.linalg.norm(b) / g) for v, g in zip(row, INTEGRAL_FOR_GAIN)]
            print(f"{'÷ ‖b/λ‖':>18} " + " ".join(f"{r:11.4f}" for r in ratios))
    print()


def _free_camera_sinusoid_and_noise():
    base = _text("free_camera_tracking_sinusoid.yaml")
    print("free camera, ±2 cm sinusoid, λ = 1: steady RMS pixel error [px] (last 4 s)")
    print(f"{'law':>18} {'0.2 Hz':>9} {'1 Hz':>9}")
    for law in LAWS:
        row = [free_camera.simulate(free_camera.load_scenario(data=_with(
            base.replace("frequency_hz: 0.5", f"frequency_hz: {f}"), tracking=law)))
            .summary["steady_pixel_error_rms"] for f in (0.2, 1.0)]
        print(f"{_law_name(law):>18} " + " ".join(f"{v:9.3g}" for v in row))
    print()
    base = _text("free_camera_tracking_constant_velocity.yaml")
    print("free camera, 2 cm/s, 0.5 px feature noise: steady RMS pixel error [px]")
    print(f"{'law':>18} {'true':>9} {'measured':>9}")
    for law in LAWS:
        summary = free_camera.simulate(free_camera.load_scenario(data=_with(
            base, tracking=law, feature_noise_px=0.5))).summary
        print(f"{_law_name(law):>18} {summary['steady_true_pixel_error_rms']:9.3g} "
              f"{summary['steady_pixel_error_rms']:9.3g}")
    print()


def _arm():
    print("rendered arm (dynamic, detector noise, λ = 3 at 30 Hz, µ = 0.075): steady RMS "
          "pixel error [px]")
    print(f"{'law':>18} {'2 cm/s':>9} {'sinusoid':>9} {'ms/step':>8}")
    for law in LAWS:
        row, per_step = [], []
        for name in ("arm_tracking_constant_velocity.yaml", "arm_tracking_sinusoid.yaml"):
            text = _with(_text(name), tracking=law.replace("0.01", "0.075"))
            start = time.perf_counter()
            result = arm_ibvs.simulate(arm_ibvs.load_scenario(data=text))
            per_step.append((time.perf_counter() - start) / result.summary["steps"])
            row.append(result.summary["steady_pixel_error_rms"])
        print(f"{_law_name(law):>18} " + " ".join(f"{v:9.3g}" for v in row)
              + f" {1e3 * np.mean(per_step):8.1f}")
    print()


if __name__ == "__main__":
    _free_camera_constant_velocity()
    _free_camera_sinusoid_and_noise()
    _arm()
