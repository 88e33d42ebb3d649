"""The one clock of the controllers: ticks of a period counted as integers.

Every system that acts on a tick (the MPC, the gait, the sensor noise, the fault draws) reads its
tick count from here, and every check that one period is a whole number of another uses
`whole_ticks`, so that a time landing a hair before a tick (floating-point sums of periods) is
read as that tick everywhere alike.
"""

from __future__ import annotations

import math

# Times within this fraction of a period below a tick count as that tick; the same tolerance
# decides whether one period is a whole number of another.
TICK_TOLERANCE = 1e-6


def tick_and_fraction(time: float, period: float) -> tuple[int, float]:
    """The tick k with k·period ≤ time < (k + 1)·period (≥ 0), and the elapsed fraction of it in [0, 1]."""
    ratio = time / period
    tick = max(0, math.floor(ratio + TICK_TOLERANCE))
    return tick, min(max(ratio - tick, 0.0), 1.0)


def tick_index(time: float, period: float) -> int:
    """The tick k with k·period ≤ time < (k + 1)·period (a time a hair before a tick counts as it)."""
    return max(0, math.floor(time / period + TICK_TOLERANCE))


def whole_ticks(duration: float, period: float) -> int | None:
    """`duration / period` as an int when it is a whole number ≥ 1 (within TICK_TOLERANCE), else None."""
    ratio = duration / period
    count = round(ratio)
    if abs(ratio - count) > TICK_TOLERANCE or count < 1:
        return None
    return int(count)
