"""An interrupted campaign keeps the chunks that finished and the same command
resumes it: Ctrl-C (SIGINT to ``drake-vs sweep``) gives exit code 130 and says
how to resume; a worker process killed mid-run breaks the pool, which is
handled (exit 3, rows kept). The resumed rows.csv equals an uninterrupted one's
apart from timing."""

import os
import signal
import subprocess
import sys
import time

import pytest

from drake_vs.campaigns import read_rows, sweep
from fixtures_campaigns import csv_without_timing, write_tiny

RUNS = 12  # Starts; two variants: 24 rows in chunks of 2.


def _command(campaign, out, *extra):
    return [sys.executable, "-m", "drake_vs", "sweep", str(campaign), "--out", str(out),
            *extra]


def _rows_written(path):
    if not path.exists():
        return 0
    return max(0, len(path.read_text().splitlines()) - 1)


def _wait_for_rows(process, path, count, timeout=120):
    deadline = time.monotonic() + timeout
    while _rows_written(path) < count:
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no rows appeared"
        time.sleep(0.02)


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    return write_tiny(tmp_path_factory.mktemp("campaign"), runs=RUNS, chunk_size=2,
                      max_steps=1000)


@pytest.fixture(scope="module")
def uninterrupted(campaign, tmp_path_factory):
    out = tmp_path_factory.mktemp("uninterrupted")
    assert sweep(campaign, out, backend="serial") == 0
    return out / "rows.csv"


def _worker_pids(pid):
    """The spawned pool workers among ``pid``'s children (not the resource
    tracker)."""
    children = []
    for task in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{task}/children") as f:
            children += [int(p) for p in f.read().split()]
    workers = []
    for child in children:
        with open(f"/proc/{child}/cmdline", "rb") as f:
            cmdline = f.read()
        if b"spawn_main" in cmdline and b"resource_tracker" not in cmdline:
            workers.append(child)
    return workers


def test_ctrl_c_then_resume_equals_an_uninterrupted_run(campaign, uninterrupted,
                                                        tmp_path):
    rows_path = tmp_path / "rows.csv"
    process = subprocess.Popen(_command(campaign, tmp_path, "--backend", "serial"),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_rows(process, rows_path, 2)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert "rerun the same command to resume" in stdout
    assert "Traceback" not in stderr
    kept = read_rows(rows_path)
    assert 2 <= len(kept) < 2 * RUNS  # A real interruption: some rows, not all.
    done = subprocess.run(_command(campaign, tmp_path, "--backend", "serial"),
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"{2 * RUNS} runs" in done.stdout
    assert csv_without_timing(rows_path) == csv_without_timing(uninterrupted)
    # The rows kept were not run again: their timings are the first session's.
    again = {row["run_id"]: row["wall_s"] for row in read_rows(rows_path)}
    assert all(again[row["run_id"]] == row["wall_s"] for row in kept)


def test_a_killed_worker_keeps_the_finished_rows(campaign, uninterrupted, tmp_path):
    rows_path = tmp_path / "rows.csv"
    process = subprocess.Popen(_command(campaign, tmp_path, "--backend", "process",
                                        "--workers", "1"),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_rows(process, rows_path, 2)
    workers = _worker_pids(process.pid)
    assert workers
    os.kill(workers[0], signal.SIGKILL)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 3, (stdout, stderr)
    assert "worker process died" in stdout and "resume" in stdout
    kept = read_rows(rows_path)
    assert 2 <= len(kept) < 2 * RUNS
    assert sweep(campaign, tmp_path, backend="serial") == 0
    assert csv_without_timing(rows_path) == csv_without_timing(uninterrupted)


def test_another_campaign_in_the_same_folder_is_refused(campaign, uninterrupted,
                                                       tmp_path):
    other = write_tiny(tmp_path, runs=RUNS + 1, name="other.yaml")
    out = uninterrupted.parent
    with pytest.raises(ValueError, match="another campaign"):
        sweep(other, out, backend="serial")
