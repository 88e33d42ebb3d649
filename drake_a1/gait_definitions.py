"""The named gaits: each a period, a duty and the legs' phase offsets (docs/method.md, "Gaits")."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class GaitDefinition:
    """A gait as phase offsets, duty and period (`GAITS`; docs/method.md, "Gaits")."""

    period: float  # the cycle, s: a whole number of MPC periods
    duty: float  # the fraction of the cycle each foot is on the ground
    phase_offsets: tuple[float, ...]  # each leg's touchdown as a fraction of the cycle, FR FL RR RL
    # The MPC's force-rate weight the gait needs, 1/N², where the scenario leaves it to the preset;
    # None: the preset's.
    force_rate_weight: float | None = None


# The named gaits (`GaitConfig.kind`), in MPC periods of 0.026 s: MIT Cheetah's offsets, in its leg
# order FR FL RR RL (the package's), and its 10-tick cycle where the A1 holds it (docs/method.md, "Gaits").
GAITS = {
    # Diagonal pairs, FR+RL against FL+RR: 18 ticks, 9 down (the paper's trot).
    "trot": GaitDefinition(0.468, 0.5, (0.0, 0.5, 0.5, 0.0)),
    # Four-beat lateral sequence RL, FL, RR, FR, three feet down at every tick: 20 ticks, 15 down.
    "walk": GaitDefinition(0.52, 0.75, (0.75, 0.25, 0.5, 0.0)),
    # Lateral pairs, FL+RL against FR+RR, all four down between them: 10 ticks, 7 down. Its
    # rocking excites the roll mode that the preset's force-rate weight damps in a stand.
    "pace": GaitDefinition(0.26, 0.7, (0.5, 0.0, 0.5, 0.0), force_rate_weight=1e-4),
    # Front pair against rear pair, a tick in the air after each: 10 ticks, 4 down.
    "bound": GaitDefinition(0.26, 0.4, (0.5, 0.5, 0.0, 0.0)),
    # All four feet together, then 6 ticks in the air: 10 ticks, 4 down. Four feet pushing at once
    # excite the same roll mode.
    "pronk": GaitDefinition(0.26, 0.4, (0.0, 0.0, 0.0, 0.0), force_rate_weight=1e-4),
    # The trot's pairs with a tick in the air between them: 10 ticks, 4 down.
    "flying_trot": GaitDefinition(0.26, 0.4, (0.0, 0.5, 0.5, 0.0)),
    # All four feet down (the period is not used: a switch from a stand is at the segment's start).
    "stand": GaitDefinition(0.468, 1.0, (0.0, 0.0, 0.0, 0.0)),
}
