"""The README and docs/ say what the code does: the README is a user's guide of at most 250 lines
whose Python snippets run as written and whose Table 1 is the file `drake-a1 table1 --report`
wrote; docs/scenarios.md is the generated reference of every Scenario field."""

import dataclasses
import re
import subprocess
import sys
import typing
from pathlib import Path

import pytest

from drake_a1.config import Scenario
from drake_a1.config_doc import field_comment_lines, scenario_reference

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
TABLE1_REPORT = ROOT / "docs" / "results" / "table1.md"
COMMANDS = [
    "python3.11 -m venv .venv && . .venv/bin/activate && pip install -e '.[plot]' && drake-a1 table1 --plot",
    "python3.11 -m venv .venv && . .venv/bin/activate && pip install -q -e '.[test]' && pytest",
]


def _snippets(language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", README, flags=re.MULTILINE | re.DOTALL)


def _table_lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.startswith("|")]


def test_the_readme_is_a_short_guide_that_starts_with_the_two_commands():
    assert len(README.splitlines()) <= 250
    assert [snippet.strip() for snippet in _snippets("bash")[:2]] == COMMANDS
    assert README.index(COMMANDS[1]) < README.index("## ")  # nothing before them but the title


@pytest.mark.slow
@pytest.mark.parametrize("index", range(len(_snippets("python"))))
def test_every_python_snippet_of_the_readme_runs(index, tmp_path):
    result = subprocess.run([sys.executable, "-c", _snippets("python")[index]], cwd=tmp_path, capture_output=True,
                            text=True, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.strip(), "a snippet prints what it measured"


def test_the_readmes_table1_is_the_generated_one():
    block = re.search(r"<!-- table1 -->\n(.*?)<!-- /table1 -->", README, flags=re.DOTALL)
    assert block is not None
    report = TABLE1_REPORT.read_text()
    assert report.splitlines()[2].startswith("drake-a1 ")  # the stamp: version, commit, CPU, date, command
    assert "--report" in report.splitlines()[2]
    assert _table_lines(block.group(1)) == _table_lines(report)
    assert len(_table_lines(report)) == 2 + 6


def test_the_readmes_reading_of_table1_holds_in_the_generated_file():
    """The README says: the periodic fit far below the baseline under a sinusoid (the paper's
    ordering, its ratio above the paper's), all alike under a constant push, and the adaptive
    estimator lowest of the estimators on every row with a sinusoid, within 1.05 × the lowest on
    the others."""
    header, _, *rows = [[cell.strip() for cell in line.strip("|").split("|")] for line in _table_lines(
        TABLE1_REPORT.read_text())]
    column = {}
    for i, name in enumerate(header):
        column.setdefault(name, i)  # the measured columns come first, the paper's after them
    for row in rows:
        value = {name: float(row[column[name]]) for name in
                 ("static", "periodic", "baseline", "observer", "adaptive", "oracle")}
        if float(row[column["A (N)"]]) > 0:
            assert value["periodic"] < 0.5 * value["baseline"]
            assert float(row[column["baseline/periodic"]]) > float(row[-1])
        else:
            assert max(value.values()) < 1.2 * min(value.values())
        estimators = ("static", "periodic", "observer", "adaptive")
        if float(row[column["A (N)"]]) > 0:
            assert min(estimators, key=value.get) == "adaptive"
        else:
            assert value["adaptive"] <= 1.05 * min(value[name] for name in estimators)


def test_docs_scenarios_is_the_generated_reference():
    assert (ROOT / "docs" / "scenarios.md").read_text() == scenario_reference(), (
        "regenerate: python -m drake_a1.config_doc > docs/scenarios.md")


def _dataclasses_of(cls: type) -> list[type]:
    found, hints = [cls], typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        args = typing.get_args(hint) if typing.get_origin(hint) is not None else (hint,)
        for arg in args:
            for inner in (typing.get_args(arg) or (arg,)):
                if dataclasses.is_dataclass(inner) and inner not in found:
                    found += [c for c in _dataclasses_of(inner) if c not in found]
    return found


@pytest.mark.parametrize("cls", _dataclasses_of(Scenario), ids=lambda cls: cls.__name__)
def test_every_scenario_field_says_what_it_is(cls):
    comments = field_comment_lines(cls)
    hints = typing.get_type_hints(cls)
    nested = {f.name for f in dataclasses.fields(cls) if dataclasses.is_dataclass(hints[f.name])}
    missing = [f.name for f in dataclasses.fields(cls) if f.name not in comments and f.name not in nested]
    assert not missing, f"{cls.__name__}: fields without a comment: {missing}"
    long = [name for name, lines in comments.items() if len(lines) > 3]
    assert not long, f"{cls.__name__}: comments over three lines (the why goes to docs/method.md): {long}"
