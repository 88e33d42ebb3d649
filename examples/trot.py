"""Trot the protocol (10 s each at 0, 0.3, 0.7 m/s); print the tracking figures.

    python examples/trot.py                       # headless, prints the summary
    python examples/trot.py --html trot.html        # also writes a Meshcat recording
    python examples/trot.py --meshcat             # live viewer
"""

import argparse
import sys
from pathlib import Path

from drake_a1.diagrams.cli import add_run_arguments, run_from_args


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(parser, default_scenario=Path(__file__).parent / "scenarios" / "trot.yaml")
    return run_from_args(parser.parse_args())


if __name__ == "__main__":
    sys.exit(main())
