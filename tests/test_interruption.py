"""SIGTERM to `drake-a1 table1` or `cases` (a cluster's time limit, `kill`) stops their worker
processes with them; before, the workers ran on as orphans (the sweep's own test: test_sweep.py)."""

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


def children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError, IndexError, ValueError):
            # pid (comm) state ppid ...: the fields after the last ")".
            if int(stat.read_text().rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(stat.parent.name))
    return found


@pytest.mark.slow
@pytest.mark.parametrize("command", [["table1"], ["cases", "none", "--duration", "20"]], ids=["table1", "cases"])
def test_sigterm_stops_the_workers_too(tmp_path, command, session_alive_after):
    log = tmp_path / "stderr.txt"
    with log.open("w") as stderr_file:  # a file, not a pipe: orphaned workers would hold a pipe open
        process = subprocess.Popen([sys.executable, "-m", "drake_a1.diagrams.cli", *command, "--workers", "2", "--out",
                                    str(tmp_path / "out")], stdout=subprocess.DEVNULL, stderr=stderr_file,
                                   start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while len(children(process.pid)) < 2:  # the two workers, busy with their first runs
            assert process.poll() is None and time.monotonic() < deadline, "no workers started"
            time.sleep(0.2)
        time.sleep(2.0)
        signalled = time.monotonic()
        process.send_signal(signal.SIGTERM)  # to the parent only
        process.wait(timeout=60)
        stopping = time.monotonic() - signalled
        left = session_alive_after(process.pid, 1.0)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
    stderr = log.read_text()
    assert process.returncode == 130 and "interrupted" in stderr, (process.returncode, stderr)
    assert not left, "worker processes are still running"
    assert stopping < 5.0  # stopped, not waited for (a run takes ~8 s or more)
