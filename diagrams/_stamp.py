"""The line that stamps a results file: what wrote it, from which code, on which machine, when."""

from __future__ import annotations

import datetime
import os
import platform
import shlex
import subprocess
import sys
from importlib import metadata
from pathlib import Path


def _commit() -> str:
    """The source tree's git commit (with "+changes" when it has uncommitted ones), or "unknown"."""
    root = Path(__file__).resolve().parents[1]
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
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
