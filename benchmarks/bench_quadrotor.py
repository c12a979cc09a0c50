"""The quadrotor's visual loop (34.10, [71]) (``make bench``): the de-rotated
IBVS against the naive loop on the raw image, at two gains; a biased, noisy IMU;
a constant wind. Figures, not pass/fail; 320×240, the continuous plant.

peak_e      the largest ‖e‖ of the features the law servoes (de-rotated or raw)
            over ‖e‖ at the start (> 1: the error grew before it fell)
t_conv      the time ‖e‖ fell below stop_error, or the status that ended it
peak_tilt   the body's largest tilt [deg]
pos_mm      the camera centre's final distance from the goal [mm]
px          the final RMS pixel error of the raw image [px]
rt          simulated seconds per wall-clock second (rendering included)
"""

import time

import numpy as np

from drake_vs.diagrams import quadrotor_ibvs

DIAGRAMS = quadrotor_ibvs.__file__.rsplit("/", 1)[0]


def _text(name, **fields):
    with open(f"{DIAGRAMS}/{name}") as f:
        lines = f.read().splitlines()
    lines = [line for line in lines if line.split(":")[0] not in fields]
    return "\n".join(lines + [f"{k}: {v}" for k, v in fields.items()]) + "\n"


CASES = (
    ("de-rotated, λ = 0.6", "quadrotor_ibvs.yaml", {}),
    ("naive, λ = 0.6", "quadrotor_ibvs_naive.yaml", {}),
    ("de-rotated, λ = 1.0", "quadrotor_ibvs.yaml", {"gain": "1.0"}),
    ("naive, λ = 1.0", "quadrotor_ibvs_naive.yaml", {"gain": "1.0"}),
    ("de-rotated, IMU 0.2° noise, 1° bias", "quadrotor_ibvs_imu.yaml", {}),
    ("de-rotated, 0.5 N wind", "quadrotor_ibvs_wind.yaml", {}),
    ("naive, 0.5 N wind", "quadrotor_ibvs_wind.yaml", {"derotation": "false"}),
)


def main():
    print(f"{'case':38} {'peak_e':>7} {'t_conv':>14} {'peak_tilt':>9} {'pos_mm':>7} "
          f"{'px':>6} {'rt':>5}")
    for label, name, fields in CASES:
        scenario = quadrotor_ibvs.load_scenario(data=_text(name, **fields))
        start = time.perf_counter()
        result = quadrotor_ibvs.simulate(scenario)
        wall = time.perf_counter() - start
        s, e = result.summary, result.trace["e_norm"]
        t_conv = (f"{s['final_time']:.2f} s" if s["status"] == "converged"
                  else f"{s['status']} {s['final_time']:.1f}")
        print(f"{label:38} {np.nanmax(e) / e[0]:7.3f} {t_conv:>14} "
              f"{s['peak_tilt_deg']:9.2f} {s['final_position_error_mm']:7.1f} "
              f"{s['final_pixel_error_rms']:6.2f} {s['final_time'] / wall:5.2f}")


if __name__ == "__main__":
    main()
