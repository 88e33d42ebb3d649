"""Benchmark: MPC tick (project vs MathematicalProgram + OsqpSolver), regressor, leg controller,
closed-loop, plant-alone and torque-replay real-time factors; optionally `drake-a1 table1` wall time.

    python examples/benchmark.py                    # prints a table, writes benchmark.json
    python examples/benchmark.py --table1 1 2       # also times Table 1 with 1 and 2 workers
    python examples/benchmark.py --ratio-runs 5     # the closed loop against the plant alone 5 times
"""

import argparse
import sys

from drake_a1.diagrams.cli import add_bench_arguments, bench_from_args


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_bench_arguments(parser)
    return bench_from_args(parser.parse_args())


if __name__ == "__main__":
    sys.exit(main())
