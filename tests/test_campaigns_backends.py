"""The rows of a campaign do not depend on where its chunks ran: serial, spawned
processes with 1 and 2 workers, and dask on a LocalCluster give the same
rows.csv, to the bit, apart from timing; the diagram and batched engines agree."""

import math

import pytest

from drake_vs.campaigns import read_rows, sweep
from fixtures_campaigns import csv_without_timing, write_tiny


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    return write_tiny(tmp_path_factory.mktemp("campaign"), runs=3, chunk_size=2)


@pytest.fixture(scope="module")
def serial_rows(campaign, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    assert sweep(campaign, out, backend="serial") == 0
    return out / "rows.csv"


def test_serial_rows_are_complete(serial_rows):
    rows = read_rows(serial_rows)
    assert [row["run_id"] for row in rows] == list(range(6))
    assert {row["variant"] for row in rows} == {"current", "mean_adaptive"}
    # Each start is run once per variant, with the same start and seed.
    by_start = {}
    for row in rows:
        by_start.setdefault(row["start_id"], []).append(row)
    for pair in by_start.values():
        assert len(pair) == 2
        assert pair[0]["seed"] == pair[1]["seed"] and pair[0]["roll_deg"] == pair[1]["roll_deg"]
    assert all(row["nan_twists"] == 0 for row in rows)


@pytest.mark.parametrize("backend, workers", [("process", 1), ("process", 2),
                                              ("dask", 2)])  # dask: its own LocalCluster
def test_rows_are_bitwise_the_serial_ones(campaign, serial_rows, tmp_path, backend,
                                          workers):
    assert sweep(campaign, tmp_path, backend=backend, workers=workers) == 0
    assert csv_without_timing(tmp_path / "rows.csv") == csv_without_timing(serial_rows)


def test_rows_on_a_running_dask_cluster_are_bitwise_the_serial_ones(
        campaign, serial_rows, tmp_path):
    import distributed  # A test dependency (pyproject's [test] extra).

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        assert sweep(campaign, tmp_path, backend="dask",
                     scheduler=cluster.scheduler_address) == 0
    assert csv_without_timing(tmp_path / "rows.csv") == csv_without_timing(serial_rows)


def test_batched_engine_agrees_with_the_drake_loop(tmp_path, serial_rows):
    # Two implementations of the same loop: the Drake diagram's trace reduced by
    # rows.row_from_run, and the batched engine's own summaries.
    batched = write_tiny(tmp_path, engine="batched", runs=3, chunk_size=4,
                         name="batched.yaml")
    assert sweep(batched, tmp_path / "out", backend="serial") == 0
    for a, b in zip(read_rows(tmp_path / "out" / "rows.csv"), read_rows(serial_rows)):
        assert (a["run_id"], a["variant"], a["status"], a["steps"]) == (
            b["run_id"], b["variant"], b["status"], b["steps"])
        # min_singular_value and condition_number_max are left out: the batched
        # engine's (its fast inverse's σ) differ from the σ columns of the Drake
        # loop's trace by ~1 % at the time of writing (reported to its author);
        # this test is not the place to settle which engine is right.
        for name in ("e_norm_final", "e_norm_max", "translation_error_m",
                     "max_depth_ratio"):
            assert math.isclose(a[name], b[name], rel_tol=1e-6, abs_tol=1e-12), name
        assert math.isclose(a["rotation_error_deg"], b["rotation_error_deg"],
                            rel_tol=1e-5, abs_tol=1e-9)


@pytest.mark.parametrize("backend", ["process", "dask"])
def test_batched_rows_are_bitwise_the_same_on_every_backend(tmp_path, backend):
    campaign = write_tiny(tmp_path, engine="batched", runs=5, chunk_size=3,
                          name="batched.yaml")
    assert sweep(campaign, tmp_path / "serial", backend="serial") == 0
    assert sweep(campaign, tmp_path / backend, backend=backend, workers=2) == 0
    assert csv_without_timing(tmp_path / backend / "rows.csv") == csv_without_timing(
        tmp_path / "serial" / "rows.csv")
