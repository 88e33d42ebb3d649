"""The files the commands write and read, checked before any work and written whole.

Checked before any work (argparse types and `check_outputs_are_not_inputs`): a path option is
never ``-`` (every option writes or reads a file, not a standard stream); an output is a regular
file, or does not exist yet, in a writable directory (not a directory, not a device); and no output
is a file the command reads (compared resolved, through symlinks and ``..``, and by inode), nor
another output of the same command, nor an existing file that is not of the kind written there.

Written whole (`write_atomically`, `replacing`, `staged`): the bytes go to a temporary file in the
target's directory, which is renamed over the target only once it is complete, so that a write
that fails (a full disk, a target replaced by a directory) leaves the target as it was and no
partial file beside it.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import secrets
import shutil
import stat
from collections.abc import Iterable, Iterator
from pathlib import Path

__all__ = ["check_output_directory", "check_outputs_are_not_inputs", "input_file", "npz_file", "output_directory",
           "output_file", "replacing", "staged", "write_atomically"]

_STANDARD_STREAM = "'-' is not a file name (this option {verb} a file, not standard {stream})"


def input_file(text: str) -> Path:
    """An argparse type: a file the command reads; ``-`` (standard input) and an empty name are
    refused (its existence and content are checked where it is read)."""
    if text == "-":
        raise argparse.ArgumentTypeError(_STANDARD_STREAM.format(verb="reads", stream="input"))
    if not text:
        raise argparse.ArgumentTypeError("an empty file name")
    return Path(text)


def output_directory(text: str) -> Path:
    """An argparse type: a directory the command writes into (``-`` and an empty name refused; its
    writability is checked by `check_output_directory`)."""
    if text == "-":
        raise argparse.ArgumentTypeError("'-' is not a directory name (this option writes files into a directory)")
    if not text:
        raise argparse.ArgumentTypeError("an empty directory name")
    return Path(text)


def output_file(text: str) -> Path:
    """An argparse type: a file to write at the end of a run, checked before the run (its directory
    must exist and be writable, and it must be a regular file or not exist yet: not a directory,
    a device or ``-``); else the one-line usage error."""
    path = Path(text)
    directory = path.parent if str(path.parent) else Path(".")
    if text == "-":
        raise argparse.ArgumentTypeError(_STANDARD_STREAM.format(verb="writes", stream="output"))
    if not text:
        raise argparse.ArgumentTypeError("an empty file name")
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a directory")
    if (path.exists() and not path.is_file()) or str(path.absolute()).startswith(("/dev/", "/proc/")):
        raise argparse.ArgumentTypeError(f"{text} is not a regular file")
    if not directory.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: directory {directory} does not exist")
    if not os.access(directory, os.W_OK):
        raise argparse.ArgumentTypeError(f"{text}: directory {directory} is not writable")
    return path


# What each kind of file the commands write begins with: an existing file of that name is replaced
# only if it is one (a run's earlier output), not a file of the user's that shares the name.
_KINDS = {".npz": "npz logs", ".html": "an HTML recording", ".htm": "an HTML recording", ".dot": "a Graphviz dot file",
          ".gv": "a Graphviz dot file", ".json": "JSON", ".md": "Markdown"}
_BEGINNINGS = {".npz": (b"PK\x03\x04",), ".html": (b"<",), ".htm": (b"<",), ".dot": (b"digraph",), ".gv": (b"digraph",),
               ".json": (b"{", b"["), ".md": (b"#", b"|")}
# A sweep's store (appended to) and its export are checked by their own rules, in full.
_CHECKED_WHERE_WRITTEN = (".sqlite", ".db", ".csv", ".parquet")


def _ours_to_replace(path: Path) -> bool:
    """Whether writing `path` loses nothing of the user's: it does not exist, is empty, or begins
    as the kind of file its suffix names begins (`_BEGINNINGS`)."""
    if path.suffix.lower() in _CHECKED_WHERE_WRITTEN:
        return True
    try:
        with open(path, "rb") as file:
            head = file.read(64)
    except FileNotFoundError:
        return True
    except OSError:
        return False
    return not head or head.lstrip().startswith(_BEGINNINGS.get(path.suffix.lower(), (b"\x00unmatched",)))


def npz_file(text: str) -> Path:
    """An argparse type: the `.npz` file `--npz` writes (".npz" appended when it lacks it, as the
    logs are saved), checked as `output_file`."""
    path = Path(text)
    if text == "-":
        return output_file(text)
    if path.is_dir() or not path.name:
        raise argparse.ArgumentTypeError(f"{text} is a directory")
    return output_file(str(path if path.suffix == ".npz" else path.with_name(path.name + ".npz")))


def check_output_directory(path: Path) -> Path:
    """A directory to write results into at the end (`--out`, `--report`), checked before the runs:
    not a file, and it (or the nearest directory above it that exists, where it will be made)
    writable."""
    existing = next(p for p in (path, *path.absolute().parents) if p.exists())
    if not existing.is_dir() or not os.access(existing, os.W_OK):
        raise ValueError(f"--out {path}: not a writable directory")
    return path


def _same_file(first: Path, second: Path) -> bool:
    if first.resolve() == second.resolve():
        return True
    try:
        return os.path.samefile(first, second)  # hard links too
    except OSError:
        return False


def check_outputs_are_not_inputs(inputs: Iterable, outputs: Iterable) -> None:
    """Refuses (ValueError) an output file that is one of the files the command reads (writing it
    would destroy what the command was run from), that is another of its outputs (one would
    overwrite the other), or that exists and is not of the kind written there (a file of the
    user's that shares the name). Paths are compared resolved (symlinks, ``..``) and by inode;
    None entries are skipped."""
    inputs = [Path(given) for given in inputs if given is not None]
    outputs = [Path(output) for output in outputs if output is not None]
    for number, output in enumerate(outputs):
        for given in inputs:
            if _same_file(output, given):
                raise ValueError(f"{output} is {given}, which this command reads: writing it would overwrite it")
        for other in outputs[number + 1:]:
            if _same_file(output, other):
                raise ValueError(f"{output} and {other} are the same file: this command would write it twice")
    for output in outputs:
        if not _ours_to_replace(output):
            raise ValueError(f"{output} exists and is not a file of the kind written there "
                             f"({_KINDS.get(output.suffix.lower(), 'no kind drake-a1 writes')}): not replaced "
                             "(remove it, or name another file)")


def _temporary_beside(path: Path) -> Path:
    """A new, empty file in `path`'s directory (hidden, unique), with `path`'s permissions when it
    exists (the default ones, after the umask, when not)."""
    while True:
        temporary = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
        try:
            os.close(os.open(temporary, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
        except FileExistsError:
            continue
        with contextlib.suppress(OSError):
            os.chmod(temporary, stat.S_IMODE(path.stat().st_mode))
        return temporary


@contextlib.contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """A temporary file beside `path` for the body to write; renamed over `path` when the body
    finishes, removed when it raises. A write or rename that fails raises OSError naming `path`."""
    path = Path(path)
    try:
        temporary = _temporary_beside(path)
    except OSError as error:
        raise OSError(f"{path}: not written ({error.strerror or error})") from error
    try:
        try:
            yield temporary
            os.replace(temporary, path)
        except OSError as error:
            raise OSError(f"{path}: not written ({error.strerror or error})") from error
    finally:
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()


def write_atomically(path: str | Path, data: str | bytes) -> Path:
    """Writes `data` (text as UTF-8) to `path` whole, through `replacing`. Returns `path`."""
    path = Path(path)
    with replacing(path) as temporary:
        temporary.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


@contextlib.contextmanager
def staged(directory: str | Path) -> Iterator[Path]:
    """A temporary directory inside `directory` (made if missing) for a writer that takes a
    directory; once the body finishes, each file written there is renamed over its namesake in
    `directory`. The temporary directory is removed in any case."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    stage = directory / f".staged.{os.getpid()}.{secrets.token_hex(4)}"
    stage.mkdir()
    try:
        yield stage
        for written in sorted(p for p in stage.rglob("*") if p.is_file()):
            target = directory / written.relative_to(stage)
            target.parent.mkdir(parents=True, exist_ok=True)
            try:
                os.replace(written, target)
            except OSError as error:
                raise OSError(f"{target}: not written ({error.strerror or error})") from error
    finally:
        shutil.rmtree(stage, ignore_errors=True)
