"""Hostile stores, counts and outputs: a sweep store that is read-only, damaged or foreign; a seed or
a count out of range; more workers than runs; an output that is ``-``, that is (by another path) a
file the command reads, or whose write fails. Each refusal is one line naming what is wrong, exit 2,
within seconds, and leaves every file as it was; a write that fails leaves the summary printed and
no partial file."""

import contextlib
import errno
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

import drake_a1.diagrams.cases
import drake_a1.diagrams.experiments
import drake_a1.diagrams.outputs
import drake_a1.diagrams.simulation
import drake_a1.diagrams.sweep
import drake_a1.diagrams.sweep_store
from drake_a1.diagrams._pool import MAX_WORKERS, pool_size
from drake_a1.diagrams.cli import main
from drake_a1.diagrams.outputs import replacing, staged, write_atomically
from drake_a1.diagrams.sweep import MAX_SCENARIOS, MAX_SEED, read_sweep, run_sweep
from drake_a1.diagrams.sweep_store import stored_runs
from drake_a1.metrics import RunSummary
from test_bad_inputs import TROT
from test_sweep import ImmediateExecutor, fake_run

SHORT = 2.0
FAST = ["--controllers", "baseline", "--duration", "2", "--no-progress"]


def snapshot(directory: Path) -> dict[str, bytes]:
    """Every file under `directory` (hidden ones too) and its bytes."""
    return {str(p.relative_to(directory)): p.read_bytes() for p in sorted(directory.rglob("*")) if p.is_file()}


def command(arguments: list[str]) -> int:
    try:
        return main(arguments)
    except SystemExit as exit_:  # argparse's usage errors
        return exit_.code


def refused(arguments: list[str], capsys) -> str:
    """Runs `drake-a1 ARGUMENTS`, asserts a one-line refusal within 5 s, exit 2; returns the line."""
    capsys.readouterr()
    start = time.perf_counter()
    code = command(arguments)
    seconds = time.perf_counter() - start
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert code == 2, (code, out, err)
    assert len(lines) == 1 and "error" in lines[0] and "Traceback" not in err, err
    assert seconds < 5.0
    return lines[0]


@pytest.fixture
def no_runs(monkeypatch):
    """The sweep's worker replaced by one that fails the test: a refusal comes before any run."""

    def run(*args):
        raise AssertionError("a run started")

    monkeypatch.setattr(drake_a1.diagrams.sweep, "_run_case", run)
    monkeypatch.setattr(drake_a1.diagrams.sweep, "compile_kernels", lambda controllers: None)
    monkeypatch.setattr(drake_a1.diagrams.sweep, "local_pool", lambda workers: contextlib.nullcontext(ImmediateExecutor()))


def make_store(path: Path, scenarios: int = 3) -> Path:
    """A valid sweep store of `scenarios` × (baseline, periodic), with stand-in rows."""
    original = drake_a1.diagrams.sweep._run_case
    drake_a1.diagrams.sweep._run_case = fake_run([])
    try:
        run_sweep(scenarios, path, duration=SHORT, controllers=("baseline", "periodic"), executor=ImmediateExecutor())
    finally:
        drake_a1.diagrams.sweep._run_case = original
    return path


# 1. A read-only store ---------------------------------------------------------------------------

def test_a_store_is_only_ever_read_read_only_and_nothing_is_created_beside_it(tmp_path, monkeypatch, capsys):
    store = make_store(tmp_path / "store.sqlite")
    before = snapshot(tmp_path)
    opened = []
    connect = sqlite3.connect

    def recording_connect(database, *args, **kwargs):
        opened.append(str(database))
        return connect(database, *args, **kwargs)

    monkeypatch.setattr(drake_a1.diagrams.sweep_store.sqlite3, "connect", recording_connect)
    monkeypatch.chdir(tmp_path)
    store.chmod(0o444)
    tmp_path.joinpath("out").mkdir()
    assert main(["sweep", "--summary-only", "store.sqlite", "--export", "out/rows.csv"]) == 0
    assert "| baseline | 3 |" in capsys.readouterr().out
    assert opened and all("mode=ro" in uri for uri in opened), opened
    assert len(read_sweep(tmp_path / "out" / "rows.csv")) == 6
    shutil.rmtree(tmp_path / "out")
    assert snapshot(tmp_path) == before  # no journal, WAL or shared-memory file beside it


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("setpriv") is None,
                    reason="needs root to run the summary as another user")
def test_a_store_in_a_read_only_directory_is_summarised_by_a_user_who_cannot_write_there():
    # Root ignores permissions: the summary runs as nobody, for whom the directory is read-only.
    top = Path(tempfile.mkdtemp(prefix="read-only-store-"))
    try:
        directory, exports, cache = top / "results", top / "exports", top / "numba"
        directory.mkdir()
        make_store(directory / "store.sqlite")
        for writable in (exports, cache):
            writable.mkdir()
            writable.chmod(0o777)
        (directory / "store.sqlite").chmod(0o444)
        directory.chmod(0o555)
        top.chmod(0o755)
        before = snapshot(directory)
        result = subprocess.run(
            ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", sys.executable, "-m",
             "drake_a1.diagrams.cli", "sweep", "--summary-only", str(directory / "store.sqlite"), "--export",
             str(exports / "rows.csv")], capture_output=True, text=True, timeout=120,
            env=os.environ | {"NUMBA_CACHE_DIR": str(cache)})
        assert result.returncode == 0, result.stderr
        assert "| periodic | 3 |" in result.stdout
        assert len(read_sweep(exports / "rows.csv")) == 6
        resume = subprocess.run(
            ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", sys.executable, "-m",
             "drake_a1.diagrams.cli", "sweep", "-n", "4", *FAST, "--output", str(directory / "store.sqlite")],
            capture_output=True, text=True, timeout=120, env=os.environ | {"NUMBA_CACHE_DIR": str(cache)})
        [line] = resume.stderr.strip().splitlines()
        assert resume.returncode == 2 and "error" in line and "store.sqlite" in line, resume.stderr
        assert snapshot(directory) == before
    finally:
        for path in top.rglob("*"):
            with contextlib.suppress(OSError):
                path.chmod(0o755)
        shutil.rmtree(top, ignore_errors=True)


# 2. A damaged or foreign store ------------------------------------------------------------------

def _cut_mid_page(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2 + 100])


def _cut_at_a_page(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: 2 * 4096])


def _null_index(path: Path) -> None:
    with contextlib.closing(sqlite3.connect(path)) as db:
        db.execute('UPDATE runs SET "index" = NULL WHERE rowid = 2')
        db.commit()


def _foreign(path: Path) -> None:
    path.unlink()
    with contextlib.closing(sqlite3.connect(path)) as db:
        db.execute("CREATE TABLE measurements (t REAL, value REAL)")
        db.execute("INSERT INTO measurements VALUES (0.0, 1.0)")
        db.commit()


def _not_sqlite(path: Path) -> None:
    path.write_text("index,controller\n0,baseline\n")


DAMAGES = {"cut mid-page": (_cut_mid_page, "damaged sweep store"),
           "cut at a page": (_cut_at_a_page, "damaged sweep store"),
           "index NULL": (_null_index, "row 2: index is null"),
           "another schema": (_foreign, "not a sweep store"),
           "not SQLite": (_not_sqlite, "not a sweep store (not an SQLite file)")}
USES = {"summary": ["sweep", "--summary-only", "store.sqlite"],
        "export": ["sweep", "--summary-only", "store.sqlite", "--export", "rows.csv"],
        "resume": ["sweep", "-n", "4", *FAST, "--output", "store.sqlite"]}


@pytest.mark.parametrize("use", USES)
@pytest.mark.parametrize("damage", DAMAGES)
def test_a_damaged_or_foreign_store_is_refused_and_left_byte_for_byte(damage, use, tmp_path, monkeypatch, capsys,
                                                                      no_runs):
    change, expected = DAMAGES[damage]
    change(make_store(tmp_path / "store.sqlite", scenarios=40))
    before = snapshot(tmp_path)
    monkeypatch.chdir(tmp_path)
    line = refused(USES[use], capsys)
    assert "store.sqlite" in line and expected in line, line
    assert snapshot(tmp_path) == before


# 3. The seed ------------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", [str(2**63), "-1", str(2**64), str(10**30)])
def test_a_seed_out_of_range_is_refused_before_any_run(seed, tmp_path, monkeypatch, capsys, no_runs):
    monkeypatch.chdir(tmp_path)
    line = refused(["sweep", "--seed", seed, "-n", "1", *FAST], capsys)
    assert f"seed = {seed}: must be" in line
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="seed = 9223372036854775808: must be at most 9223372036854775807"):
        run_sweep(1, tmp_path / "api.sqlite", seed=2**63, executor=ImmediateExecutor())
    assert list(tmp_path.iterdir()) == []


def test_the_largest_seed_is_stored_and_read_back(tmp_path, monkeypatch):
    monkeypatch.setattr(drake_a1.diagrams.sweep, "_run_case", fake_run([]))
    store = tmp_path / "store.sqlite"
    run_sweep(1, store, seed=MAX_SEED, duration=SHORT, controllers=("baseline",), executor=ImmediateExecutor())
    assert [row["seed"] for row in read_sweep(store)] == [MAX_SEED]


# 4. Counts and workers --------------------------------------------------------------------------

def test_a_count_beyond_the_cap_is_refused_at_once(tmp_path, monkeypatch, capsys, no_runs):
    monkeypatch.chdir(tmp_path)
    line = refused(["sweep", "-n", "1000000000", *FAST], capsys)
    assert f"scenario count = 1000000000: must be at most {MAX_SCENARIOS}" in line
    assert list(tmp_path.iterdir()) == []


def _interrupting_run(after: int):
    calls = []
    run = fake_run(calls)

    def interrupting(*args):
        if len(calls) == after:
            raise KeyboardInterrupt
        return run(*args)

    return interrupting


@pytest.mark.parametrize("after", [5, 0])
def test_the_largest_sweep_starts_at_once_and_an_interruption_says_what_is_stored(after, tmp_path, monkeypatch, capsys,
                                                                                  no_runs):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(drake_a1.diagrams.sweep, "_run_case", _interrupting_run(after))
    start = time.perf_counter()
    assert main(["sweep", "-n", str(MAX_SCENARIOS), *FAST, "--workers", "1"]) == 130
    assert time.perf_counter() - start < 5.0  # the scenarios are drawn as they are submitted
    stored = stored_runs(tmp_path / "sweep.sqlite")
    assert (stored > 0) == (after > 0)
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        f"interrupted: the finished runs are in sweep.sqlite ({stored} stored); the same command resumes" if stored
        else "interrupted: no run was stored")


def test_a_pool_is_never_larger_than_its_runs_nor_the_maximum(tmp_path, monkeypatch, capsys):
    assert pool_size(40, 1) == 1 and pool_size(None, 36) == min(os.cpu_count(), 36)
    assert pool_size(10_000) == MAX_WORKERS and pool_size(3, 0) == 1
    sizes = []

    def pool(workers):
        sizes.append(workers)
        return contextlib.nullcontext(ImmediateExecutor())

    monkeypatch.setattr(drake_a1.diagrams.sweep, "local_pool", pool)
    monkeypatch.setattr(drake_a1.diagrams.sweep, "compile_kernels", lambda controllers: None)
    monkeypatch.setattr(drake_a1.diagrams.sweep, "_run_case", fake_run([]))
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "-n", "1", *FAST, "--workers", "40"]) == 0
    assert sizes == [1]

    class Stop(Exception):
        pass

    def record(workers, jobs=None):  # the pool's size, as local_pool makes it
        sizes.append(pool_size(workers, jobs))
        raise Stop

    for module in (drake_a1.diagrams.experiments, drake_a1.diagrams.cases):
        monkeypatch.setattr(module, "local_pool", record)
        monkeypatch.setattr(module, "compile_kernels", lambda controllers: None)
    for arguments, runs in ((["table1", "--workers", "40"], 36),
                            (["cases", "none", "--controllers", "baseline", "--workers", "40"],
                             len(drake_a1.diagrams.cases.suite_cases("none")))):
        with pytest.raises(Stop):
            main(arguments)
        assert sizes[-1] == runs


@pytest.mark.parametrize("arguments", [["sweep", "--workers", "300"], ["table1", "--workers", "300"],
                                       ["cases", "none", "--workers", "300"], ["bench", "--table1", "300"]],
                         ids=["sweep", "table1", "cases", "bench"])
def test_more_workers_than_the_maximum_are_refused(arguments, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert f"300 must be at most {MAX_WORKERS}" in refused(arguments, capsys)
    assert list(tmp_path.iterdir()) == []


# 5. Outputs -------------------------------------------------------------------------------------

STANDARD_STREAMS = [["run", "-"], ["run", TROT, "--html", "-"], ["run", TROT, "--npz", "-"], ["graphviz", "-"],
                    ["graphviz", "d.dot", "--scenario", "-"], ["table1", "--out", "-"], ["table1", "--report", "-"],
                    ["cases", "none", "--out", "-"], ["cases", "none", "--report", "-"], ["bench", "--json", "-"],
                    ["bench", "--report", "-"], ["contact", "--out", "-"], ["sweep", "--output", "-"],
                    ["sweep", "--export", "-"], ["sweep", "--summary-only", "-"], ["sweep", "--scenario", "-"],
                    ["sweep", "--report", "-"]]


@pytest.mark.parametrize("arguments", STANDARD_STREAMS, ids=[" ".join(a[:1] + a[-2:-1]) for a in STANDARD_STREAMS])
def test_a_dash_where_a_file_is_expected_is_refused(arguments, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert "'-' is not a" in refused(arguments, capsys)
    assert list(tmp_path.iterdir()) == []


OVERWRITES = {
    "run --npz, a symlink to the scenario": (["run", "s.yaml", "--npz", "link"], "would overwrite it"),
    "graphviz, by another path": (["graphviz", "sub/../s.yaml", "--scenario", "s.yaml"], "would overwrite it"),
    "run --html and --npz, one file": (["run", "s.yaml", "--html", "both.npz", "--npz", "both"],
                                       "are the same file"),
    "sweep --export, a symlink to the store it reads": (
        ["sweep", "--summary-only", "store.sqlite", "--export", "store.csv"], "would overwrite it"),
    "sweep --output, a symlink to the base scenario": (
        ["sweep", "--scenario", "s.yaml", "--output", "s.sqlite", *FAST], "would overwrite it"),
    "table1 --out and --report, one directory": (["table1", "--out", "sub", "--report", "sub"], "are the same file"),
    "sweep --report, over the base scenario": (["sweep", "--scenario", "sub/sweep.md", "--report", "sub", *FAST],
                                               "would overwrite it"),
}


@pytest.mark.parametrize("case", OVERWRITES)
def test_no_output_is_an_input_by_any_path_nor_another_output(case, tmp_path, monkeypatch, capsys, no_runs):
    arguments, expected = OVERWRITES[case]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "s.yaml").write_text(Path(TROT).read_text())
    (tmp_path / "sub" / "sweep.md").write_text(Path(TROT).read_text())
    (tmp_path / "link.npz").symlink_to("s.yaml")
    (tmp_path / "s.sqlite").symlink_to("s.yaml")
    make_store(tmp_path / "store.sqlite")
    (tmp_path / "store.csv").symlink_to("store.sqlite")
    before = snapshot(tmp_path)
    assert expected in refused(arguments, capsys)
    assert snapshot(tmp_path) == before


def test_a_write_is_whole_or_not_at_all(tmp_path, monkeypatch):
    target = tmp_path / "figures.json"
    target.write_text("the previous figures")
    target.chmod(0o640)
    write_atomically(target, "new figures")
    assert target.read_text() == "new figures" and (target.stat().st_mode & 0o777) == 0o640

    def full(self, data):
        with open(self, "wb") as file:
            file.write(data[:3])
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_bytes", full)
    with pytest.raises(OSError, match="figures.json: not written .No space left on device."):
        write_atomically(target, "figures that do not fit")
    monkeypatch.undo()
    assert target.read_text() == "new figures" and [p.name for p in tmp_path.iterdir()] == ["figures.json"]

    with pytest.raises(OSError, match="taken.md: not written"):
        with replacing(tmp_path / "taken.md") as temporary:
            temporary.write_text("text")
            (tmp_path / "taken.md").mkdir()  # made after the check, before the rename
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures.json", "taken.md"]

    with pytest.raises(RuntimeError):
        with staged(tmp_path / "out") as stage:
            (stage / "cases.md").write_text("half")
            raise RuntimeError("the writer failed")
    assert list((tmp_path / "out").iterdir()) == []


def _fake_run_scenario(taken: Path):
    def run_scenario(scenario, meshcat=None, record=False, **blocks):
        taken.mkdir()  # the output's name taken by a directory while the run ran
        summary = RunSummary(duration=scenario.duration, wall_time=1.0, mse_vx_x1000=1.25, mse_vy_x1000=1.0,
                             mse_yaw_rate_x1000=1.0)
        return SimpleNamespace(summary=summary, recording="<html></html>" if record else "")

    return run_scenario


def test_a_failed_write_keeps_the_summary_and_says_so_in_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(drake_a1.diagrams.simulation, "run_scenario", _fake_run_scenario(tmp_path / "run.html"))
    code = main(["run", TROT, "--quiet", "--html", "run.html"])
    out, err = capsys.readouterr()
    assert code == 2 and "1000" in out and "scenario:" in out
    assert err.strip().splitlines() == ["error: run.html: not written (Is a directory)"]
    assert [p.name for p in tmp_path.iterdir()] == ["run.html"] and not any((tmp_path / "run.html").iterdir())

    make_store(tmp_path / "store.sqlite")
    before = snapshot(tmp_path)

    def no_room(source, target):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(drake_a1.diagrams.outputs.os, "replace", no_room)
    for arguments, name in ((["--export", "rows.csv"], "rows.csv"), (["--report", "report"], "sweep.md")):
        code = main(["sweep", "--summary-only", "store.sqlite", *arguments])
        out, err = capsys.readouterr()
        assert code == 2 and "| baseline | 3 |" in out
        [line] = err.strip().splitlines()
        assert line.startswith("error: ") and f"{name}: not written (No space left on device)" in line
        assert {k: v for k, v in snapshot(tmp_path).items()} == before  # no partial file, no temporary one


@pytest.mark.parametrize("arguments, existing, content", [
    (["run", "s.yaml", "--html", "notes.txt"], "notes.txt", b"my notes"),
    (["run", "s.yaml", "--npz", "old"], "old.npz", b"not numpy's"),
    (["run", "s.yaml", "--html", "page.html"], "page.html", b"plain text, no markup"),
    (["graphviz", "d.dot"], "d.dot", b"my own notes"),
    (["bench", "--json", "b.json"], "b.json", b"figures: 3"),
], ids=["a text file", "an npz that is not one", "html that is not", "a dot file that is not", "json that is not"])
def test_an_existing_file_of_another_kind_is_not_replaced(arguments, existing, content, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text("duration: 1.6\n")
    (tmp_path / existing).write_bytes(content)
    before = snapshot(tmp_path)
    line = refused(arguments, capsys)
    assert f"{existing} exists and is not a file of the kind written there" in line
    assert snapshot(tmp_path) == before


def test_an_earlier_output_of_the_same_kind_is_replaced(tmp_path):
    import numpy as np

    from drake_a1.diagrams.outputs import check_outputs_are_not_inputs

    np.savez(tmp_path / "logs.npz", times=np.zeros(3))
    (tmp_path / "run.html").write_text("\n<!DOCTYPE html><html></html>")
    (tmp_path / "empty.json").write_bytes(b"")
    check_outputs_are_not_inputs([], [tmp_path / "logs.npz", tmp_path / "run.html", tmp_path / "empty.json",
                                      tmp_path / "new.md"])
