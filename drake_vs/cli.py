"""The command line: ``drake-vs run SCENARIO.yaml --out DIR``.

Exit codes: 2 for a scenario refused before the run (one line on stderr, nothing
written), 0 for a run that ended with any servo status, 3 when its simulation
failed and 130 when it was interrupted (Ctrl-C, SIGTERM); every run that started
has written its outputs, with the status that says what happened.
"""

import argparse
import contextlib
import importlib
import logging
import os
import signal
import sys

import yaml
from pydrake.common.yaml import yaml_load_file

from drake_vs.checks import check_positive
from drake_vs.loops.yaml_checks import yaml_error_text
from drake_vs.loops.status import EXIT_CODES, RunStatus

__all__ = ["main"]


def _diagram_module(filename):
    from drake_vs.diagrams import DIAGRAMS

    if os.path.isdir(filename):
        raise ValueError(f"{filename}: is a folder, not a scenario YAML file")
    if not os.path.exists(filename):
        raise ValueError(f"{filename}: no such file")
    try:
        data = yaml_load_file(str(filename)) or {}
    except (yaml.YAMLError, RuntimeError) as e:
        raise ValueError(yaml_error_text(filename, e)) from None
    name = data.get("diagram") if isinstance(data, dict) else None
    if not isinstance(name, str) or name not in DIAGRAMS:
        raise ValueError(
            f"{filename}: field 'diagram' must be one of {sorted(DIAGRAMS)}, got {name!r}")
    return importlib.import_module(DIAGRAMS[name])


def _check_out(out):
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"--out {out}: exists and is not a folder")
    parent = os.path.dirname(os.path.abspath(out))
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    if not os.access(parent, os.W_OK):
        raise ValueError(f"--out {out}: {parent} is not writable")


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """SIGTERM ends a run the way Ctrl-C does: as KeyboardInterrupt."""
    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_command(args):
    module = _diagram_module(args.scenario)
    _check_out(args.out)
    scenario = module.load_scenario(filename=args.scenario)
    if args.max_wall_s is not None:
        scenario.max_wall_s = check_positive("--max-wall-s", args.max_wall_s,
                                             allow_inf=True)
    with _sigterm_as_interrupt():
        summary = module.run(scenario, args.out,
                             **({"meshcat": True} if args.meshcat else {}))
    status = RunStatus(summary["status"])
    print(f"{args.scenario}: {status} after {summary['steps']} steps, "
          f"final error {summary['final_error']:.3g}; outputs in {args.out}/")
    if summary.get("message"):
        print(f"  {summary['message'].splitlines()[0]}")
    for name, path in summary.get("outputs", {}).items():
        print(f"  {name}: {path}")
    return EXIT_CODES.get(status, 0)


def sweep_command(args):
    from drake_vs.campaigns.sweep import sweep

    with _sigterm_as_interrupt():
        return sweep(args.campaign, args.out, backend=args.backend, workers=args.workers,
                     scheduler=args.scheduler, fmt=args.format)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="drake-vs", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run a scenario YAML headless")
    run.add_argument("scenario", help="scenario YAML (its 'diagram:' field picks the loop)")
    run.add_argument("--out", required=True, help="output folder (created if missing)")
    run.add_argument("--meshcat", action="store_true",
                     help="serve the live scene in Meshcat while it runs")
    run.add_argument("--max-wall-s", type=float, metavar="SECONDS",
                     help="end the run after this wall-clock time (status "
                          "max_wall_time; overrides the scenario's max_wall_s)")
    sweep = commands.add_parser("sweep", help="run a campaign YAML (many runs) into "
                                              "DIR/rows.csv; rerun to resume")
    sweep.add_argument("campaign", help="campaign YAML (see campaigns/)")
    sweep.add_argument("--out", required=True, help="output folder (created if missing)")
    sweep.add_argument("--backend", default="process", help="serial, process or dask")
    sweep.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="a running dask scheduler (else a LocalCluster)")
    sweep.add_argument("--format", default="csv", help="csv (or parquet, with pyarrow)")
    args = parser.parse_args(argv)
    # Drake's INFO lines (Meshcat's "listening on …") would make a refusal two
    # lines on stderr; a live run prints the Meshcat URL itself.
    logging.getLogger("drake").setLevel(logging.WARNING)
    try:
        return (sweep_command if args.command == "sweep" else run_command)(args)
    except (ValueError, FileNotFoundError) as e:
        print(f"drake-vs: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
