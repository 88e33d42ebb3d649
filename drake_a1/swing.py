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
    zero, one = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([c, -s, zero], -1), np.stack([s, c, zero], -1),
                     np.stack([zero, zero, one], -1)], -2)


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
        v_W: measured horizontal velocity in W, m/s (3,).
        command: [vx, vy, yaw_rate] in the heading frame.
        anchors_B: (4, 3) nominal foot positions in the trunk frame (only x, y are used).
        foot_height: height of the foot centre on the ground, m.
    """
    yaw_rate = command[2]
    t = np.asarray(time_to_touchdown, dtype=float)
    # Heading at mid-stance, and the commanded velocity rotated into W at touchdown.
    yaw_touchdown = yaw + yaw_rate * t
    yaw_mid = yaw_touchdown + 0.5 * yaw_rate * stance_duration
    v_cmd_B = np.array([command[0], command[1], 0.0])
    v_cmd_W = (rotation_z(yaw_touchdown) @ v_cmd_B)[:, :2]  # (4, 2)
    v_cmd_now = (rotation_z(yaw) @ v_cmd_B)[:2]
    trunk_at_touchdown = p_W[:2] + v_cmd_now * t[:, None]
    hip_mid = trunk_at_touchdown + np.einsum("nij,nj->ni", rotation_z(yaw_mid)[:, :2, :2], anchors_B[:, :2])
    shift = 0.5 * stance_duration * v_cmd_W + gain * (v_W[:2] - v_cmd_now)
    # Centripetal correction of a turn: 0.5 sqrt(h/g) (v × w).
    h = max(p_W[2], 0.05)
    shift += 0.5 * np.sqrt(h / GRAVITY) * np.array([v_W[1] * yaw_rate, -v_W[0] * yaw_rate])
    shift = np.clip(shift, -MAX_FOOTHOLD_SHIFT, MAX_FOOTHOLD_SHIFT)
    footholds = np.empty((len(t), 3))
    footholds[:, :2] = hip_mid + shift
    footholds[:, 2] = foot_height
    return footholds


def swing_reference(p0: np.ndarray, pf: np.ndarray, phase: np.ndarray, duration: float,
                    apex_height: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity (n, 3) on a cubic-Bézier swing from `p0` to `pf` (n, 3).

    Horizontally the foot follows ``p0 + (pf − p0)(3s² − 2s³)``; vertically it rises by
    `apex_height` in the first half of the swing and comes down to `pf` in the second, each half a
    cubic Bézier, so it leaves and lands with zero velocity.
    """
    s = np.clip(np.asarray(phase, dtype=float), 0.0, 1.0)[:, None]
    blend, rate = 3 * s**2 - 2 * s**3, 6 * s * (1 - s) / duration
    position = p0 + (pf - p0) * blend
    velocity = (pf - p0) * rate
    apex = p0[:, 2:3] + apex_height
    first = s < 0.5
    s2 = np.where(first, 2 * s, 2 * s - 1)
    blend2, rate2 = 3 * s2**2 - 2 * s2**3, 12 * s2 * (1 - s2) / duration
    z_from, z_to = np.where(first, p0[:, 2:3], apex), np.where(first, apex, pf[:, 2:3])
    position[:, 2:3] = z_from + (z_to - z_from) * blend2
    velocity[:, 2:3] = (z_to - z_from) * rate2
    return position, velocity
