"""The `drake-a1` command line: run a scenario, reproduce Table 1, sweep random disturbances, dump
the diagram's Graphviz."""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import sys
import time
from pathlib import Path

from drake_a1.config import load_scenario


def at_least_one(text: str) -> int:
    """An argparse type: a whole number ≥ 1 (a count of workers or runs); else the one-line usage
    error, exit 2 (0 does not mean "all cores")."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be ≥ 1")
    return value


def output_file(text: str) -> Path:
    """An argparse type: a file to write at the end of a run, checked before the run (its directory
    must exist and be writable, and it must be a regular file or not exist yet: not a directory,
    a device or ``-``); else the one-line usage error."""
    path = Path(text)
    directory = path.parent if str(path.parent) else Path(".")
    if text == "-":
        raise argparse.ArgumentTypeError("'-' is not a file name (this option writes a file, not to standard output)")
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a directory")
    if (path.exists() and not path.is_file()) or str(path.absolute()).startswith(("/dev/", "/proc/")):
        raise argparse.ArgumentTypeError(f"{text} is not a regular file")
    if not directory.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: directory {directory} does not exist")
    if not os.access(directory, os.W_OK):
        raise argparse.ArgumentTypeError(f"{text}: directory {directory} is not writable")
    return path


def npz_file(text: str) -> Path:
    """An argparse type: the `.npz` file `--npz` writes (".npz" appended when it lacks it, as the
    logs are saved), checked as `output_file`."""
    path = Path(text)
    if path.is_dir() or not path.name:
        raise argparse.ArgumentTypeError(f"{text} is a directory")
    return output_file(str(path if path.suffix == ".npz" else path.with_name(path.name + ".npz")))


def check_outputs_are_not_inputs(inputs: list, outputs: list) -> None:
    """Refuses (ValueError) an output file that is one of the inputs the command reads: writing it
    would destroy what it was run from."""
    for output in outputs:
        if output is None or not Path(output).exists():
            continue
        for given in inputs:
            if given is not None and Path(given).exists() and Path(output).resolve() == Path(given).resolve():
                raise ValueError(f"{output} is the scenario this command reads: writing it would overwrite it")


def check_output_directory(path: Path) -> Path:
    """A directory to write results into at the end (`--out`), checked before the runs: not a file,
    and it (or the nearest directory above it that exists, where it will be made) writable."""
    existing = next(p for p in (path, *path.absolute().parents) if p.exists())
    if not existing.is_dir() or not os.access(existing, os.W_OK):
        raise ValueError(f"--out {path}: not a writable directory")
    return path


def add_report_argument(parser: argparse.ArgumentParser, name: str) -> None:
    """`--report DIR`: also write the result, stamped, as ``DIR/NAME.md`` (and ``.json``)."""
    parser.add_argument("--report", type=Path, default=None, metavar="DIR",
                        help=f"also write the result, stamped with version, commit, CPU, date and command, "
                             f"as DIR/{name}.md (e.g. --report docs/results)")


def add_run_arguments(parser: argparse.ArgumentParser, default_scenario: Path | None = None) -> None:
    """The options shared by `drake-a1 run` and the example scripts."""
    if default_scenario is None:
        parser.add_argument("scenario", type=Path, help="scenario YAML file")
    else:
        parser.add_argument("--scenario", type=Path, default=default_scenario,
                            help=f"scenario YAML file (default: {default_scenario.name})")
    parser.add_argument("--scenario_text", default=None,
                        help='YAML applied on top of the file, e.g. "{duration: 5, mpc: {horizon: 10}}"')
    parser.add_argument("--html", type=output_file, default=None,
                        help="write a self-contained Meshcat recording of the run to this HTML file")
    parser.add_argument("--meshcat", action="store_true",
                        help="serve a live Meshcat viewer (runs at real time; Ctrl+C to quit at the end)")
    parser.add_argument("--npz", type=npz_file, default=None,
                        help="write the logs to this .npz file (.npz appended when it lacks it)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")


def run_from_args(args: argparse.Namespace, **blocks) -> int:
    """Runs the scenario the arguments name and prints its summary. Returns the exit code.

    `blocks`: factories of blocks of your own for `drake_a1.diagrams.build_quadruped_diagram` (``mpc=...``).
    """
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO, format="%(message)s")
    # Imported here so that `--help` and bad YAML answer without loading the simulation stack.
    from pydrake.geometry import Meshcat

    from drake_a1.diagrams.simulation import run_scenario

    try:
        check_outputs_are_not_inputs([args.scenario], [args.html, args.npz])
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
        result = run_scenario(scenario, html=args.html, meshcat=meshcat, **blocks)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(f"scenario: {args.scenario}")
    print(result.summary.format())
    if args.html:
        print(f"recording: {args.html}")
    if args.npz:
        print(f"logs: {result.save_npz(args.npz)}")
    if result.summary.diverged_at is not None:
        print(f"error: {result.summary.failure}", file=sys.stderr)
    if args.meshcat:
        print("Ctrl+C to quit")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return 1 if result.summary.diverged_at is not None else 0


def write_graphviz(args: argparse.Namespace) -> int:
    from drake_a1.diagrams.quadruped import build_quadruped_diagram
    from drake_a1.validation import validate_scenario

    check_outputs_are_not_inputs([args.scenario], [args.output])
    scenario = load_scenario(args.scenario, args.scenario_text)
    validate_scenario(scenario)
    diagram, _ = build_quadruped_diagram(scenario)
    args.output.write_text(diagram.GetGraphvizString(max_depth=1))
    print(f"wrote {args.output}")
    return 0


def add_table1_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--workers", type=at_least_one, default=None, help="worker processes (default: one per core)")
    parser.add_argument("--out", type=Path, default=Path("table1"),
                        help="directory for table1.md, the logs (npz) and the plots (default: ./table1)")
    parser.add_argument("--plot", action="store_true",
                        help="also write figure4_velocity.png and disturbance_estimate.png")
    parser.add_argument("--scenario_text", default=None,
                        help="YAML applied to the default Scenario before each run, e.g. \"{mpc: {horizon: 10}}\"")
    add_report_argument(parser, "table1")


def table1_from_args(args: argparse.Namespace) -> int:
    """Runs the paper's Table 1 (6 rows × 6 controllers) and prints and writes the table."""
    from drake_a1.diagrams.experiments import plot_table1, run_table1, table1_base

    from drake_a1.validation import validate_scenario

    base = None
    if args.scenario_text:
        base = load_scenario(scenario_text=args.scenario_text, defaults=table1_base())
        from drake_a1.config import protocol_segments
        base.duration = 30.0
        base.command.segments = protocol_segments()
        validate_scenario(base)  # here, not in the 36 workers
    check_output_directory(args.out).mkdir(parents=True, exist_ok=True)
    if args.report is not None:
        check_output_directory(args.report)
    table = run_table1(workers=args.workers, base=base, npz_dir=args.out / "logs",
                       progress=lambda line: print(line, flush=True))
    text = table.markdown()
    print()
    print(text)
    (args.out / "table1.md").write_text(text + "\n")
    print(f"\nwrote {args.out / 'table1.md'} and the logs in {args.out / 'logs'}")
    if args.report is not None:
        from drake_a1.diagrams.report import write_report

        for path in write_report(args.report, "table1", "Table 1 of the paper, reproduced", text):
            print(f"wrote {path}")
    if args.plot:
        for path in plot_table1(table, args.out):
            print(f"wrote {path}")
    return 0


def add_cases_arguments(parser: argparse.ArgumentParser) -> None:
    from drake_a1.config import CONTROLLERS, WEIGHT_PRESETS
    from drake_a1.diagrams.cases import SUITES

    parser.add_argument("suite", choices=SUITES, help="the suite of scenarios")
    parser.add_argument("--workers", type=at_least_one, default=None, help="worker processes (default: one per core)")
    parser.add_argument("--out", type=Path, default=None, help="directory for cases.md and cases.json (default: ./SUITE)")
    parser.add_argument("--controllers", nargs="+", choices=CONTROLLERS, default=None,
                        help=f"controllers to run (default: all: {' '.join(CONTROLLERS)})")
    parser.add_argument("--duration", type=float, default=None, help="override each case's 30 s, for a quick look")
    parser.add_argument("--preset", choices=WEIGHT_PRESETS, default=None,
                        help="the MPC's weight set for every case (default: the Scenario's, all_directions)")
    parser.add_argument("--scenario_text", default=None,
                        help='YAML applied on top of each case, e.g. "{estimator: !ObserverEstimator {time_constant: 0.05}}"')
    parser.add_argument("--plot", action="store_true",
                        help="also write estimates.png: each case's applied force and the estimates of it")
    add_report_argument(parser, "cases_SUITE")


def cases_from_args(args: argparse.Namespace) -> int:
    """Runs a suite with every controller, prints the table and writes SUITE/cases.md and cases.json."""
    from drake_a1.config import CONTROLLERS
    from drake_a1.diagrams.cases import cases_markdown, run_cases, write_cases

    out = check_output_directory(args.out or Path(args.suite))  # said now, not after the runs
    if args.report is not None:
        check_output_directory(args.report)
    try:
        records = run_cases(args.suite, controllers=args.controllers or CONTROLLERS, workers=args.workers,
                            duration=args.duration, progress=lambda line: print(line, flush=True),
                            keep_series=args.plot, preset=args.preset, scenario_text=args.scenario_text)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print()
    print(cases_markdown(records))
    for path in write_cases(records, out):
        print(f"wrote {path}")
    if args.report is not None:
        from drake_a1.diagrams.cases import RECORD_KEYS
        from drake_a1.diagrams.report import write_report

        data = {"records": [{key: record[key] for key in RECORD_KEYS} for record in records]}
        for path in write_report(args.report, f"cases_{args.suite}", f"Suite {args.suite}", cases_markdown(records),
                                 data):
            print(f"wrote {path}")
    if args.plot:
        from drake_a1.diagrams.cases import plot_cases

        print(f"wrote {plot_cases(records, out)}")
    return 0


def add_bench_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=output_file, default=Path("benchmark.json"), help="write the figures here")
    parser.add_argument("--table1", type=at_least_one, nargs="*", default=[], metavar="WORKERS",
                        help="also time `drake-a1 table1` with these worker counts, e.g. --table1 1 2 (slow)")
    parser.add_argument("--ratio-runs", type=at_least_one, default=1, metavar="N",
                        help="measure the closed loop against the plant alone N times and report the median "
                             "(about 1 min each; default 1)")
    add_report_argument(parser, "bench")


def bench_from_args(args: argparse.Namespace) -> int:
    """Runs the benchmark and prints its table."""
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    from drake_a1.diagrams.benchmark import format_benchmark, run_benchmark

    if args.report is not None:
        check_output_directory(args.report)
    figures = run_benchmark(table1_workers=tuple(args.table1), output=args.json,
                            progress=lambda line: print(line, flush=True), ratio_runs=args.ratio_runs)
    print()
    print(format_benchmark(figures))
    print(f"\nwrote {args.json}")
    if args.report is not None:
        from drake_a1.diagrams.report import write_report

        for path in write_report(args.report, "bench", "Benchmark", format_benchmark(figures), figures):
            print(f"wrote {path}")
    return 0


def add_contact_arguments(parser: argparse.ArgumentParser) -> None:
    from drake_a1.diagrams.contact_study import APPROXIMATIONS, TIME_STEPS

    parser.add_argument("--approximations", nargs="+", choices=APPROXIMATIONS, default=list(APPROXIMATIONS),
                        help=f"Drake's discrete contact approximations to compare (default: {' '.join(APPROXIMATIONS)})")
    parser.add_argument("--time-steps", nargs="+", type=float, default=list(TIME_STEPS), metavar="SECONDS",
                        help=f"plant time steps, s (default: {' '.join(f'{h:g}' for h in TIME_STEPS)})")
    parser.add_argument("--scenarios", nargs="+", default=None, metavar="NAME",
                        help="only these of the study's scenarios (default: all; see diagrams/contact_study.py)")
    parser.add_argument("--out", type=Path, default=Path("contact"),
                        help="directory for contact.md and contact.json (default: ./contact)")


def contact_from_args(args: argparse.Namespace) -> int:
    """Runs the contact study and prints and writes its tables."""
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    from drake_a1.diagrams.contact_study import contact_markdown, run_contact_study, write_contact_study

    out = check_output_directory(args.out)
    study = run_contact_study(args.approximations, args.time_steps, args.scenarios,
                              progress=lambda line: print(line, flush=True))
    print()
    print(contact_markdown(study))
    for path in write_contact_study(study, out):
        print(f"wrote {path}")
    return 0


def add_sweep_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `drake-a1 sweep` and examples/sweep.py."""
    from drake_a1.config import CONTROLLERS

    parser.add_argument("-n", "--scenarios", type=int, default=20,
                        help="random scenarios, each run with every controller (default: 20)")
    parser.add_argument("--seed", type=int, default=0, help="the sweep's seed (default: 0)")
    parser.add_argument("--duration", type=float, default=None, help="simulated time of each run, s (default: 15)")
    parser.add_argument("--controllers", nargs="+", choices=CONTROLLERS, default=None,
                        help="controllers each scenario is run with "
                             "(default: baseline static periodic observer adaptive)")
    parser.add_argument("--scenario", type=Path, default=None,
                        help="base scenario YAML: everything but the disturbance terms, command, controller, "
                             "duration and random_seed")
    parser.add_argument("--scenario_text", default=None, help="YAML applied on top of the base scenario")
    parser.add_argument("--output", type=output_file, default=Path("sweep.sqlite"),
                        help="the sweep's store (.sqlite or .db): each run's row written as it finishes, "
                             "resumed if it exists (default: ./sweep.sqlite)")
    parser.add_argument("--export", type=output_file, default=None, metavar="FILE",
                        help="also write the store's rows to this .csv or .parquet file at the end")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=at_least_one, default=None, help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run on this Dask distributed scheduler, e.g. tcp://10.0.0.5:8786 (needs drake-a1[dask])")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (none when not on a terminal)")
    parser.add_argument("--summary-only", type=Path, default=None, metavar="FILE",
                        help="only print the summary of this sweep store or export (and --export it)")
    add_report_argument(parser, "sweep")


def sweep_from_args(args: argparse.Namespace) -> int:
    """Runs the sweep the arguments describe (or reads one back) and prints its summary. Exit 1 when
    every run of this invocation raised; 130 on SIGINT or SIGTERM (the store keeps its rows)."""
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    from drake_a1.diagrams.sweep import (DEFAULT_DURATION, SWEEP_CONTROLLERS, dask_executor, export_sweep, read_sweep,
                                run_sweep, summarize_sweep)
    from drake_a1.diagrams.sweep_results import check_export_target

    report = None
    try:
        if args.export is not None:
            check_export_target(args.export)
        if args.report is not None:
            check_output_directory(args.report)
        if args.summary_only is None:
            base = None
            if args.scenario is not None or args.scenario_text:
                base = load_scenario(args.scenario, args.scenario_text)
                from drake_a1.estimator_config import with_controller
                from drake_a1.validation import validate_scenario

                for controller in args.controllers or SWEEP_CONTROLLERS:  # the base as each controller runs it
                    validate_scenario(with_controller(base, controller))
            cluster = dask_executor(args.scheduler) if args.scheduler else contextlib.nullcontext()
            with cluster as executor:
                report = run_sweep(args.scenarios, args.output, seed=args.seed,
                                   duration=DEFAULT_DURATION if args.duration is None else args.duration, base=base,
                                   controllers=args.controllers or SWEEP_CONTROLLERS, executor=executor,
                                   workers=args.workers, progress=False if args.no_progress else None)
            print()
        rows = read_sweep(args.summary_only or args.output)
        summary = summarize_sweep(rows)
        if args.export is not None:
            print(f"wrote {export_sweep(rows, args.export)}", file=sys.stderr)
    except (ValueError, ImportError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\ninterrupted: the finished runs are in {args.output}; the same command resumes", file=sys.stderr)
        return 130
    print(summary.markdown())
    if args.report is not None:
        from drake_a1.diagrams.report import write_report

        for path in write_report(args.report, "sweep", "Sweep", summary.markdown()):
            print(f"wrote {path}", file=sys.stderr)
    if report is not None and report.completed and report.errors == report.completed:
        print(f"error: all {report.completed} runs raised, e.g. {report.first_error}", file=sys.stderr)
        return 1
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse's parser, but a usage error is one line (the subcommand and what is wrong), exit 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message}\n")


def main(argv: list[str] | None = None) -> int:
    parser = _Parser(prog="drake-a1", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="simulate one scenario YAML and print its figures")
    add_run_arguments(run)
    run.set_defaults(handler=run_from_args)
    table1 = commands.add_parser("table1", help="reproduce the paper's Table 1 (36 runs of 30 s, in parallel; "
                                    "the paper's MPC weights)")
    add_table1_arguments(table1)
    table1.set_defaults(handler=table1_from_args)
    cases = commands.add_parser("cases", help="run a named suite of disturbances with every controller, every "
                                              "direction's error (frequency, noise, lateral, none, beyond)")
    add_cases_arguments(cases)
    cases.set_defaults(handler=cases_from_args)
    bench = commands.add_parser("bench", help="time the MPC, regressor, leg controller and closed loop")
    add_bench_arguments(bench)
    bench.set_defaults(handler=bench_from_args)
    contact = commands.add_parser("contact", help="compare Drake's contact approximations and time steps: "
                                                  "speed, tracking, foot slip, penetration, a drop test")
    add_contact_arguments(contact)
    contact.set_defaults(handler=contact_from_args)
    sweep = commands.add_parser("sweep", help="run seeded random disturbances with several controllers; "
                                              "resumable, on local processes or a Dask cluster")
    add_sweep_arguments(sweep)
    sweep.set_defaults(handler=sweep_from_args)
    graph = commands.add_parser("graphviz", help="write the diagram of a scenario as a Graphviz dot file")
    graph.add_argument("output", type=output_file)
    graph.add_argument("--scenario", type=Path, default=None)
    graph.add_argument("--scenario_text", default=None)
    graph.set_defaults(handler=write_graphviz)
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except (ValueError, OSError) as error:  # bad input found by any subcommand: one line, exit 2
        print(f"error: {' '.join(str(error).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ninterrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
