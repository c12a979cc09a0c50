"""Benchmark of the batched free-camera engine (drake_vs.batch): figures, not
pass/fail.

Scenario: diagrams/free_camera_tutorial.yaml (IbvsPoints, interaction current,
λ = 0.5, stop at ‖e‖ < 1e-6, at most 1000 steps) from N seeded random starts
around it (``random_starts``: ±60° about the optical axis, ±10° tilt, 0.6–1.2 m).
Printed:

batched_ibvs_scenario_steps_per_s   Σ steps of the N runs / wall seconds of
                                    ``simulate_summaries`` (summary mode), for
                                    N = 1, 100, 10000 and workers = 1, 2 (spawned
                                    processes, each half the batch, stepped
                                    POINT_BLOCK_SIZE runs at a time); ``engine``
                                    excludes resolving the scenarios (their
                                    checks, once, before any step; spawning and
                                    pickling stay in); ``stepping`` at
                                    N = 10000 is the stepping alone: the batch
                                    resolved and the worker processes started
                                    beforehand, Σ steps / wall seconds of the
                                    workers' runs (with the results' return).
batched_ibvs_generic_steps_per_s    the same Σ steps / wall seconds at N = 10000,
                                    one process, through the generic engine
                                    (``run_batch`` with ``fast_inverse``, as
                                    summary mode ran IbvsPoints before its point
                                    path): the before of the same run.
batched_step_breakdown_us           at N = 10000 (no run finished: the first
                                    STEPS steps), the µs of one step in each
                                    phase (PHASES) of summary mode's point path
                                    (``run_point_summaries``, POINT_BLOCK_SIZE
                                    runs at a time, as ``simulate_summaries``
                                    steps them);
                                    then the same of the generic ``run_batch`` in
                                    one block, its inverse split into L̂⁺ (normal
                                    equations and the bound that proves the
                                    status) and the exact cond(L̂), σ_min
                                    (eigenvalues, taken every VALUES_EVERY-th
                                    step: amortised).

The machine's cores are shared: figures are medians of REPEATS runs where
repeated, and noisy.
"""

import argparse
import concurrent.futures
import multiprocessing
import dataclasses
import pathlib
import time

import numpy as np

from drake_vs.batch import resolve_batch, simulate_summaries
from drake_vs.batch.engine import PHASES, run_batch
from drake_vs.batch.engine import STATUSES
from drake_vs.batch.fast_inverse import fast_inverse
from drake_vs.batch.point_engine import run_point_summaries
from drake_vs.batch.random_starts import random_starts
from drake_vs.batch.records import SummaryRecorder
from drake_vs.batch.run import (BLOCK_SIZE, POINT_BLOCK_SIZE, VALUES_EVERY,
                                batch_summaries)
from drake_vs.batch.schemes import scheme_features
from drake_vs.diagrams import free_camera
from drake_vs.features.points import project_points

REPO = pathlib.Path(__file__).resolve().parents[1]

REPEATS = 3
STEPS = 40


def _starts(count, **changes):
    tutorial = free_camera.load_scenario(
        filename=str(REPO / "diagrams" / "free_camera_tutorial.yaml"))
    return random_starts(dataclasses.replace(tutorial, **changes), count, seed=0,
                         max_rotation_deg=60.0, max_tilt_deg=10.0, distance=(0.6, 1.2))


def throughput(N, workers, repeats):
    scenarios = _starts(N)
    walls, resolves = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        resolve_batch(scenarios)
        resolves.append(time.perf_counter() - start)
        start = time.perf_counter()
        summaries = simulate_summaries(scenarios, workers=workers)
        walls.append(time.perf_counter() - start)
    steps = sum(s["steps"] for s in summaries)
    wall, resolve = float(np.median(walls)), float(np.median(resolves))
    statuses = sorted({s["status"] for s in summaries})
    print(f"batched_ibvs_scenario_steps_per_s: N={N} workers={workers} "
          f"{steps / wall:,.0f} (engine {steps / (wall - resolve):,.0f}; "
          f"{steps} steps in {wall:.2f} s, resolve {resolve:.2f} s; {statuses})")


def stepping_throughput(N, workers, repeats):
    """Σ steps / wall seconds of the stepping alone, in ``workers`` processes
    started (and warmed up) beforehand, each a contiguous part."""
    batch = resolve_batch(_starts(N))
    parts = [batch.part(p) for p in np.array_split(np.arange(N), workers)]
    walls = []
    with concurrent.futures.ProcessPoolExecutor(
            workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        list(pool.map(batch_summaries, [b.part(np.arange(1)) for b in parts]))  # Imports.
        for _ in range(repeats):
            start = time.perf_counter()
            results = list(pool.map(batch_summaries, parts))
            walls.append(time.perf_counter() - start)
    steps = sum(s["steps"] for part in results for s in part)
    wall = float(np.median(walls))
    print(f"batched_ibvs_scenario_steps_per_s: N={N} workers={workers} stepping "
          f"{steps / wall:,.0f} ({steps} steps in {wall:.2f} s)")


def generic_throughput(N, repeats):
    """Summary mode's figure through the generic engine, block by block."""
    batch = resolve_batch(_starts(N))
    features = scheme_features(batch.scheme, batch.goal)
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        steps = 0
        for block in np.array_split(np.arange(N), -(-N // BLOCK_SIZE)):
            part = batch.part(block)
            recorder = SummaryRecorder(part)
            with np.errstate(invalid="ignore", divide="ignore"):
                codes, counts = run_batch(part, features, inverse=fast_inverse,
                                          on_step=recorder, values_every=VALUES_EVERY)
            recorder.summaries(codes, counts, STATUSES)
            steps += int(counts.sum())
        walls.append(time.perf_counter() - start)
    wall = float(np.median(walls))
    print(f"batched_ibvs_generic_steps_per_s: N={N} workers=1 engine {steps / wall:,.0f} "
          f"({steps} steps in {wall:.2f} s)")


def _point_phases(batch):
    """The phases of the point path over POINT_BLOCK_SIZE blocks of ``batch``."""
    phases = {}
    for block in np.array_split(np.arange(batch.size), -(-batch.size // POINT_BLOCK_SIZE)):
        part = batch.part(block)
        with np.errstate(invalid="ignore", divide="ignore"):
            _, steps = run_point_summaries(part, SummaryRecorder(part), VALUES_EVERY,
                                           phases=phases)
        assert steps.min() == STEPS, "a run ended: not every step at N"
    return phases


def breakdown(N=10000):
    batch = resolve_batch(_starts(N, max_steps=STEPS))
    features = scheme_features(batch.scheme, batch.goal)
    points = [_point_phases(batch) for _ in range(REPEATS)]
    per_step = {name: 1e6 * np.median([r[name] for r in points]) / STEPS for name in PHASES}
    total = sum(per_step.values())
    print(f"batched_step_breakdown_us: N={N} total {total:,.0f} µs/step "
          f"({1e3 * total / N:.0f} ns/scenario-step; point path, blocks of "
          f"{POINT_BLOCK_SIZE})")
    for name in PHASES:
        print(f"  {name:24s} {per_step[name]:8,.0f}")
    runs = []
    for _ in range(REPEATS):
        phases = {}
        with np.errstate(invalid="ignore", divide="ignore"):
            _, steps = run_batch(batch, features, inverse=fast_inverse,
                                 on_step=SummaryRecorder(batch),
                                 values_every=VALUES_EVERY, phases=phases)
        assert steps.min() == STEPS, "a run ended: not every step at N"
        runs.append(phases)
    per_step = {name: 1e6 * np.median([r[name] for r in runs]) / STEPS for name in PHASES}
    X_CO = batch.X_WO  # The starts (X_WC(0) = I): one step's L̂.
    s, Z = project_points(X_CO, batch.setup.p_OP)
    L = features(X_CO, s, Z).L
    pinv = _median_us(lambda: fast_inverse(L, values=False))
    with_values = _median_us(lambda: fast_inverse(L, values=True))
    total = sum(per_step.values())
    print(f"batched_step_breakdown_us_generic: N={N} total {total:,.0f} µs/step "
          f"({1e3 * total / N:.0f} ns/scenario-step; run_batch, one block)")
    for name in PHASES:
        print(f"  {name:24s} {per_step[name]:8,.0f}")
    print(f"    of which L̂⁺ + status bound {pinv:8,.0f}; exact cond, σ_min "
          f"{with_values - pinv:,.0f} when taken, {(with_values - pinv) / VALUES_EVERY:,.0f} "
          f"amortised (every {VALUES_EVERY}th step)")


def _median_us(function):
    times = []
    for _ in range(REPEATS + 2):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e6 * float(np.median(times))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 1 and 100 only")
    args = parser.parse_args()
    for N in (1, 100) if args.quick else (1, 100, 10000):
        for workers in (1, 2) if N >= 100 else (1,):
            throughput(N, workers, REPEATS)
    if not args.quick:
        stepping_throughput(10000, 2, REPEATS)
        generic_throughput(10000, 1)
        breakdown()


if __name__ == "__main__":
    main()
