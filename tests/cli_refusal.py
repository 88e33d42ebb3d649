"""The check every bad command line must pass: one line on stderr that says "error" and names what
is wrong, exit 2, no traceback, nothing written to the working directory, within 5 s."""

import time
from pathlib import Path

from drake_a1.diagrams.cli import main

ROOT = Path(__file__).resolve().parents[1]
TROT = str(ROOT / "examples" / "scenarios" / "trot.yaml")


def text(override: str) -> list[str]:
    """`drake-a1 run trot.yaml --scenario_text OVERRIDE`."""
    return ["run", TROT, "--scenario_text", override]


def assert_refused_in_one_line(arguments: list[str], expected: str, directory: Path, capsys) -> str:
    """Runs `drake-a1 ARGUMENTS` (in `directory`, which must be empty) and checks the refusal; returns its line."""
    start = time.perf_counter()
    try:
        code = main(arguments)
    except SystemExit as exit_:  # argparse's usage errors
        code = exit_.code
    seconds = time.perf_counter() - start
    out, err = capsys.readouterr()
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "error" in lines[0] and "Traceback" not in err, err
    assert expected in lines[0], lines[0]
    assert list(directory.iterdir()) == []  # nothing written
    assert seconds < 5.0
    return lines[0]
