"""``drake-vs sweep CAMPAIGN.yaml --out DIR``: runs a campaign chunk by chunk,
appending each chunk's rows to DIR/rows.csv as it finishes (an interrupted
campaign keeps them, and the same command resumes it), then rewrites rows.csv
sorted by run_id and writes campaign.json, census.csv, basin.png and, for a
fault campaign, faults.png and faults.md."""

import collections
import dataclasses
import datetime
import hashlib
import importlib.metadata
import importlib.util
import json
import os
import platform

from drake_vs.campaigns.backends import BACKENDS, WorkerLost, run_chunks
from drake_vs.campaigns.config import load_campaign
from drake_vs.campaigns.engines import check_campaign_scenarios
from drake_vs.campaigns.plots import write_basin, write_census, write_fault_report
from drake_vs.campaigns.progress import Progress
from drake_vs.campaigns.rows import append_rows, read_rows, write_sorted
from drake_vs.campaigns.sampling import plan_runs
from drake_vs.checks import check_choice, check_integer

__all__ = ["EXIT_INTERRUPTED", "EXIT_WORKER_LOST", "FORMATS", "sweep"]

FORMATS = ("csv", "parquet")
EXIT_INTERRUPTED = 130
EXIT_WORKER_LOST = 3
_PACKAGES = {"drake": "drake", "numpy": "numpy", "opencv": "opencv-python-headless",
             "matplotlib": "matplotlib"}


def _versions(backend):
    versions = {"python": platform.python_version()}
    packages = dict(_PACKAGES, **({"dask": "dask", "distributed": "distributed"}
                                  if backend == "dask" else {}))
    for name, distribution in packages.items():
        try:
            versions[name] = importlib.metadata.version(distribution)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def _fingerprint(campaign_file, scenario_path):
    digest = hashlib.sha256()
    for path in (campaign_file, scenario_path):
        with open(path, "rb") as f:
            digest.update(f.read())
    return digest.hexdigest()


def _now():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _chunks(campaign, specs, done):
    """The runs not in ``done``, cut at fixed multiples of chunk_size of run_id
    (never by the worker count), so a chunk holds the same runs on any backend."""
    chunks = collections.OrderedDict()
    for spec in specs:
        if spec.run_id not in done:
            chunks.setdefault(spec.run_id // campaign.chunk_size, []).append(spec)
    return list(chunks.values())


def _check_arguments(backend, workers, fmt, scheduler):
    check_choice("--backend", backend, BACKENDS)
    if scheduler is not None and backend != "dask":
        raise ValueError(f"--scheduler: a dask scheduler's address is for --backend "
                         f"dask, not {backend}")
    check_integer("--workers", workers, minimum=1, maximum=1024)
    check_choice("--format", fmt, FORMATS)
    if fmt == "parquet" and importlib.util.find_spec("pyarrow") is None:
        raise ValueError("--format parquet needs pyarrow, which drake_vs does not "
                         "depend on: pip install pyarrow, or use --format csv")


def sweep(campaign_file, out, *, backend="process", workers=1, scheduler=None,
          fmt="csv", stream=None):
    """Runs (or resumes) the campaign; returns the exit code: 0 when every run
    has its row, EXIT_INTERRUPTED (Ctrl-C, SIGTERM) or EXIT_WORKER_LOST with the
    finished rows kept. Raises ValueError (one line, naming the field) for a bad
    campaign or argument, before anything runs."""
    _check_arguments(backend, workers, fmt, scheduler)
    campaign = load_campaign(campaign_file)
    check_campaign_scenarios(campaign)
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"--out {out}: exists and is not a folder")
    os.makedirs(out, exist_ok=True)
    rows_path, info_path = os.path.join(out, "rows.csv"), os.path.join(out, "campaign.json")
    fingerprint = _fingerprint(campaign_file, campaign.scenario_path)
    previous = {}
    if os.path.exists(info_path):
        with open(info_path) as f:
            previous = json.load(f)
        if previous.get("fingerprint") != fingerprint:
            raise ValueError(f"--out {out}: holds the rows of another campaign (or of an "
                             f"edited one); give another folder")
    rows = read_rows(rows_path)
    write_sorted(rows_path, rows)  # Drops a line an interruption cut short.
    specs = plan_runs(campaign)
    done = {row["run_id"] for row in rows}
    info = {"campaign": dataclasses.asdict(campaign), "campaign_file": str(campaign_file),
            "seed": campaign.seed, "fingerprint": fingerprint, "backend": backend,
            "workers": workers, "versions": _versions(backend), "start_time": _now(),
            "first_start_time": previous.get("first_start_time") or _now(),
            "end_time": None, "runs": len(specs), "state": "running"}

    def write_info(state, rows):
        info.update(state=state, end_time=_now(), rows_written=len(rows),
                    counts=dict(collections.Counter(row["status"] for row in rows)))
        with open(info_path, "w") as f:
            json.dump(info, f, indent=2, default=str)

    write_info("running", rows)
    progress = Progress(len(specs), already=len(done), stream=stream)
    resume = (f"rerun the same command to resume: drake-vs sweep {campaign_file} "
              f"--out {out}")
    try:
        for chunk_rows in run_chunks(campaign, _chunks(campaign, specs, done),
                                     backend=backend, workers=workers,
                                     scheduler=scheduler):
            append_rows(rows_path, chunk_rows)
            rows.extend(chunk_rows)
            progress.update(len(chunk_rows))
    except KeyboardInterrupt:
        progress.close()
        write_info("interrupted", rows)
        print(f"interrupted: {len(rows)} of {len(specs)} runs are in {rows_path}; "
              f"{resume}", file=progress.stream)
        return EXIT_INTERRUPTED
    except WorkerLost as e:
        progress.close()
        write_info("worker_lost", rows)
        print(f"{e}: {len(rows)} of {len(specs)} runs are in {rows_path}; {resume}",
              file=progress.stream)
        return EXIT_WORKER_LOST
    progress.close()
    rows = write_sorted(rows_path, rows, fmt)
    write_census(rows, os.path.join(out, "census.csv"))
    write_basin(rows, os.path.join(out, "basin.png"))
    if campaign.faults:
        write_fault_report(rows, os.path.join(out, "faults.png"),
                           os.path.join(out, "faults.md"))
    write_info("done", rows)
    counts = ", ".join(f"{k} {v}" for k, v in sorted(info["counts"].items()))
    print(f"{campaign.name}: {len(rows)} runs ({counts}); outputs in {out}/",
          file=progress.stream)
    return 0
