"""Stand on four feet for 10 s; print height, drift and attitude figures.

    python examples/stand.py                       # headless, prints the summary
    python examples/stand.py --html stand.html        # also writes a Meshcat recording
    python examples/stand.py --meshcat             # live viewer
"""

import argparse
import sys
from pathlib import Path

from drake_a1.diagrams.cli import add_run_arguments, run_from_args


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(parser, default_scenario=Path(__file__).parent / "scenarios" / "stand.yaml")
    return run_from_args(parser.parse_args())


if __name__ == "__main__":
    sys.exit(main())
