"""The `drake-a1` command line: run a scenario, dump the diagram's Graphviz."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

from drake_a1.config import load_scenario


def add_run_arguments(parser: argparse.ArgumentParser, default_scenario: Path | None = None) -> None:
    """The options shared by `drake-a1 run` and the example scripts."""
    if default_scenario is None:
        parser.add_argument("scenario", type=Path, help="scenario YAML file")
    else:
        parser.add_argument("--scenario", type=Path, default=default_scenario,
                            help=f"scenario YAML file (default: {default_scenario.name})")
    parser.add_argument("--scenario_text", default=None,
                        help='YAML applied on top of the file, e.g. "{duration: 5, mpc: {horizon: 10}}"')
    parser.add_argument("--html", type=Path, default=None,
                        help="write a self-contained Meshcat recording of the run to this HTML file")
    parser.add_argument("--meshcat", action="store_true",
                        help="serve a live Meshcat viewer (runs at real time; Ctrl+C to quit at the end)")
    parser.add_argument("--npz", type=Path, default=None, help="write the logs to this .npz file")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")


def run_from_args(args: argparse.Namespace) -> int:
    """Runs the scenario the arguments name and prints its summary. Returns the exit code."""
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO, format="%(message)s")
    # Imported here so that `--help` and bad YAML answer without loading the simulation stack.
    from pydrake.geometry import Meshcat

    from diagrams.simulation import run_scenario

    try:
        scenario = load_scenario(args.scenario, args.scenario_text)
    except (RuntimeError, ValueError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    meshcat = None
    if args.meshcat:
        meshcat = Meshcat()
        scenario.simulator_config.target_realtime_rate = 1.0
        print(f"Meshcat: {meshcat.web_url()}")
    try:
        result = run_scenario(scenario, html=args.html, meshcat=meshcat)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(f"scenario: {args.scenario}")
    print(result.summary.format())
    if args.html:
        print(f"recording: {args.html}")
    if args.npz:
        result.save_npz(args.npz)
        print(f"logs: {args.npz}")
    if args.meshcat:
        print("Ctrl+C to quit")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return 0


def write_graphviz(args: argparse.Namespace) -> int:
    from diagrams.quadruped import build_quadruped_diagram

    scenario = load_scenario(args.scenario, args.scenario_text)
    diagram, _ = build_quadruped_diagram(scenario)
    args.output.write_text(diagram.GetGraphvizString(max_depth=1))
    print(f"wrote {args.output}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="drake-a1", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="simulate one scenario YAML and print its figures")
    add_run_arguments(run)
    run.set_defaults(handler=run_from_args)
    graph = commands.add_parser("graphviz", help="write the diagram of a scenario as a Graphviz dot file")
    graph.add_argument("output", type=Path)
    graph.add_argument("--scenario", type=Path, default=None)
    graph.add_argument("--scenario_text", default=None)
    graph.set_defaults(handler=write_graphviz)
    args = parser.parse_args(argv)
    return args.handler(args)


if __name__ == "__main__":
    sys.exit(main())
