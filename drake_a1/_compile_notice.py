"""One line when numba compiles the package's kernels (the first run after an install or a change),
so that no run is silently slow; nothing when they load from numba's on-disk cache."""

from __future__ import annotations

import logging
import time

from numba.core import event

_log = logging.getLogger("drake_a1")


class _FirstCompile(event.Listener):
    """Logs once per process, at the first compilation of one of this package's kernels, and on
    request how long the compilations took."""

    def __init__(self):
        self.announced = False
        self.depth = 0
        self.started = 0.0
        self.seconds = 0.0  # wall time spent compiling the package's kernels (outermost compilations)

    def on_start(self, compile_event):
        if self.depth == 0:
            self.started = time.perf_counter()
            if not self.announced and _is_ours(compile_event):
                self.announced = True
                # WARNING so that it shows with logging unconfigured too (Python's last-resort handler).
                _log.warning("compiling the numba kernels (first run after an install or a change only; "
                             "later runs load them from numba's cache) ...")
        self.depth += 1

    def on_end(self, compile_event):
        self.depth -= 1
        if self.depth == 0 and self.announced:
            self.seconds += time.perf_counter() - self.started


def _is_ours(compile_event) -> bool:
    dispatcher = compile_event.data.get("dispatcher")
    return getattr(getattr(dispatcher, "py_func", None), "__module__", "").startswith("drake_a1.")


def announce(processes: int = 1) -> None:
    """The line of a first compilation, said ahead of it (`drake_a1._kernels.compile_kernels`)."""
    if not LISTENER.announced:
        LISTENER.announced = True
        on = f" on {processes} processes" if processes > 1 else ""
        _log.warning("compiling the numba kernels%s (first run after an install or a change only; "
                     "later runs load them from numba's cache) ...", on)


def compile_seconds() -> float:
    """Wall time this process has spent compiling the package's kernels so far, s."""
    return LISTENER.seconds


LISTENER = _FirstCompile()
event.register("numba:compile", LISTENER)
