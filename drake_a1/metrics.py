"""Metrics of a run: velocity tracking error, height, attitude and falls, from logged signals."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_a1.model import model_geometry
from drake_a1.robots import DEFAULT_ROBOT

# A trunk origin more than FALL_DROP (m) below the commanded CoM height (below FALL_HEIGHT, m,
# where no height is commanded), touching the ground, or tilted past FALL_TILT counts as a fall.
# 0.13 m below the default 0.28 m is 0.15 m: the knees folded, the trunk resting on the legs.
FALL_DROP = 0.13
FALL_HEIGHT = 0.15
FALL_TILT = np.radians(60.0)
# Metrics start after this time, s (the protocol's [1, T] window).
METRIC_START = 1.0
# The shortest metric window with figures, s: about a gait cycle (0.468 s), so that a figure is an
# error over the trot, not over a phase of it.
MIN_METRIC_WINDOW = 0.5


def velocity_mse(times: np.ndarray, commanded: np.ndarray, measured: np.ndarray, start: float,
                 end: float = np.inf) -> float:
    """Mean of (commanded − measured)² over samples with start ≤ t ≤ end, (m/s)²; NaN if none."""
    mask = (times >= start - 1e-9) & (times <= end + 1e-9)
    if not np.any(mask):
        return float("nan")
    return float(np.mean((commanded[mask] - measured[mask]) ** 2))


def heading_velocity(trunk_state: np.ndarray) -> np.ndarray:
    """The trunk's horizontal velocity in its heading frame (W rotated by the trunk's yaw), (2, n),
    m/s, from trunk states (12, n): the frame of the command's vx and vy."""
    yaw, vx, vy = trunk_state[2], trunk_state[9], trunk_state[10]
    cos, sin = np.cos(yaw), np.sin(yaw)
    return np.stack([cos * vx + sin * vy, -sin * vx + cos * vy])


def lowest_trunk_corner(trunk_state: np.ndarray, robot: str = DEFAULT_ROBOT) -> np.ndarray:
    """Height of the lowest corner of `robot`'s trunk collision box for each sample (12, n) → (n,), m.

    Below zero the trunk touches the ground (the box is exact geometry against a flat ground)."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners_B = signs * model_geometry(robot).trunk_half_extents  # (8, 3)
    roll, pitch = trunk_state[0], trunk_state[1]
    # The bottom row of R_WB = R_z(yaw) R_y(pitch) R_x(roll) (Drake's RollPitchYaw): the world z of
    # each trunk axis, whatever the yaw.
    z_row = np.stack([-np.sin(pitch), np.cos(pitch) * np.sin(roll), np.cos(pitch) * np.cos(roll)])
    return trunk_state[5] + np.min(corners_B @ z_row, axis=0)


# Leaving the ground counts as a failure like a fall: the CoM this far above the commanded height,
# m, or no foot near the ground (its centre within FOOT_CONTACT_CLEARANCE of its radius, m) for
# longer than MAX_FLIGHT, s (longer than a gait's flight: the pronk's is 0.156 s, the bound's and the flying trot's 0.026 s).
LIFT_HEIGHT = 0.25
FOOT_CONTACT_CLEARANCE = 0.03
MAX_FLIGHT = 0.25


def lift_off_time(times: np.ndarray, body_state: np.ndarray, commanded_height: float,
                  feet: np.ndarray | None = None, robot: str = DEFAULT_ROBOT) -> float | None:
    """First time the robot has left the ground (see LIFT_HEIGHT, MAX_FLIGHT); None if it never does.

    Args:
        feet: (12, n) the foot positions in W, foot after foot (None: the CoM height alone)."""
    lifted = body_state[5] > commanded_height + LIFT_HEIGHT if np.isfinite(commanded_height) else np.zeros(len(times), bool)
    first = float(times[np.argmax(lifted)]) if np.any(lifted) else None
    if feet is not None and len(times):
        airborne = np.min(feet[2::3], axis=0) > model_geometry(robot).foot_radius + FOOT_CONTACT_CLEARANCE
        # Flights: runs of airborne samples; the first that lasts longer than MAX_FLIGHT.
        edges = np.flatnonzero(np.diff(np.concatenate([[0], airborne.astype(np.int8), [0]])))
        for begin, end in zip(edges[::2], edges[1::2]):
            if times[end - 1] - times[begin] > MAX_FLIGHT:
                flight = float(times[begin])
                first = flight if first is None else min(first, flight)
                break
    return first


def fall_time(times: np.ndarray, trunk_state: np.ndarray, commanded_height: float = float("nan"),
              robot: str = DEFAULT_ROBOT) -> float | None:
    """First time the trunk is FALL_DROP below `commanded_height` (m; below FALL_HEIGHT where it is
    NaN), touches the ground, or has |roll| or |pitch| past FALL_TILT; None if it never does."""
    lowest = commanded_height - FALL_DROP if np.isfinite(commanded_height) else FALL_HEIGHT
    tilted = (np.abs(trunk_state[0]) > FALL_TILT) | (np.abs(trunk_state[1]) > FALL_TILT)
    fallen = (trunk_state[5] < lowest) | (lowest_trunk_corner(trunk_state, robot) < 0.0) | tilted
    if not np.any(fallen):
        return None
    return float(times[np.argmax(fallen)])


def failure_time(times: np.ndarray, trunk_state: np.ndarray, body_state: np.ndarray, commanded_height: float,
                 feet: np.ndarray | None = None, robot: str = DEFAULT_ROBOT) -> tuple[float | None, str]:
    """(first time, "fell" or "left the ground") of a fall (`fall_time`) or a lift-off
    (`lift_off_time`), whichever came first; (None, "") if neither."""
    fall = fall_time(times, trunk_state, commanded_height, robot)
    lift = lift_off_time(times, body_state, commanded_height, feet, robot)
    if fall is not None and (lift is None or fall <= lift):
        return fall, "fell"
    return (lift, "left the ground") if lift is not None else (None, "")


@dataclass
class RunSummary:
    """Figures of one run. MSE figures are 1000 × mean squared errors, (m/s)² for velocities: vx and
    vy in the heading frame (`heading_velocity`), the command's frame; the yaw rate about W's z."""

    duration: float  # simulated, s
    wall_time: float  # s
    mse_vx_x1000: float  # over [METRIC_START, duration]
    mse_vy_x1000: float
    mse_yaw_rate_x1000: float
    segment_mse_vx_x1000: list[float] = field(default_factory=list)
    mean_com_height: float = float("nan")  # m, over [METRIC_START, duration]
    horizontal_drift: float = float("nan")  # m, largest CoM distance in x-y from where it started
    max_abs_roll_deg: float = float("nan")
    max_abs_pitch_deg: float = float("nan")
    fell: bool = False  # fell or left the ground (`fall_kind` says which)
    fell_at: float | None = None  # s
    fall_kind: str = ""  # "fell", "left the ground", or "" (no fall)
    # The simulation stopped at this time because it diverged (Drake's solver failed, or a state
    # went non-finite), and why; its figures are then invalid.
    diverged_at: float | None = None
    diverged_because: str = ""
    # 1000 × mean of (vx − vx*)² + (vy − vy*)² over [METRIC_START, duration]: the error of a push
    # in any horizontal direction.
    mse_planar_x1000: float = float("nan")
    # 1000 × mean of the trunk's roll rate (world x angular velocity)², (rad/s)², and of
    # (CoM height − the MPC's commanded height)², m², over [METRIC_START, duration].
    mse_roll_rate_x1000: float = float("nan")
    mse_height_x1000: float = float("nan")
    mpc_solve_ms_median: float = float("nan")
    mpc_solve_ms_p99: float = float("nan")
    regressor_update_ms_median: float = float("nan")
    # MPC solves that failed (the previous plan, shifted, was used); None for an MPC that does not count them.
    mpc_failures: int | None = 0
    # MPC ticks dropped by the fault option (not solved; the previous plan, shifted); None likewise.
    mpc_dropped: int | None = 0

    @property
    def window_too_short(self) -> bool:
        """The metric window [METRIC_START, duration] is shorter than MIN_METRIC_WINDOW (or empty)."""
        return self.duration < METRIC_START + MIN_METRIC_WINDOW

    @property
    def mse_valid(self) -> bool:
        """Tracking figures mean something only for a run that did not fall, leave the ground or
        diverge, and that reached the metric window."""
        return not (self.fell or self.diverged_at is not None or self.window_too_short)

    @property
    def failure(self) -> str:
        """What went wrong, one line ("" for a run whose figures are valid)."""
        if self.diverged_at is not None:
            return f"the simulation diverged at t = {self.diverged_at:.3f} s: {self.diverged_because}"
        if self.fell:
            return f"the robot {self.fall_kind or 'fell'} at t = {self.fell_at:.2f} s"
        if self.window_too_short:
            return (f"the run ({self.duration:g} s) is too short for the metric window, which starts at "
                    f"{METRIC_START:g} s and needs {MIN_METRIC_WINDOW:g} s: no figures")
        return ""

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.duration / self.wall_time if self.wall_time > 0 else float("nan")

    def format(self) -> str:
        if self.window_too_short and self.diverged_at is None and not self.fell:
            return (f"{self.failure}\n"
                    f"real-time factor {self.realtime_factor:.2f} ({self.duration:g} s in {self.wall_time:.1f} s)")
        fell = f"{self.fall_kind or 'fell'} at t = {self.fell_at:.2f} s" if self.fell else "no fall"
        segments = ", ".join(f"{m:.3f}" for m in self.segment_mse_vx_x1000)
        invalid = "" if self.mse_valid else f"  [INVALID: {self.failure}]"
        return (f"1000 x MSE vx [{METRIC_START:g}, {self.duration:g}] s: {self.mse_vx_x1000:.3f}  "
                f"(per segment: {segments}){invalid}\n"
                f"1000 x MSE vy: {self.mse_vy_x1000:.3f}   1000 x MSE yaw rate: {self.mse_yaw_rate_x1000:.3f}   "
                f"planar (vx, vy): {self.mse_planar_x1000:.3f}   roll rate: {self.mse_roll_rate_x1000:.3f}   "
                f"CoM height: {self.mse_height_x1000:.4f}\n"
                f"mean CoM height: {self.mean_com_height:.4f} m   CoM drift in x-y: {self.horizontal_drift:.4f} m\n"
                f"max |roll| {self.max_abs_roll_deg:.2f} deg   max |pitch| {self.max_abs_pitch_deg:.2f} deg   {fell}\n"
                f"MPC update: median {_or_na(self.mpc_solve_ms_median, 'ms')}, "
                f"p99 {_or_na(self.mpc_solve_ms_p99, 'ms')}   "
                f"regressor update: median {_or_na(self.regressor_update_ms_median, 'ms')}   "
                f"failed MPC solves: {_or_na(self.mpc_failures)}   dropped MPC ticks: {_or_na(self.mpc_dropped)}\n"
                f"real-time factor {self.realtime_factor:.2f} ({self.duration:g} s in {self.wall_time:.1f} s)")


def _or_na(value, unit: str = "") -> str:
    """A diagnostic figure, or "n/a" where the block does not offer it (None or NaN)."""
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return "n/a"
    if isinstance(value, float):
        return f"{value:.2f} {unit}".rstrip()
    return f"{value} {unit}".rstrip()


def summarize(times: np.ndarray, command: np.ndarray, trunk_state: np.ndarray, body_state: np.ndarray,
              segment_bounds: list[tuple[float, float]], wall_time: float, solve_times: np.ndarray,
              regressor_times: np.ndarray = np.zeros(0), commanded_height: float = float("nan"),
              feet: np.ndarray | None = None, robot: str = DEFAULT_ROBOT) -> RunSummary:
    """The RunSummary of logged signals (each (dim, n) against `times`).

    The command is in the heading frame, and so are the measured vx and vy it is compared with (the
    trunk's velocity rotated by its measured yaw); the yaw rate is the trunk's about W's z.
    """
    duration = float(times[-1]) if len(times) else 0.0
    start = METRIC_START
    velocity = heading_velocity(trunk_state)
    mse = [1000 * velocity_mse(times, command[i], velocity[i] if i < 2 else trunk_state[8], start)
           for i in range(3)]
    segments = [1000 * velocity_mse(times, command[0], velocity[0], max(a, start), b) for a, b in segment_bounds
                if b > start and a < duration]
    mask = times >= start
    roll_rate = 1000 * velocity_mse(times, np.zeros(len(times)), trunk_state[6], start)
    height = 1000 * velocity_mse(times, np.full(len(times), commanded_height), body_state[5], start)
    falls, kind = failure_time(times, trunk_state, body_state, commanded_height, feet, robot)
    solve_ms = 1e3 * np.asarray(solve_times)
    return RunSummary(
        duration=duration, wall_time=wall_time, mse_vx_x1000=mse[0], mse_vy_x1000=mse[1],
        mse_yaw_rate_x1000=mse[2], segment_mse_vx_x1000=segments, mse_planar_x1000=mse[0] + mse[1],
        mse_roll_rate_x1000=roll_rate, mse_height_x1000=height,
        mean_com_height=float(np.mean(body_state[5, mask])) if np.any(mask) else float("nan"),
        horizontal_drift=float(np.max(np.linalg.norm(body_state[3:5] - body_state[3:5, :1], axis=0))),
        max_abs_roll_deg=float(np.degrees(np.max(np.abs(trunk_state[0, mask])))) if np.any(mask) else float("nan"),
        max_abs_pitch_deg=float(np.degrees(np.max(np.abs(trunk_state[1, mask])))) if np.any(mask) else float("nan"),
        fell=falls is not None, fell_at=falls, fall_kind=kind,
        mpc_solve_ms_median=float(np.median(solve_ms)) if len(solve_ms) else float("nan"),
        mpc_solve_ms_p99=float(np.percentile(solve_ms, 99)) if len(solve_ms) else float("nan"),
        regressor_update_ms_median=float(1e3 * np.median(regressor_times)) if len(regressor_times) else float("nan"))
