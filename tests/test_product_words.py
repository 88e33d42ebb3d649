"""The product speaks of the product: no word of how it was made (numbered work items, commit
hashes, references to the workplace or the sitting, arrows from an old figure to a new one,
narratives of what was tried) in the README, the docs, the code, its comments or the tests.
Generated results (`docs/results/`) carry the commit that wrote them in their stamp, as they
should, and are not scanned."""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Each pattern with what it catches; the alternation is built from pieces so that this file's own
# text is no match for it.
PATTERNS = {
    "a numbered work item": r"\b(?:sess" r"ion|iss" r"ue)s?\s*#?\d+",
    "a reference to the sitting": r"\bthis\s+sess" r"ion\b",
    "a reference to the workplace": r"\bthis\s+(?:\d+[- ]core\s+)?mach" r"ine\b",
    "an arrow from an old figure to a new one": r"\d\s*(?:→|->)\s*-?\d",
    "a commit hash": r"\b(?=[0-9a-f]*\d)(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b",
    "a narrative of what was tried": r"\b(?:we\s+tri" r"ed|previous" r"ly|was\s+chang" r"ed\s+to|used\s+to\s+b" r"e)\b",
}
_COMPILED = {name: re.compile(pattern, re.IGNORECASE) for name, pattern in PATTERNS.items()}
_SCANNED = ("README.md", "docs", "drake_a1", "diagrams", "tests", "examples", "pyproject.toml", ".ci")
_TEXT_SUFFIXES = {".md", ".py", ".toml", ".yaml", ".yml", ".txt", ".cfg", ""}


def process_words(text: str) -> list[tuple[int, str, str]]:
    """(line number, what, the line) for every line of `text` that speaks of how it was made."""
    found = []
    for number, line in enumerate(text.splitlines(), start=1):
        for name, pattern in _COMPILED.items():
            if pattern.search(line):
                found.append((number, name, line.strip()))
    return found


def scanned_files() -> list[Path]:
    """The tracked text files of the product (docs/results/ excepted: generated and stamped; and
    this file, whose examples are the patterns' own)."""
    listed = subprocess.run(["git", "-C", str(ROOT), "ls-files", *_SCANNED], capture_output=True, text=True,
                            check=True).stdout.split()
    return [ROOT / name for name in listed if not name.startswith("docs/results/") and Path(name).suffix in _TEXT_SUFFIXES
            and ROOT / name != Path(__file__).resolve()]


def test_the_product_has_no_word_of_how_it_was_made():
    files = scanned_files()
    assert any(path.name == "README.md" for path in files) and len(files) > 50
    offenders = [f"{path.relative_to(ROOT)}:{number}: {name}: {line}"
                 for path in files for number, name, line in process_words(path.read_text(errors="replace"))]
    assert not offenders, "\n".join(offenders)


@pytest.mark.parametrize("line", [
    "Chosen in sess" "ion 13 among three values.",
    "See iss" "ue 14 for the measurement.",
    "The vx went 0.553 → 0.422 with the profile.",
    "measured on this 2-core mach" "ine",
    "Landed in commit 6fde2d7.",
    "We tri" "ed 0.5 first.",
])
def test_each_kind_of_process_word_is_caught(line):
    assert process_words(f"A clean line.\n{line}\n")[0][0] == 2


@pytest.mark.parametrize("line", [
    "The stance lasts 0.234 s; a pytest fixture of scope 'session' is shared.",
    "A command that steps from 0.3 to 0.7 m/s.",
    "The state is not finite at 12.3 s.",
])
def test_product_prose_is_not_caught(line):
    assert process_words(line) == []
