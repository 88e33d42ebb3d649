"""`drake-a1 sweep` (and examples/sweep.py): its options, and the sweep they describe run or read
back, summarised and exported."""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys
from pathlib import Path

from drake_a1.config import load_scenario
from drake_a1.diagrams.cli import add_report_argument, report_outputs, worker_count
from drake_a1.diagrams.outputs import (check_output_directory, check_outputs_are_not_inputs, input_file,
                                       output_file)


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
    parser.add_argument("--scenario", type=input_file, default=None,
                        help="base scenario YAML: everything but the disturbance terms, command, controller, "
                             "duration and random_seed")
    parser.add_argument("--scenario_text", default=None, help="YAML applied on top of the base scenario")
    parser.add_argument("--output", type=output_file, default=Path("sweep.sqlite"),
                        help="the sweep's store (.sqlite or .db): each run's row written as it finishes, "
                             "resumed if it exists (default: ./sweep.sqlite)")
    parser.add_argument("--export", type=output_file, default=None, metavar="FILE",
                        help="also write the store's rows to this .csv or .parquet file at the end")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=worker_count, default=None,
                       help="local worker processes (default: one per core; at most one per run)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run on this Dask distributed scheduler, e.g. tcp://10.0.0.5:8786 (needs drake-a1[dask])")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (none when not on a terminal)")
    parser.add_argument("--summary-only", type=input_file, default=None, metavar="FILE",
                        help="only print the summary of this sweep store or export (and --export it)")
    add_report_argument(parser, "sweep")


def sweep_from_args(args: argparse.Namespace) -> int:
    """Runs the sweep the arguments describe (or reads one back) and prints its summary. Exit 1 when
    every run of this invocation raised; 130 on SIGINT or SIGTERM (the store keeps its rows)."""
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    from drake_a1.diagrams.sweep import (DEFAULT_DURATION, SWEEP_CONTROLLERS, check_count_and_seed, dask_executor,
                                         export_sweep, read_sweep, run_sweep, summarize_sweep)
    from drake_a1.diagrams.sweep_results import check_export_target
    from drake_a1.diagrams.sweep_store import stored_runs

    report = None
    running = args.summary_only is None
    try:
        if running:
            check_count_and_seed(args.scenarios, args.seed)
            check_outputs_are_not_inputs([args.scenario], [args.output, args.export, *report_outputs(args, "sweep")])
        else:
            check_outputs_are_not_inputs([args.summary_only], [args.export, *report_outputs(args, "sweep")])
        if args.export is not None:
            check_export_target(args.export)
        if args.report is not None:
            check_output_directory(args.report)
        if running:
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
    except (ValueError, ImportError, OSError) as error:
        print(f"error: {' '.join(str(error).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        stored = stored_runs(args.output) if running else 0
        print("\ninterrupted" + (f": the finished runs are in {args.output} ({stored} stored); the same command "
                                 "resumes" if stored else (": no run was stored" if running else "")), file=sys.stderr)
        return 130
    print(summary.markdown())
    try:  # the summary is out: a write that fails loses the file, not the figures
        if args.export is not None:
            print(f"wrote {export_sweep(rows, args.export)}", file=sys.stderr)
        if args.report is not None:
            from drake_a1.diagrams.report import write_report

            for path in write_report(args.report, "sweep", "Sweep", summary.markdown()):
                print(f"wrote {path}", file=sys.stderr)
    except (ValueError, ImportError, OSError) as error:
        print(f"error: {' '.join(str(error).split())}", file=sys.stderr)
        return 2
    if report is not None and report.completed and report.errors == report.completed:
        print(f"error: all {report.completed} runs raised, e.g. {report.first_error}", file=sys.stderr)
        return 1
    return 0
