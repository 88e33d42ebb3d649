"""Footholds and swing-foot trajectories, shared by the MPC (planned lever arms) and the leg
controller (swing targets), so that both plan the same footholds."""

from __future__ import annotations

import numpy as np

GRAVITY = 9.81  # m/s²
# Largest shift of a foothold from the hip's mid-stance position, m (per axis).
MAX_FOOTHOLD_SHIFT = 0.3


def rotation_z(yaw: float | np.ndarray) -> np.ndarray:
    """R_z(yaw) as (3, 3), or (n, 3, 3) for an array of angles."""
    c, s = np.cos(yaw), np.sin(yaw)
    if np.ndim(yaw) == 0:
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    R = np.zeros(np.shape(yaw) + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def _rotate_xy(yaw: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(yaw), np.sin(yaw)
    return c * x - s * y, s * x + c * y


def raibert_footholds(p_W: np.ndarray, yaw: float, v_W: np.ndarray, command: np.ndarray,
                      time_to_touchdown: np.ndarray, stance_duration: float, gain: float,
                      anchors_B: np.ndarray, foot_height: float) -> np.ndarray:
    """World footholds (4, 3) for feet that touch down after `time_to_touchdown` (4,) s.

    The robot is predicted to move with the command until touchdown. Each foot goes under its hip's
    position at mid-stance, plus the Raibert correction ``gain (v − v_cmd)`` and the centripetal
    term of a turn.

    Args:
        p_W: trunk (or CoM) position now, m.
        yaw: trunk yaw now, rad.
        v_W: measured velocity in W, m/s (3,).
        command: [vx, vy, yaw_rate] in the heading frame.
        anchors_B: (4, 3) nominal foot positions in the trunk frame (only x, y are used).
        foot_height: height of the foot centre on the ground, m.
    """
    vx, vy, yaw_rate = command[0], command[1], command[2]
    t = np.asarray(time_to_touchdown, dtype=float)
    # Heading at touchdown and at mid-stance.
    yaw_touchdown = yaw + yaw_rate * t
    yaw_mid = yaw_touchdown + 0.5 * yaw_rate * stance_duration
    vx_now, vy_now = _rotate_xy(yaw, vx, vy)
    vx_td, vy_td = _rotate_xy(yaw_touchdown, vx, vy)
    hip_x, hip_y = _rotate_xy(yaw_mid, anchors_B[:, 0], anchors_B[:, 1])
    # Centripetal correction of a turn: 0.5 sqrt(h/g) (v × w).
    centripetal = 0.5 * np.sqrt(max(p_W[2], 0.05) / GRAVITY) * yaw_rate
    shift_x = 0.5 * stance_duration * vx_td + gain * (v_W[0] - vx_now) + centripetal * v_W[1]
    shift_y = 0.5 * stance_duration * vy_td + gain * (v_W[1] - vy_now) - centripetal * v_W[0]
    footholds = np.empty((len(t), 3))
    footholds[:, 0] = p_W[0] + vx_now * t + hip_x + np.clip(shift_x, -MAX_FOOTHOLD_SHIFT, MAX_FOOTHOLD_SHIFT)
    footholds[:, 1] = p_W[1] + vy_now * t + hip_y + np.clip(shift_y, -MAX_FOOTHOLD_SHIFT, MAX_FOOTHOLD_SHIFT)
    footholds[:, 2] = foot_height
    return footholds


def swing_reference(p0: np.ndarray, pf: np.ndarray, phase: np.ndarray, duration: float,
                    apex_height: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity (n, 3) on a cubic-Bézier swing from `p0` to `pf` (n, 3).

    Horizontally the foot follows ``p0 + (pf − p0)(3s² − 2s³)``; vertically it rises by
    `apex_height` in the first half of the swing and comes down to `pf` in the second, each half a
    cubic Bézier, so it leaves and lands with zero velocity.
    """
    s = np.clip(phase, 0.0, 1.0)
    first = s < 0.5
    s2 = np.where(first, 2.0 * s, 2.0 * s - 1.0)
    # Blends (3s² − 2s³) and their time derivatives for the whole swing (xy) and each half (z).
    blend = np.stack([s * s * (3.0 - 2.0 * s), s2 * s2 * (3.0 - 2.0 * s2)], axis=1)  # (n, 2)
    rate = np.stack([6.0 * s * (1.0 - s), 12.0 * s2 * (1.0 - s2)], axis=1) / duration
    apex = p0[:, 2] + apex_height
    start = p0.copy()
    delta = pf - p0
    start[:, 2] = np.where(first, p0[:, 2], apex)
    delta[:, 2] = np.where(first, apex, pf[:, 2]) - start[:, 2]
    column = [0, 0, 1]  # x, y use the whole-swing blend; z the half-swing one
    return start + delta * blend[:, column], delta * rate[:, column]
