"""The two modes of the batched engine: every trace, or a campaign's summaries
(optionally split over worker processes)."""

import concurrent.futures
import multiprocessing

import numpy as np

from drake_vs.batch.engine import STATUSES, exact_inverse, run_batch
from drake_vs.batch.fast_inverse import fast_inverse
from drake_vs.batch.point_engine import has_point_path, run_point_summaries
from drake_vs.batch.records import SummaryRecorder, TraceRecorder
from drake_vs.batch.schemes import scheme_features
from drake_vs.batch.setup import resolve_batch
from drake_vs.checks import check_integer
from drake_vs.loops.runner import ServoRun
from drake_vs.loops.summary import RunResult, summarize_run

__all__ = ["BLOCK_SIZE", "POINT_BLOCK_SIZE", "VALUES_EVERY", "batch_summaries",
           "simulate_summaries", "simulate_traces"]

# The fast summaries take the exact cond(L̂) and σ_min of every VALUES_EVERY-th
# step (and of every step whose SINGULAR test needed the SVD).
VALUES_EVERY = 10
# Scenarios stepped together in summary mode: beyond, the step's arrays outgrow
# the cache (measured: 2.3 µs a scenario-step at 2500, 3.2 µs at 10000).
BLOCK_SIZE = 2500
# The same for the point path (point_engine.py), whose arrays are fewer: measured
# (2 shared cores, loaded) 1.6 µs at 500, 1.2 at 1000, 0.95 at 2500, 0.8 at 5000
# and at 10000.
POINT_BLOCK_SIZE = 5000


def simulate_traces(scenarios):
    """Runs the free-camera ``scenarios`` together; returns one RunResult each
    (trace and summary as ``free_camera.simulate`` gives them; the summary's
    ``message`` is None)."""
    batch = resolve_batch(scenarios)
    recorder = TraceRecorder(batch)
    features = scheme_features(batch.scheme, batch.goal)
    with np.errstate(invalid="ignore", divide="ignore"):
        codes, _ = run_batch(batch, features, inverse=exact_inverse, on_step=recorder,
                             drake_rounding=True)
    num_features = features_size(features, batch)
    results = []
    for scenario, trace, code in zip(scenarios, recorder.traces(num_features), codes):
        run = ServoRun(trace, STATUSES[code])
        results.append(RunResult(trace, summarize_run(run, scenario)))
    return results


def features_size(features, batch):
    """k, the size of the scheme's s, from its value at the goal."""
    X_CdO = batch.goal.X_CdO.GetAsMatrix4()[None]
    return features(X_CdO, batch.goal.s_star[None], batch.goal.Z_star[None]).s.shape[-1]


def batch_summaries(batch, exact=False):
    """The summaries of ``batch``, run BLOCK_SIZE (POINT_BLOCK_SIZE for the point
    path) scenarios at a time (the runs are
    independent; a block's arrays stay in the cache)."""
    size = POINT_BLOCK_SIZE if not exact and has_point_path(batch.scheme) else BLOCK_SIZE
    blocks = np.array_split(np.arange(batch.size), -(-batch.size // size))
    return [summary for block in blocks
            for summary in _block_summaries(batch.part(block), exact)]


def _block_summaries(batch, exact):
    recorder = SummaryRecorder(batch)
    if not exact and has_point_path(batch.scheme):
        with np.errstate(invalid="ignore", divide="ignore"):
            codes, steps = run_point_summaries(batch, recorder, VALUES_EVERY)
        return recorder.summaries(codes, steps, STATUSES)
    features = scheme_features(batch.scheme, batch.goal)
    with np.errstate(invalid="ignore", divide="ignore"):
        codes, steps = run_batch(batch, features, on_step=recorder,
                                 inverse=exact_inverse if exact else fast_inverse,
                                 drake_rounding=exact,
                                 values_every=1 if exact else VALUES_EVERY)
    return recorder.summaries(codes, steps, STATUSES)


def simulate_summaries(scenarios, *, workers=1, exact=False):
    """Runs the free-camera ``scenarios`` together; returns one dict each with
    exactly SUMMARY_KEYS: ``status`` (a RunStatus value, as trace mode and the
    Drake loop end), ``steps`` (the rows of its trace), ``e_norm_final`` and
    ``e_norm_max`` (‖e‖), ``translation_error_m`` and ``rotation_error_deg`` (the
    final X_CO against X_CO_desired, ``drake_vs.spatial.pose_error``),
    ``max_depth_ratio`` (max Z over the run / max(Z_initial, Z*), the depth
    limit's reference), ``min_singular_value`` (σ_min of L̂ over the run) and
    ``condition_number_max``. ``workers`` > 1 splits the batch over that many
    processes (started by spawn), each taking a contiguous part; the results do
    not depend on it.

    The statuses and steps are trace mode's. The other fields are too with
    ``exact=True`` (trace mode's arithmetic, slower); by default L̂⁺ and cond
    come from ``fast_inverse`` and the poses are batched, which changes them by
    rounding, amplified only where the loop itself amplifies rounding, and
    ``min_singular_value``, ``condition_number_max`` are taken over every
    VALUES_EVERY-th step (and the steps where the SVD was needed)."""
    workers = check_integer("workers", workers, minimum=1)
    scenarios = list(scenarios)
    if workers == 1 or len(scenarios) < 2:
        return batch_summaries(resolve_batch(scenarios), exact)
    count = min(workers, len(scenarios))
    # An executor, not a Pool: a worker that dies fails the call, where a Pool
    # would start another and wait forever.
    with concurrent.futures.ProcessPoolExecutor(
            count, mp_context=multiprocessing.get_context("spawn")) as pool:
        # The workers start (and import) while this process checks the scenarios.
        for _ in range(count):
            pool.submit(_started)
        try:
            batch = resolve_batch(scenarios)
        except ValueError:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        parts = np.array_split(np.arange(batch.size), count)
        results = list(pool.map(batch_summaries, [batch.part(part) for part in parts],
                                [exact] * len(parts)))
    return [summary for part in results for summary in part]


def _started():
    """A worker's first task: nothing but its start (the imports of this module)."""
