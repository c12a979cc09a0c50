"""The LQG law against the proportional one on noisy image points (``make bench``):
figures, not pass/fail (34.5.1: the cost Σ eᵀQe + vᵀRv trades the error against
the robot's motion).

For feature noise σ = 0.5, 1, 2 px on the ViSP tutorial start (diagrams/
free_camera_lqg.yaml), and λ = 0.25 … 2 (the proportional law's gain; the LQG's R
is the one at which its LQR is that λ, Q = I), each run is judged on the true
(noise-free) image error:

steady_px    RMS of the true pixel error over the last second of the 60 s run;
t_1px_s      the first time the true error is below 1 px;
motion       ∫‖v‖ dt over the run (m/s and rad/s summed as one norm).

Prints the table and draws steady_px against t_1px_s for both laws at each σ in
outputs/bench/lqg_sweep.png.
"""

import dataclasses
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_vs.diagrams.free_camera import load_scenario, simulate  # noqa: E402
from drake_vs.loops.law_configs import Lqg, Proportional  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOISE_PX = (0.5, 1.0, 2.0)
GAINS = (0.25, 0.5, 1.0, 2.0)
TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]


def _metrics(scenario):
    trace = simulate(scenario).trace
    true = trace["true_pixel_error_rms"]
    last = true[-int(round(1.0 / scenario.period)):]
    below = np.flatnonzero(true < 1.0)
    return (float(np.sqrt(np.mean(last ** 2))),
            float(below[0] * scenario.period) if below.size else float("nan"),
            float(np.sum(np.linalg.norm(trace[TWIST], axis=1)) * scenario.period))


def main():
    base = load_scenario(filename=ROOT / "diagrams" / "free_camera_lqg.yaml")
    rows = []
    print("lqg_sweep: true image error of the proportional law and the LQG law, "
          "ViSP tutorial start, 60 s")
    print(f"{'σ px':>5} {'λ':>5} {'law':>12} {'steady_px':>10} {'t_1px_s':>8} "
          f"{'motion':>8}")
    for sigma in NOISE_PX:
        for gain in GAINS:
            for name, law in (("proportional", Proportional()),
                              ("lqg", Lqg(measurement_noise_px=sigma))):
                steady, t1, motion = _metrics(dataclasses.replace(
                    base, gain=gain, law=law, feature_noise_px=sigma))
                rows.append((sigma, gain, name, steady, t1, motion))
                print(f"{sigma:5.1f} {gain:5.2f} {name:>12} {steady:10.4f} {t1:8.2f} "
                      f"{motion:8.3f}")
    for sigma in NOISE_PX:
        ratios = [lqg[3] / p[3] for p, lqg in zip(rows, rows[1:])
                  if p[0] == sigma and p[2] == "proportional" and lqg[2] == "lqg"]
        print(f"lqg_steady_ratio_sigma_{sigma:g}px: "
              f"{min(ratios):.3f}–{max(ratios):.3f}")
    figure, axes = plt.subplots(1, len(NOISE_PX), figsize=(15, 4.5))
    for ax, sigma in zip(axes, NOISE_PX):
        for name, style in (("proportional", "o-"), ("lqg", "s-")):
            chosen = [r for r in rows if r[0] == sigma and r[2] == name]
            ax.plot([r[4] for r in chosen], [r[3] for r in chosen], style, label=name)
            for r in chosen:
                ax.annotate(f"λ={r[1]:g}", (r[4], r[3]), fontsize=7)
        ax.set_xlabel("time to 1 px true error (s)")
        ax.set_ylabel("steady true RMS error (px)")
        ax.set_yscale("log")
        ax.set_title(f"feature noise σ = {sigma:g} px")
        ax.grid(True, alpha=0.3)
        ax.legend()
    out = ROOT / "outputs" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    figure.tight_layout()
    figure.savefig(out / "lqg_sweep.png", dpi=100)
    print(f"lqg_sweep_plot: {out / 'lqg_sweep.png'}")


if __name__ == "__main__":
    main()
