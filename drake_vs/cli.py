"""The command line: ``drake-vs run SCENARIO.yaml --out DIR``."""

import argparse
import importlib
import sys

from pydrake.common.yaml import yaml_load_file


def _diagram_module(filename):
    from drake_vs.diagrams import DIAGRAMS

    data = yaml_load_file(str(filename)) or {}
    name = data.get("diagram") if isinstance(data, dict) else None
    if name not in DIAGRAMS:
        raise ValueError(
            f"{filename}: field 'diagram' must be one of {sorted(DIAGRAMS)}, got {name!r}")
    return importlib.import_module(DIAGRAMS[name])


def run_command(args):
    module = _diagram_module(args.scenario)
    scenario = module.load_scenario(filename=args.scenario)
    summary = module.run(scenario, args.out, **({"meshcat": True} if args.meshcat else {}))
    print(f"{args.scenario}: {summary['status']} after {summary['steps']} steps, "
          f"final error {summary['final_error']:.3g}; outputs in {args.out}/")
    for name, path in summary.get("outputs", {}).items():
        print(f"  {name}: {path}")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="drake-vs", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run a scenario YAML headless")
    run.add_argument("scenario", help="scenario YAML (its 'diagram:' field picks the loop)")
    run.add_argument("--out", required=True, help="output folder (created if missing)")
    run.add_argument("--meshcat", action="store_true",
                     help="serve the live scene in Meshcat (diagrams that draw one)")
    args = parser.parse_args(argv)
    try:
        return run_command(args)
    except (ValueError, FileNotFoundError) as e:
        print(f"drake-vs: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
