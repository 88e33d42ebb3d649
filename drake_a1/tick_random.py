"""Random draws keyed by (seed, stream, MPC tick): counter-based randomness for the fault options.

A draw is a pure function of the scenario's seed, the stream (which fault) and the integer tick, so
it is the same however often, in whatever order and from whichever context it is asked for, and
needs no state. Each key gets its own generator, seeded through NumPy's `SeedSequence` with the
three words [seed, stream, tick]; seeds and ticks are below 2³² (checked in
`drake_a1.validation`), so distinct keys are distinct entropy and the streams are independent.
"""

from __future__ import annotations

import math

import numpy as np

# One stream per fault, so that turning one on does not change the other's draws.
SENSOR_NOISE_STREAM = 1
MPC_DROP_STREAM = 2
# Largest seed + 1: the seed is one 32-bit word of the generator's key (Drake's seeds are 32-bit too).
SEED_LIMIT = 2 ** 32
# Times within this fraction of a period below a tick count as that tick (as in `GaitScheduler`).
_TICK_TOLERANCE = 1e-6


def tick_index(time: float, period: float) -> int:
    """The tick k with k·period ≤ time < (k + 1)·period (a time a hair before a tick counts as it)."""
    return max(0, math.floor(time / period + _TICK_TOLERANCE))


def tick_generator(seed: int, stream: int, tick: int) -> np.random.Generator:
    """A generator for the draws of `stream` at `tick` under `seed` (all ≥ 0 and < 2³²)."""
    return np.random.default_rng([int(seed), int(stream), int(tick)])
