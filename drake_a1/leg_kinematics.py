"""Closed-form kinematics of the four legs, read off the plant once, for the 500 Hz leg controller.

The leg controller needs, at every tick, the feet's positions and Jacobians, the legs' gravity
torques and the whole-robot CoM. Asking the plant for them costs eight Python calls into Drake a
tick (about 80 µs, most of the controller's time); the legs are three revolute joints in series,
so the same quantities take a few microseconds in closed form. `LegChains.from_plant` reads the
chain from the MultibodyPlant — joint placements and axes, masses and centres of mass — so the
plant stays the one definition of the robot, and the tests hold `leg_kinematics` equal to the
plant's own answers (1e-12) at random states.

The model must be a free trunk with, per leg, three revolute joints in series from the trunk
(hip, thigh, calf) and the foot frame welded to the calf; bodies welded to a link count with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from numba import njit
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, RevoluteJoint

from drake_a1._jit import nested_kernel
from drake_a1.model import LEG_JOINTS, LEGS, TRUNK_BODY


@dataclass(frozen=True)
class LegChains:
    """The legs as serial chains, all in float64 arrays (their order is `leg_kinematics`'s)."""

    # Joint j of leg i: its frame F in the parent body P (R_PF, p_PF), its axis in F, and the child
    # body C in the joint's moving frame M (R_MC, p_MC); the joint rotates M about the axis.
    joint_rotations: np.ndarray  # (4, 3, 3, 3)
    joint_positions: np.ndarray  # (4, 3, 3)
    axes: np.ndarray  # (4, 3, 3) unit vectors
    child_rotations: np.ndarray  # (4, 3, 3, 3)
    child_positions: np.ndarray  # (4, 3, 3)
    # The mass moved by joint j and not by joint j + 1 (its child and the bodies welded to it), and
    # its centre of mass in the child's frame.
    link_masses: np.ndarray  # (4, 3) kg
    link_coms: np.ndarray  # (4, 3, 3) m
    foot_points: np.ndarray  # (4, 3) foot-frame origin in the calf's frame, m
    trunk_mass: float  # the trunk and what is welded to it, kg
    trunk_com: np.ndarray  # (3,) in the trunk frame, m
    gravity: np.ndarray  # (3,) m/s², W
    # Where each joint's angle and rate sit in the plant state [q, v].
    position_indices: np.ndarray  # (4, 3) int
    velocity_indices: np.ndarray  # (4, 3) int, offset by the number of positions
    trunk_velocity_start: int  # where the trunk's [w_WB, v_WBo] start in the state

    def arrays(self) -> tuple:
        """The fields in order, to pass to `leg_kinematics` after the state."""
        return tuple(getattr(self, field.name) for field in fields(self))

    @staticmethod
    def from_plant(plant: MultibodyPlant, model_instance: ModelInstanceIndex) -> "LegChains":
        """Reads the chains off a finalized plant; ValueError if the model is not of that shape."""
        context = plant.CreateDefaultContext()
        trunk = plant.GetBodyByName(TRUNK_BODY, model_instance)
        if not trunk.is_floating_base_body() or trunk.floating_positions_start() != 0:
            raise ValueError("the leg kinematics need the trunk to be the plant's first, free body")
        trunk_velocity_start = plant.num_positions() + trunk.floating_velocities_start_in_v()
        columns = {name: [] for name in ("joint_rotations", "joint_positions", "axes", "child_rotations",
                                        "child_positions", "link_masses", "link_coms", "foot_points",
                                        "position_indices", "velocity_indices")}
        accounted = set(plant.GetBodiesWeldedTo(trunk))
        for leg in LEGS:
            parent = trunk
            rows = {name: [] for name in columns}
            for name in LEG_JOINTS:
                joint = plant.GetJointByName(f"{leg}_{name}_joint", model_instance)
                if not isinstance(joint, RevoluteJoint) or joint.parent_body().index() != parent.index():
                    raise ValueError(f"joint {joint.name()} is not a revolute joint on {parent.name()}; the leg "
                                     "kinematics need three revolute joints in series from the trunk")
                child = joint.child_body()
                X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
                X_MC = joint.frame_on_child().GetFixedPoseInBodyFrame().inverse()
                welded = plant.GetBodiesWeldedTo(child)
                inertia = plant.CalcSpatialInertia(context, child.body_frame(), [b.index() for b in welded])
                rows["joint_rotations"].append(X_PF.rotation().matrix())
                rows["joint_positions"].append(X_PF.translation())
                rows["axes"].append(joint.revolute_axis())
                rows["child_rotations"].append(X_MC.rotation().matrix())
                rows["child_positions"].append(X_MC.translation())
                rows["link_masses"].append(inertia.get_mass())
                rows["link_coms"].append(inertia.get_com())
                rows["position_indices"].append(joint.position_start())
                rows["velocity_indices"].append(plant.num_positions() + joint.velocity_start())
                accounted.update(welded)
                parent = child
            foot = plant.GetFrameByName(f"{leg}_foot", model_instance)
            if foot.body().index() not in {b.index() for b in plant.GetBodiesWeldedTo(parent)}:
                raise ValueError(f"frame {foot.name()} is not welded to {parent.name()}")
            rows["foot_points"] = foot.CalcPose(context, parent.body_frame()).translation()
            for name, value in rows.items():
                columns[name].append(value)
        missing = {plant.get_body(i).name() for i in plant.GetBodyIndices(model_instance)} - {b.name() for b in accounted}
        if missing:
            raise ValueError(f"bodies {sorted(missing)} are on no leg chain; the leg kinematics would miss their mass")
        trunk_inertia = plant.CalcSpatialInertia(context, trunk.body_frame(),
                                                 [b.index() for b in plant.GetBodiesWeldedTo(trunk)])
        arrays = {name: np.array(value, dtype=int if name.endswith("indices") else float)
                  for name, value in columns.items()}
        return LegChains(**arrays, trunk_mass=float(trunk_inertia.get_mass()), trunk_velocity_start=trunk_velocity_start,
                         trunk_com=np.array(trunk_inertia.get_com(), dtype=float),
                         gravity=np.array(plant.gravity_field().gravity_vector(), dtype=float))


@nested_kernel
def _axis_rotation(axis: np.ndarray, angle: float, R: np.ndarray) -> None:
    """R = the rotation by `angle` about the unit `axis` (Rodrigues)."""
    x, y, z = axis[0], axis[1], axis[2]
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    R[0, 0], R[0, 1], R[0, 2] = c + t * x * x, t * x * y - s * z, t * x * z + s * y
    R[1, 0], R[1, 1], R[1, 2] = t * x * y + s * z, c + t * y * y, t * y * z - s * x
    R[2, 0], R[2, 1], R[2, 2] = t * x * z - s * y, t * y * z + s * x, c + t * z * z


@nested_kernel
def _rotate(R: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """out = R v (3-vectors; `out` may not be `v`)."""
    for i in range(3):
        out[i] = R[i, 0] * v[0] + R[i, 1] * v[1] + R[i, 2] * v[2]


@nested_kernel
def _compose(A: np.ndarray, B: np.ndarray, out: np.ndarray) -> None:
    """out = A B (3 × 3; `out` may not be `A` or `B`)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@nested_kernel
def _cross_into(a: np.ndarray, b0: float, b1: float, b2: float, out: np.ndarray) -> None:
    """out = a × b."""
    out[0] = a[1] * b2 - a[2] * b1
    out[1] = a[2] * b0 - a[0] * b2
    out[2] = a[0] * b1 - a[1] * b0


@njit(cache=True)
def leg_kinematics_into(R_WB, feet, jacobians, gravity_torques, com, com_velocity, state, joint_rotations,
                        joint_positions, axes, child_rotations, child_positions, link_masses, link_coms, foot_points,
                        trunk_mass, trunk_com, gravity, position_indices, velocity_indices, trunk_velocity_start):
    """`leg_kinematics` written into the first six arguments (buffers of its results' shapes).

    The leg controller's form: at 500 Hz, returning six new arrays to Python costs more than the
    arithmetic."""
    legs, joints = position_indices.shape
    qw, qx, qy, qz = state[0], state[1], state[2], state[3]
    norm = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw, qx, qy, qz = qw / norm, qx / norm, qy / norm, qz / norm
    R_WB[0, 0], R_WB[0, 1], R_WB[0, 2] = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)
    R_WB[1, 0], R_WB[1, 1], R_WB[1, 2] = 2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)
    R_WB[2, 0], R_WB[2, 1], R_WB[2, 2] = 2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)
    p_WB = state[4:7]
    w_WB = state[trunk_velocity_start:trunk_velocity_start + 3]
    v_WB = state[trunk_velocity_start + 3:trunk_velocity_start + 6]

    # (Element loops rather than slice assignments: numba compiles a slice assignment with its
    # shape check and formatted error message, ~2 s of the first run's compilation.)
    for leg in range(legs):
        for j in range(joints):
            gravity_torques[leg, j] = 0.0
    # Σ m, Σ m p and Σ m v over the trunk and the links, for the CoM and its velocity.
    total_mass = trunk_mass
    mass_moment = np.empty(3)
    momentum = np.empty(3)
    lever = np.empty(3)
    point = np.empty(3)
    _rotate(R_WB, trunk_com, point)
    _cross_into(w_WB, point[0], point[1], point[2], lever)
    for i in range(3):
        mass_moment[i] = trunk_mass * (p_WB[i] + point[i])
        momentum[i] = trunk_mass * (v_WB[i] + lever[i])

    R, R_WF, R_WM, R_joint = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    p, link_com, velocity = np.empty(3), np.empty(3), np.empty(3)
    origins = np.empty((joints, 3))
    axes_W = np.empty((joints, 3))
    for leg in range(legs):
        for i in range(3):  # the current link's frame in W
            p[i] = p_WB[i]
            for k in range(3):
                R[i, k] = R_WB[i, k]
        for j in range(joints):
            # Joint j's frame F in W, its axis and origin; then its child C through the rotation M.
            _compose(R, joint_rotations[leg, j], R_WF)
            _rotate(R, joint_positions[leg, j], point)
            for i in range(3):
                origins[j, i] = p[i] + point[i]
            _rotate(R_WF, axes[leg, j], axes_W[j])
            _axis_rotation(axes[leg, j], state[position_indices[leg, j]], R_joint)
            _compose(R_WF, R_joint, R_WM)
            _rotate(R_WM, child_positions[leg, j], point)
            for i in range(3):
                p[i] = origins[j, i] + point[i]
            _compose(R_WM, child_rotations[leg, j], R)
            # The link's mass point: gravity on the joints up to it, and its share of the CoM.
            _rotate(R, link_coms[leg, j], point)
            for i in range(3):
                link_com[i] = p[i] + point[i]
            _cross_into(w_WB, link_com[0] - p_WB[0], link_com[1] - p_WB[1], link_com[2] - p_WB[2], velocity)
            for i in range(3):
                velocity[i] += v_WB[i]
            mass = link_masses[leg, j]
            for k in range(j + 1):
                _cross_into(axes_W[k], link_com[0] - origins[k, 0], link_com[1] - origins[k, 1],
                            link_com[2] - origins[k, 2], lever)
                gravity_torques[leg, k] += mass * (lever[0] * gravity[0] + lever[1] * gravity[1]
                                                   + lever[2] * gravity[2])
                rate = state[velocity_indices[leg, k]]
                for i in range(3):
                    velocity[i] += lever[i] * rate
            total_mass += mass
            for i in range(3):
                mass_moment[i] += mass * link_com[i]
                momentum[i] += mass * velocity[i]
        _rotate(R, foot_points[leg], point)
        for i in range(3):
            feet[leg, i] = p[i] + point[i]
        for k in range(joints):
            _cross_into(axes_W[k], feet[leg, 0] - origins[k, 0], feet[leg, 1] - origins[k, 1],
                        feet[leg, 2] - origins[k, 2], lever)
            for i in range(3):
                jacobians[leg, i, k] = lever[i]
    for i in range(3):
        com[i] = mass_moment[i] / total_mass
        com_velocity[i] = momentum[i] / total_mass


def leg_kinematics(state, joint_rotations, joint_positions, axes, child_rotations, child_positions, link_masses,
                   link_coms, foot_points, trunk_mass, trunk_com, gravity, position_indices, velocity_indices,
                   trunk_velocity_start):
    """The trunk's orientation, the feet, their Jacobians, the legs' gravity torques and the CoM, in W.

    Args:
        state: the plant state [q, v]; q starts with the trunk's [qw qx qy qz x y z], v holds its
            [w_WB, v_WBo] in W from `trunk_velocity_start` (the plant's floating-joint convention).
        the rest: `LegChains.arrays()`.

    Returns:
        R_WB (3, 3): the trunk's orientation. feet (4, 3): foot-frame origins. jacobians (4, 3, 3): d(foot)/d(joint rates) of each leg's
        own joints (rows x y z of W). gravity_torques (4, 3): the generalized forces of gravity on
        the leg joints (the plant's `CalcGravityGeneralizedForces` there). com (3,), com_velocity (3,).

    New arrays around the compiled `leg_kinematics_into` (the leg controller's kernel, so nothing
    more is compiled for this).
    """
    legs, joints = position_indices.shape
    R_WB, feet = np.empty((3, 3)), np.empty((legs, 3))
    jacobians, gravity_torques = np.empty((legs, 3, joints)), np.empty((legs, joints))
    com, com_velocity = np.empty(3), np.empty(3)
    leg_kinematics_into(R_WB, feet, jacobians, gravity_torques, com, com_velocity, np.asarray(state, dtype=float),
                        joint_rotations, joint_positions, axes, child_rotations, child_positions, link_masses,
                        link_coms, foot_points, trunk_mass, trunk_com, gravity, position_indices, velocity_indices,
                        trunk_velocity_start)
    return R_WB, feet, jacobians, gravity_torques, com, com_velocity


def roll_pitch_yaw(R: np.ndarray) -> tuple[float, float, float]:
    """Space-fixed X-Y-Z angles of R = R_z(yaw) R_y(pitch) R_x(roll), pitch in [−pi/2, pi/2] (Drake's
    `RollPitchYaw` convention)."""
    pitch = math.atan2(-R[2, 0], math.sqrt(R[0, 0] * R[0, 0] + R[1, 0] * R[1, 0]))
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def body_states(state, *chains) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The MPC's view of the robot from the plant state (see `drake_a1.systems.body_state`).

    Returns body (12): [rpy, p_WCom, w_WB, v_WCom]; trunk (12): [rpy, p_WB, w_WB, v_WB]; the foot
    positions (12), foot after foot. `chains` are `LegChains.arrays()`.
    """
    state = np.array(state, dtype=float)  # writable, as `body_states_batch` hands the kernel its columns
    legs, joints = chains[-3].shape  # `LegChains.position_indices`
    R_WB, feet = np.empty((3, 3)), np.empty((legs, 3))
    jacobians, gravity_torques = np.empty((legs, 3, joints)), np.empty((legs, joints))  # scratch
    com, com_velocity = np.empty(3), np.empty(3)
    leg_kinematics_into(R_WB, feet, jacobians, gravity_torques, com, com_velocity, state, *chains)
    rpy = roll_pitch_yaw(R_WB)
    w_WB = state[chains[-1]:chains[-1] + 3]  # from `LegChains.trunk_velocity_start`
    v_WB = state[chains[-1] + 3:chains[-1] + 6]
    return (np.concatenate([rpy, com, w_WB, com_velocity]), np.concatenate([rpy, state[4:7], w_WB, v_WB]),
            feet.ravel())


def body_states_batch(states: np.ndarray, *chains) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`body_states` of each column of `states` (n_x, n): body (12, n), trunk (12, n), feet (12, n)."""
    states = np.asarray(states, dtype=float)
    n = states.shape[1]
    position_indices, trunk_velocity_start = chains[-3], chains[-1]  # `LegChains`' last three fields
    legs, joints = position_indices.shape
    R_WB, feet = np.empty((n, 3, 3)), np.empty((n, legs, 3))
    jacobians, gravity_torques = np.empty((legs, 3, joints)), np.empty((legs, joints))  # scratch
    com, com_velocity = np.empty((n, 3)), np.empty((n, 3))
    # Writable, as the leg controller's state from its input port is: numba compiles one
    # specialization per array type (writable or not), and this way both share one (a test holds it).
    columns = np.array(states.T, order="C")
    for k in range(n):
        leg_kinematics_into(R_WB[k], feet[k], jacobians, gravity_torques, com[k], com_velocity[k], columns[k], *chains)
    w = slice(trunk_velocity_start, trunk_velocity_start + 3)
    v = slice(trunk_velocity_start + 3, trunk_velocity_start + 6)
    rpy = np.empty((3, n))
    for k in range(n):
        rpy[:, k] = roll_pitch_yaw(R_WB[k])
    body = np.concatenate([rpy, com.T, states[w], com_velocity.T])
    trunk = np.concatenate([rpy, states[4:7], states[w], states[v]])
    return body, trunk, feet.reshape(n, legs * 3).T
