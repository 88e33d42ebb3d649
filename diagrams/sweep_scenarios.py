"""The scenarios of a Monte-Carlo sweep (`drake_a1.diagrams.sweep`): drawn, seeded, bounded.

Scenario ``i`` of a sweep with seed ``s`` is drawn from ``numpy.random.default_rng([s, i])``, so it
is the same whatever the number of scenarios: a sweep can be grown, or resumed, with the same seed.
The draws, in this order:

- amplitude A, N: uniform in [0, 25];
- frequency f, Hz: uniform in [0.2, 2];
- static offset d_s, N: uniform in [−15, 15];
- phase phi, rad: uniform in [0, 2 pi) (a random phase, so that the sweep does not only test
  sinusoids that start at zero; the periodic regressor estimates the phase);
- direction angle a, rad: uniform in [0, 2 pi); the force acts along ``[cos a, sin a, 0]`` in W;
- forward speed, m/s: one of 0.0, 0.3, 0.7, held for the whole run;
- ``Scenario.random_seed``: an integer in [0, 2^31).

Bounds, checked before any run (`check_count_and_seed`): at most `MAX_SCENARIOS` scenarios (a
million scenarios of the five controllers are 5 million runs of about 10 s of CPU each, some 600
CPU-days: a large cluster's allocation, and a store of about a gigabyte); a seed in [0, 2^63 − 1]
(each row stores it as SQLite's 64-bit integer; numpy's seeds have no upper bound).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["AMPLITUDE_RANGE", "FREQUENCY_RANGE", "MAX_SCENARIOS", "MAX_SEED", "OFFSET_RANGE", "SPEEDS",
           "DrawnScenarios", "SweepScenario", "check_count_and_seed", "check_whole", "sweep_scenario",
           "sweep_scenarios"]

AMPLITUDE_RANGE = (0.0, 25.0)  # N
FREQUENCY_RANGE = (0.2, 2.0)  # Hz
OFFSET_RANGE = (-15.0, 15.0)  # N
SPEEDS = (0.0, 0.3, 0.7)  # m/s, forward
MAX_SCENARIOS = 1_000_000  # per sweep (see the module docstring)
MAX_SEED = 2**63 - 1  # SQLite's largest integer


@dataclass(frozen=True)
class SweepScenario:
    """One random disturbance scenario of a sweep (see the module docstring for the draws)."""

    index: int
    seed: int  # the sweep's seed
    amplitude: float  # A, N
    frequency: float  # f, Hz
    offset: float  # d_s, N
    phase: float  # phi, rad
    direction_angle: float  # a, rad: the force acts along [cos a, sin a, 0] in W
    speed: float  # forward command, m/s
    random_seed: int  # Scenario.random_seed

    @property
    def direction(self) -> list[float]:
        return [math.cos(self.direction_angle), math.sin(self.direction_angle), 0.0]


def sweep_scenario(seed: int, index: int) -> SweepScenario:
    """Scenario `index` of the sweep with seed `seed`, drawn from ``default_rng([seed, index])``."""
    rng = np.random.default_rng([seed, index])
    return SweepScenario(
        index=index, seed=seed, amplitude=float(rng.uniform(*AMPLITUDE_RANGE)),
        frequency=float(rng.uniform(*FREQUENCY_RANGE)), offset=float(rng.uniform(*OFFSET_RANGE)),
        phase=float(rng.uniform(0.0, 2 * math.pi)), direction_angle=float(rng.uniform(0.0, 2 * math.pi)),
        speed=SPEEDS[int(rng.integers(len(SPEEDS)))], random_seed=int(rng.integers(2**31)))


def sweep_scenarios(count: int, seed: int = 0) -> list[SweepScenario]:
    """Scenarios 0 … count − 1 of the sweep with seed `seed`."""
    return list(DrawnScenarios(count, seed))


def check_count_and_seed(count: int, seed: int) -> None:
    """ValueError for a scenario count outside [1, MAX_SCENARIOS] or a seed outside [0, MAX_SEED]."""
    check_whole("scenario count", count, 1, MAX_SCENARIOS, "scenarios per sweep")
    check_whole("seed", seed, 0, MAX_SEED, "SQLite's largest integer, 2^63 − 1")


class DrawnScenarios(Sequence):
    """Scenarios 0 … count − 1 of the sweep with seed `seed`, each drawn when it is read."""

    def __init__(self, count: int, seed: int):
        check_count_and_seed(count, seed)
        self.count, self.seed = int(count), int(seed)

    def __len__(self) -> int:
        return self.count

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self.count))]
        if not 0 <= index < self.count:
            raise IndexError(index)
        return sweep_scenario(self.seed, index)

    def get(self, index: int) -> SweepScenario | None:
        """Scenario `index`, or None when the sweep has no such scenario."""
        return sweep_scenario(self.seed, index) if isinstance(index, int) and 0 <= index < self.count else None


def check_whole(name: str, value, minimum: int, maximum: int | None = None, what: str = "") -> None:
    """ValueError unless `value` is a whole number (not a bool) in [minimum, maximum]; `what` says
    what the maximum is."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} = {value!r}: must be a whole number ≥ {minimum}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{name} = {value!r}: must be at most {maximum} ({what})")
