"""The `drake-a1` command line: run a scenario, reproduce Table 1, dump the diagram's Graphviz."""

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
    except (ValueError, OSError) as error:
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


def add_table1_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    parser.add_argument("--out", type=Path, default=Path("table1"),
                        help="directory for table1.md, the logs (npz) and the plots (default: ./table1)")
    parser.add_argument("--plot", action="store_true",
                        help="also write figure4_velocity.png and disturbance_estimate.png")
    parser.add_argument("--scenario_text", default=None,
                        help="YAML applied to the default Scenario before each run, e.g. \"{mpc: {horizon: 10}}\"")


def table1_from_args(args: argparse.Namespace) -> int:
    """Runs the paper's Table 1 (6 rows × 4 controllers) and prints and writes the table."""
    from diagrams.experiments import plot_table1, run_table1

    base = None
    if args.scenario_text:
        try:
            base = load_scenario(scenario_text=args.scenario_text)
        except ValueError as error:
            print(f"error: {error}", file=sys.stderr)
            return 2
        from drake_a1.config import protocol_segments
        base.duration = 30.0
        base.command.segments = protocol_segments()
    args.out.mkdir(parents=True, exist_ok=True)
    table = run_table1(workers=args.workers, base=base, npz_dir=args.out / "logs",
                       progress=lambda line: print(line, flush=True))
    text = table.markdown()
    print()
    print(text)
    (args.out / "table1.md").write_text(text + "\n")
    print(f"\nwrote {args.out / 'table1.md'} and the logs in {args.out / 'logs'}")
    if args.plot:
        for path in plot_table1(table, args.out):
            print(f"wrote {path}")
    return 0


def add_bench_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, default=Path("benchmark.json"), help="write the figures here")
    parser.add_argument("--table1", type=int, nargs="*", default=[], metavar="WORKERS",
                        help="also time `drake-a1 table1` with these worker counts, e.g. --table1 1 2 (slow)")


def bench_from_args(args: argparse.Namespace) -> int:
    """Runs the benchmark and prints its table."""
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    from diagrams.benchmark import format_benchmark, run_benchmark

    figures = run_benchmark(table1_workers=tuple(args.table1), output=args.json,
                            progress=lambda line: print(line, flush=True))
    print()
    print(format_benchmark(figures))
    print(f"\nwrote {args.json}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="drake-a1", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="simulate one scenario YAML and print its figures")
    add_run_arguments(run)
    run.set_defaults(handler=run_from_args)
    table1 = commands.add_parser("table1", help="reproduce the paper's Table 1 (24 runs of 30 s, in parallel)")
    add_table1_arguments(table1)
    table1.set_defaults(handler=table1_from_args)
    bench = commands.add_parser("bench", help="time the MPC, regressor, leg controller and closed loop")
    add_bench_arguments(bench)
    bench.set_defaults(handler=bench_from_args)
    graph = commands.add_parser("graphviz", help="write the diagram of a scenario as a Graphviz dot file")
    graph.add_argument("output", type=Path)
    graph.add_argument("--scenario", type=Path, default=None)
    graph.add_argument("--scenario_text", default=None)
    graph.set_defaults(handler=write_graphviz)
    args = parser.parse_args(argv)
    return args.handler(args)


if __name__ == "__main__":
    sys.exit(main())
