"""Results files the commands write: each stamped with what wrote it, from which code, on which
machine, when (`stamp`); `write_report` puts one command's result in a directory (`--report DIR`)."""

from __future__ import annotations

import datetime
import json
import math
import os
import platform
import shlex
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from drake_a1.diagrams.outputs import write_atomically


def _commit() -> str:
    """The source tree's git commit (with "+changes" when it has uncommitted ones outside
    docs/results, where the reports themselves are written), or "unknown"."""
    root = Path(__file__).resolve().parents[1]
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no", "--",
                                ".", ":(exclude)docs/results"],
                               capture_output=True, text=True, timeout=5, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return commit + ("+changes" if dirty else "")


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def stamp() -> str:
    """One Markdown line: package version, commit, CPU model and cores, UTC date, command line."""
    try:
        version = metadata.version("drake-a1")
    except metadata.PackageNotFoundError:
        version = "unknown"
    command = shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]])
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return (f"drake-a1 {version}, commit {_commit()}, {_cpu()} × {os.cpu_count()} cores, {date}: "
            f"`{command}`")


def write_report(directory: str | Path, name: str, title: str, markdown: str, data: dict | None = None) -> list[Path]:
    """Writes ``DIRECTORY/NAME.md`` (a heading, the stamp, then `markdown`) and, with `data`,
    ``DIRECTORY/NAME.json`` (``{"stamp": ..., **data}``), each whole (a temporary file renamed over
    it); makes the directory. Returns the paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    line = stamp()
    paths = [directory / f"{name}.md"]
    text = json.dumps({"stamp": line, **json_safe(data)}, indent=2, allow_nan=False) + "\n" if data is not None else None
    write_atomically(paths[0], f"# {title}\n\n{line}\n\n{markdown.rstrip()}\n")
    if text is not None:
        paths.append(write_atomically(directory / f"{name}.json", text))
    return paths


def json_safe(value):
    """`value` with every non-finite float as None (JSON has no NaN) and numpy scalars and arrays as
    Python numbers and lists."""
    if isinstance(value, dict):
        return {str(key): json_safe(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(item) for item in value]
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return json_safe(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
