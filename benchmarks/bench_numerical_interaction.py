"""Accuracy of the numerical L̂ (34.2.9) against the analytic L (34.12)
(``make bench``): figures, not pass/fail.

At the ViSP tutorial's start pose (diagrams/free_camera_tutorial.yaml: its 4 points,
ᶜX_o), the camera is moved by exp(Δv) for each probe Δv of amplitude δ along the
six twist axes, and the exact projections give B. Printed: the relative errors
‖L̂ − L‖/‖L‖ of B A⁺ (34.18) and ‖L̂⁺ − L⁺‖/‖L⁺‖ of A B⁺ (34.19), the latter with B
truncated to rank 6 and with a plain pinv (numpy's default rcond), for one-sided
and ± symmetric probes; the symmetric "rank 6" columns fit the central differences
of the pairs, "raw" the 12 columns as they are. Last two ("1s12"): one-sided with
N = 12 > k = 8 directions (the chapter's N > k for 34.19: the 6 axes and 6 more).
Then the wall time of one batch estimate and of one Broyden update.
"""

import pathlib
import statistics
import time

import numpy as np

from drake_vs.diagrams.free_camera import load_scenario
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.interaction.numerical import (batch_interaction, batch_interaction_pinv,
                                            broyden_update, probe_twists)
from drake_vs.spatial import inverse_pose, se3_exp

DIAGRAMS = pathlib.Path(__file__).resolve().parents[1] / "diagrams"
DELTAS = (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6)
COLUMNS = ("1s BA⁺", "1s AB⁺ r6", "1s AB⁺ pinv", "± BA⁺", "± AB⁺ r6",
           "± AB⁺ raw pinv", "1s12 AB⁺ r6", "1s12 AB⁺ pinv")


def _relative(M, truth):
    return np.linalg.norm(M - truth) / np.linalg.norm(truth)


def error_row(X_CO, p_OP, delta):
    """The relative errors of COLUMNS at one δ."""
    s0, Z0 = project_points(X_CO, p_OP)
    L = point_interaction_matrix(s0, Z0)
    L_pinv = np.linalg.pinv(L)

    def changes(A):
        return np.stack([project_points(inverse_pose(se3_exp(a, 1.0)) @ X_CO, p_OP)[0]
                         - s0 for a in A.T], axis=1)

    one_sided = probe_twists(6, delta, "one_sided")
    symmetric = probe_twists(6, delta, "symmetric")
    twelve = probe_twists(12, delta, "one_sided")
    B1, Bs, B12 = changes(one_sided), changes(symmetric), changes(twelve)
    return (_relative(batch_interaction(one_sided, B1), L),
            _relative(batch_interaction_pinv(one_sided, B1), L_pinv),
            _relative(one_sided @ np.linalg.pinv(B1), L_pinv),
            _relative(batch_interaction(symmetric, Bs), L),
            _relative(batch_interaction_pinv(symmetric, Bs), L_pinv),
            _relative(symmetric @ np.linalg.pinv(Bs), L_pinv),
            _relative(batch_interaction_pinv(twelve, B12), L_pinv),
            _relative(twelve @ np.linalg.pinv(B12), L_pinv))


def median_us(function, n=2000):
    times = []
    for _ in range(n):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e6 * statistics.median(times)


def main():
    tutorial = load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")
    p_OP = np.array(tutorial.target_points)
    X_CO = tutorial.X_CO_initial.GetDeterministicValue().GetAsMatrix4()
    print("numerical_interaction: relative error of B A⁺ (34.18) and A B⁺ (34.19) "
          "vs δ, ViSP tutorial start pose")
    print(f"{'δ':>7} " + " ".join(f"{name:>14}" for name in COLUMNS))
    for delta in DELTAS:
        row = error_row(X_CO, p_OP, delta)
        print(f"{delta:7.0e} " + " ".join(f"{value:14.2e}" for value in row))
    A = probe_twists(6, 1e-3, "symmetric")
    B = np.random.default_rng(0).normal(size=(8, 12))
    print(f"numerical_interaction_batch_us: "
          f"{median_us(lambda: batch_interaction_pinv(A, B)):.1f}")
    L_hat, delta_s, delta_v = B[:, :6], B[:, 0], A[:, 0]
    print(f"numerical_interaction_broyden_us: "
          f"{median_us(lambda: broyden_update(L_hat, delta_s, delta_v)):.1f}")


if __name__ == "__main__":
    main()
