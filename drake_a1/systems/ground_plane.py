"""GroundPlaneEstimator: the ground under the robot as a plane fitted to its recent footholds."""

from __future__ import annotations

import numpy as np
from numba import njit

from drake_a1.model import LEGS
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem
from drake_a1.terrain import check_ground_estimate
from drake_a1.terrain_config import GroundEstimateConfig

# Size of the ``ground_plane`` output: [z0, dz/dx, dz/dy] of the plane z = z0 + x dz/dx + y dz/dy in W.
PLANE_SIZE = 3
# The largest roughness reported, m (a swing raised by more would leave the legs' reach).
MAX_ROUGHNESS = 0.08


class GroundPlaneEstimator(WitnessFreeLeafSystem):
    """A blind estimate of the ground: the least-squares plane through the recent footholds.

    .. pydrake_system::

        name: GroundPlaneEstimator
        input_ports:
        - foot_positions
        - contact
        output_ports:
        - ground_plane
        - ground_roughness

    - ``foot_positions`` (12): foot centres in W, FR FL RR RL.
    - ``contact`` (4): the stance flags now (`GaitScheduler`).
    - ``ground_plane`` (3): [z0 (m), dz/dx, dz/dy] of the ground plane z = z0 + x dz/dx + y dz/dy in
      W, held in state (no direct feedthrough). Its normal is (−dz/dx, −dz/dy, 1), normalised.
    - ``ground_roughness`` (1): how far the footholds stray from that plane beyond the tolerance, m:
      ``max(0, max |residual| − tolerance)`` after the update (at most MAX_ROUGHNESS), held in
      state. 0 on ground the plane describes (flat ground, a slope); the rise of a step or of rough
      ground's cells otherwise, by which the leg controller raises its swings.

    Every ``period`` s a periodic update records, for each leg that was in stance at the previous
    update and still is, where its foot centre is: the latest foothold of its current stance (a
    foot is taken from the second update of its stance on, so that a foot scheduled down but still
    landing is not taken for the ground). Each leg keeps its last ``footholds_per_leg`` footholds.
    When one of them lies farther than ``tolerance`` (m, vertically) from the current plane, the
    plane is fitted again, by least squares, to all of them (`fit_plane`): the foot centres' plane,
    moved down by the foot radius along its normal. Between refits the plane is held, so that
    contact noise within the tolerance (a foot's sink, a slip) does not move the controllers'
    references; on ground where every foothold lies on the current plane, flat ground among them,
    the estimate is exact and constant. It starts as level ground at z = 0 (where the station stands
    the robot), and the first update tests that against the feet, like any other.
    """

    def __init__(self, config: GroundEstimateConfig, period: float, foot_radius: float):
        super().__init__()
        check_ground_estimate(config)
        self._config = config
        self._foot_radius = float(foot_radius)
        legs, kept = len(LEGS), int(config.footholds_per_leg)
        self._feet_port = self.DeclareVectorInputPort("foot_positions", 3 * legs)
        self._contact_port = self.DeclareVectorInputPort("contact", legs)
        self._plane_index = self.DeclareDiscreteState(np.zeros(PLANE_SIZE))
        # Per leg, its footholds (kept × 3, W, m; the newest first) and how many are recorded.
        self._footholds_index = self.DeclareDiscreteState(np.zeros(legs * kept * 3))
        self._recorded_index = self.DeclareDiscreteState(np.zeros(legs))
        # Per leg, whether it was in stance at the previous update (1.0), and the number of refits.
        self._previous_contact_index = self.DeclareDiscreteState(np.zeros(legs))
        self._refits_index = self.DeclareDiscreteState(np.zeros(1))
        self._roughness_index = self.DeclareDiscreteState(np.zeros(1))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self._plane_port = self.DeclareStateOutputPort("ground_plane", self._plane_index)
        self._roughness_port = self.DeclareStateOutputPort("ground_roughness", self._roughness_index)

    def get_foot_positions_input_port(self):
        return self._feet_port

    def get_contact_input_port(self):
        return self._contact_port

    def get_ground_plane_output_port(self):
        return self._plane_port

    def get_ground_roughness_output_port(self):
        return self._roughness_port

    def refit_count(self, context) -> int:
        """How many times the plane has been fitted again (0 on flat ground)."""
        return int(context.get_discrete_state(self._refits_index).GetAtIndex(0))

    def _update(self, context, discrete_state):
        contact = np.asarray(self._contact_port.Eval(context)) > 0.5
        feet = np.asarray(self._feet_port.Eval(context), dtype=float).reshape(len(LEGS), 3)
        update_footholds(discrete_state.get_mutable_value(self._footholds_index),
                         discrete_state.get_mutable_value(self._recorded_index),
                         discrete_state.get_mutable_value(self._previous_contact_index), feet, contact,
                         int(self._config.footholds_per_leg))
        footholds, recorded = self.footholds(discrete_state.get_value(self._footholds_index),
                                             discrete_state.get_value(self._recorded_index))
        plane = discrete_state.get_mutable_value(self._plane_index)
        if not len(footholds):
            return
        tolerance = self._config.tolerance
        farthest = np.max(np.abs(plane_residuals(plane, footholds, self._foot_radius)))
        if farthest > tolerance:
            plane[:] = fit_plane(footholds, self._foot_radius, plane)
            refits = discrete_state.get_mutable_value(self._refits_index)
            refits[0] += 1.0
            farthest = np.max(np.abs(plane_residuals(plane, footholds, self._foot_radius)))
        stray = farthest - tolerance
        discrete_state.get_mutable_value(self._roughness_index)[0] = min(max(stray, 0.0), MAX_ROUGHNESS)

    def footholds(self, stored: np.ndarray, recorded: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(the recorded footholds (n, 3), the number per leg) from the state's arrays."""
        kept = int(self._config.footholds_per_leg)
        stored = np.asarray(stored).reshape(len(LEGS), kept, 3)
        counts = np.asarray(recorded).astype(int)
        return np.concatenate([stored[leg, :counts[leg]] for leg in range(len(LEGS))]), counts


@njit(cache=True)
def update_footholds(footholds: np.ndarray, recorded: np.ndarray, previous_contact: np.ndarray, feet: np.ndarray,
                     contact: np.ndarray, kept: int) -> None:
    """Records this update's footholds in place (see `GroundPlaneEstimator`): a leg in stance now
    and at the previous update writes its foot into its newest slot; at the second update of a
    stance the older footholds move one slot back first."""
    legs = feet.shape[0]
    for leg in range(legs):
        if contact[leg] and previous_contact[leg] > 0.5:
            base = leg * kept * 3
            if previous_contact[leg] < 1.5:  # the second update of this stance: a new foothold
                for slot in range(kept - 1, 0, -1):
                    for axis in range(3):
                        footholds[base + 3 * slot + axis] = footholds[base + 3 * (slot - 1) + axis]
                recorded[leg] = min(recorded[leg] + 1.0, kept)
            for axis in range(3):
                footholds[base + axis] = feet[leg, axis]
        # 0: in swing; 1: the first update of a stance; 2: later in it.
        previous_contact[leg] = 0.0 if not contact[leg] else (1.0 if previous_contact[leg] < 0.5 else 2.0)


def plane_residuals(plane: np.ndarray, footholds: np.ndarray, foot_radius: float) -> np.ndarray:
    """Vertical distances (n,) of the foot centres `footholds` (n, 3) from the centres' plane of
    ground `plane` ([z0, dz/dx, dz/dy]), m."""
    z0, slope_x, slope_y = plane
    centres = z0 + slope_x * footholds[:, 0] + slope_y * footholds[:, 1] + foot_radius * np.sqrt(
        1.0 + slope_x * slope_x + slope_y * slope_y)
    return footholds[:, 2] - centres


def fit_plane(footholds: np.ndarray, foot_radius: float, fallback: np.ndarray | None = None) -> np.ndarray:
    """The ground plane [z0, dz/dx, dz/dy] under feet whose centres are `footholds` (n, 3): the
    least-squares plane z = c + x dz/dx + y dz/dy through the centres, moved down by the foot
    radius along its normal. Footholds that fix no tilt (fewer than three, or all on a line) give
    a level plane at their mean height (the `fallback`'s tilt when given)."""
    footholds = np.asarray(footholds, dtype=float)
    design = np.column_stack([np.ones(len(footholds)), footholds[:, 0], footholds[:, 1]])
    if len(footholds) >= 3 and np.linalg.matrix_rank(design[:, 1:] - design[:, 1:].mean(axis=0), tol=1e-3) == 2:
        (centre, slope_x, slope_y), *_ = np.linalg.lstsq(design, footholds[:, 2], rcond=None)
    else:
        slope_x, slope_y = (0.0, 0.0) if fallback is None else (float(fallback[1]), float(fallback[2]))
        centre = float(np.mean(footholds[:, 2] - slope_x * footholds[:, 0] - slope_y * footholds[:, 1]))
    return np.array([centre - foot_radius * np.sqrt(1.0 + slope_x ** 2 + slope_y ** 2), slope_x, slope_y])
