"""Reproduce the paper's Table 1: six disturbance rows × baseline / static / periodic / oracle.

    python examples/reproduce_table1.py --plot          # writes ./table1/table1.md, logs and PNGs
"""

import argparse
import sys

from drake_a1.diagrams.cli import add_table1_arguments, table1_from_args


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_table1_arguments(parser)
    return table1_from_args(parser.parse_args())


if __name__ == "__main__":
    sys.exit(main())
