"""What a contact solver does to the physics of a run: foot slip in stance, penetration, the
trunk's height and attitude.

These are the figures by which a discrete contact approximation and a time step are judged
(`drake-a1 contact`): a faster solver is only worth having where they stay near the reference's.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from drake_a1.leg_kinematics import LegChains, body_states_batch
from drake_a1.model import LEGS, model_geometry, robot_of


@dataclass(frozen=True)
class ContactFigures:
    """Physics figures of one run's stance feet and trunk (over t ≥ `start`)."""

    stances: int  # stance contacts measured (a foot in scheduled stance and below the ground's surface)
    # Slip: the horizontal speed of the foot's lowest point (the foot centre's velocity plus the
    # sphere's rotation: a foot that rolls does not slip), integrated over each stance contact.
    slip_median_mm: float  # per stance contact, median, mm
    slip_p95_mm: float  # per stance contact, 95th percentile, mm
    slip_speed_mm_s: float  # mean slip speed of the stance feet, mm/s
    penetration_median_mm: float  # depth of a touching foot below the ground, median, mm
    penetration_max_mm: float  # the same, largest, mm
    height_mean_m: float  # the trunk origin's mean height, m
    height_std_mm: float  # its standard deviation, mm
    roll_rms_deg: float  # RMS roll of the trunk, degrees
    pitch_rms_deg: float  # RMS pitch of the trunk, degrees

    def as_dict(self) -> dict:
        return asdict(self)


def contact_figures(plant: MultibodyPlant, model_instance: ModelInstanceIndex, times: np.ndarray,
                    states: np.ndarray, contact: np.ndarray, start: float = 1.0) -> ContactFigures:
    """The figures of a run from its logged plant states.

    Args:
        plant, model_instance: the run's plant (for the feet's velocities).
        times: (n,) s, uniformly spaced.
        states: (n_x, n) the robot's plant states [q, v] at `times`.
        contact: (4, n) the gait's stance flags (1 stance, 0 swing), FR FL RR RL.
        start: s; samples before it are left out (the start from standing).
    """
    keep = times >= start
    times, states, contact = times[keep], states[:, keep], contact[:, keep]
    radius = model_geometry(robot_of(plant, model_instance)).foot_radius
    chains = LegChains.from_plant(plant, model_instance).arrays()
    _, trunk, feet = body_states_batch(states, *chains)
    dt = float(np.median(np.diff(times))) if len(times) > 1 else np.nan
    slip_speed = _contact_point_speeds(plant, model_instance, states, radius)  # (4, n)
    slips, speeds, depths = [], [], []
    for leg in range(len(LEGS)):
        height = feet[3 * leg + 2]
        touching = (contact[leg] > 0.5) & (height < radius)
        depths.append(radius - height[touching])
        speeds.append(slip_speed[leg][touching])
        # Contiguous runs of touching samples: one per stance (a bounce splits it; both count).
        edges = np.flatnonzero(np.diff(np.concatenate([[0], touching.astype(np.int8), [0]])))
        for first, end in zip(edges[::2], edges[1::2]):
            slips.append(float(np.sum(slip_speed[leg][first:end]) * dt))
    slips_mm = 1e3 * np.asarray(slips)
    depth_mm = 1e3 * np.concatenate(depths)
    speed = np.concatenate(speeds)

    def stat(values, f):
        return float(f(values)) if len(values) else float("nan")

    return ContactFigures(
        stances=len(slips), slip_median_mm=stat(slips_mm, np.median),
        slip_p95_mm=stat(slips_mm, lambda v: np.percentile(v, 95)),
        slip_speed_mm_s=stat(1e3 * speed, np.mean), penetration_median_mm=stat(depth_mm, np.median),
        penetration_max_mm=stat(depth_mm, np.max), height_mean_m=float(np.mean(trunk[5])),
        height_std_mm=float(1e3 * np.std(trunk[5])),
        roll_rms_deg=float(np.degrees(np.sqrt(np.mean(trunk[0] ** 2)))),
        pitch_rms_deg=float(np.degrees(np.sqrt(np.mean(trunk[1] ** 2)))))


def _contact_point_speeds(plant: MultibodyPlant, model_instance: ModelInstanceIndex, states: np.ndarray,
                          radius: float) -> np.ndarray:
    """(4, n) horizontal speed of each foot sphere's lowest point, m/s: v_foot + w_foot × (−r z)."""
    context = plant.CreateDefaultContext()
    frames = [plant.GetFrameByName(f"{leg}_foot", model_instance) for leg in LEGS]
    world = plant.world_frame()
    speeds = np.empty((len(LEGS), states.shape[1]))
    for k in range(states.shape[1]):
        plant.SetPositionsAndVelocities(context, model_instance, states[:, k])
        for leg, frame in enumerate(frames):
            V = frame.CalcSpatialVelocity(context, world, world)
            w, v = V.rotational(), V.translational()
            # w × (0, 0, −r) = (−r w_y, r w_x, 0)
            speeds[leg, k] = np.hypot(v[0] - radius * w[1], v[1] + radius * w[0])
    return speeds
