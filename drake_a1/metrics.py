"""Metrics of a run: velocity tracking error, height, attitude and falls, from logged signals."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_a1.model import model_geometry

# A trunk below this height (m), touching the ground, or tilted past FALL_TILT counts as a fall.
FALL_HEIGHT = 0.15
FALL_TILT = np.radians(60.0)
# Metrics start after this time, s (the protocol's [1, T] window).
METRIC_START = 1.0


def velocity_mse(times: np.ndarray, commanded: np.ndarray, measured: np.ndarray, start: float,
                 end: float = np.inf) -> float:
    """Mean of (commanded − measured)² over samples with start ≤ t ≤ end, (m/s)²; NaN if none."""
    mask = (times >= start - 1e-9) & (times <= end + 1e-9)
    if not np.any(mask):
        return float("nan")
    return float(np.mean((commanded[mask] - measured[mask]) ** 2))


def lowest_trunk_corner(trunk_state: np.ndarray) -> np.ndarray:
    """Height of the lowest corner of the trunk's collision box for each sample (12, n) → (n,), m.

    Below zero the trunk touches the ground (the box is exact geometry against a flat ground)."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners_B = signs * model_geometry().trunk_half_extents  # (8, 3)
    roll, pitch = trunk_state[0], trunk_state[1]
    # The bottom row of R_WB = R_z(yaw) R_y(pitch) R_x(roll) (Drake's RollPitchYaw): the world z of
    # each trunk axis, whatever the yaw.
    z_row = np.stack([-np.sin(pitch), np.cos(pitch) * np.sin(roll), np.cos(pitch) * np.cos(roll)])
    return trunk_state[5] + np.min(corners_B @ z_row, axis=0)


def fall_time(times: np.ndarray, trunk_state: np.ndarray) -> float | None:
    """First time the trunk is below FALL_HEIGHT, touches the ground, or has |roll| or |pitch| past
    FALL_TILT; None if it never does."""
    tilted = (np.abs(trunk_state[0]) > FALL_TILT) | (np.abs(trunk_state[1]) > FALL_TILT)
    fallen = (trunk_state[5] < FALL_HEIGHT) | (lowest_trunk_corner(trunk_state) < 0.0) | tilted
    if not np.any(fallen):
        return None
    return float(times[np.argmax(fallen)])


@dataclass
class RunSummary:
    """Figures of one run. MSE figures are 1000 × mean squared error of world-frame vx, (m/s)²."""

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
    fell: bool = False
    fell_at: float | None = None  # s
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
    def mse_valid(self) -> bool:
        """Tracking figures mean something only for a run that did not fall."""
        return not self.fell

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.duration / self.wall_time if self.wall_time > 0 else float("nan")

    def format(self) -> str:
        fell = f"fell at t = {self.fell_at:.2f} s" if self.fell else "no fall"
        segments = ", ".join(f"{m:.3f}" for m in self.segment_mse_vx_x1000)
        invalid = "" if self.mse_valid else "  [INVALID: the robot fell]"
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
              regressor_times: np.ndarray = np.zeros(0), commanded_height: float = float("nan")) -> RunSummary:
    """The RunSummary of logged signals (each (dim, n) against `times`).

    The command is in the heading frame; the measured velocities are the trunk's in W, compared
    directly (the runs this is meant for keep the heading near zero, as the paper's protocol does).
    """
    duration = float(times[-1]) if len(times) else 0.0
    start = METRIC_START
    mse = [1000 * velocity_mse(times, command[i], trunk_state[9 + i] if i < 2 else trunk_state[8], start)
           for i in range(3)]
    segments = [1000 * velocity_mse(times, command[0], trunk_state[9], max(a, start), b) for a, b in segment_bounds
                if b > start and a < duration]
    mask = times >= start
    roll_rate = 1000 * velocity_mse(times, np.zeros(len(times)), trunk_state[6], start)
    height = 1000 * velocity_mse(times, np.full(len(times), commanded_height), body_state[5], start)
    falls = fall_time(times, trunk_state)
    solve_ms = 1e3 * np.asarray(solve_times)
    return RunSummary(
        duration=duration, wall_time=wall_time, mse_vx_x1000=mse[0], mse_vy_x1000=mse[1],
        mse_yaw_rate_x1000=mse[2], segment_mse_vx_x1000=segments, mse_planar_x1000=mse[0] + mse[1],
        mse_roll_rate_x1000=roll_rate, mse_height_x1000=height,
        mean_com_height=float(np.mean(body_state[5, mask])) if np.any(mask) else float("nan"),
        horizontal_drift=float(np.max(np.linalg.norm(body_state[3:5] - body_state[3:5, :1], axis=0))),
        max_abs_roll_deg=float(np.degrees(np.max(np.abs(trunk_state[0, mask])))) if np.any(mask) else float("nan"),
        max_abs_pitch_deg=float(np.degrees(np.max(np.abs(trunk_state[1, mask])))) if np.any(mask) else float("nan"),
        fell=falls is not None, fell_at=falls,
        mpc_solve_ms_median=float(np.median(solve_ms)) if len(solve_ms) else float("nan"),
        mpc_solve_ms_p99=float(np.percentile(solve_ms, 99)) if len(solve_ms) else float("nan"),
        regressor_update_ms_median=float(1e3 * np.median(regressor_times)) if len(regressor_times) else float("nan"))
