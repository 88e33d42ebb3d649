"""Monte-Carlo sweep: seeded random disturbances (amplitude, frequency, offset, phase, horizontal
direction, speed), each run with every controller of `drake_a1.diagrams.sweep.SWEEP_CONTROLLERS`
(`--controllers` to choose); prints a summary.

    python examples/sweep.py -n 20                       # ./sweep.sqlite, resumed if it exists
    python examples/sweep.py -n 100 --scheduler tcp://HOST:8786 --export sweep.parquet
    python examples/sweep.py --summary-only sweep.sqlite --export sweep.csv
"""

import argparse
import sys

from drake_a1.diagrams.cli_sweep import add_sweep_arguments, sweep_from_args


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_sweep_arguments(parser)
    return sweep_from_args(parser.parse_args())


if __name__ == "__main__":
    sys.exit(main())
