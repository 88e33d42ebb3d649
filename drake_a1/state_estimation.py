"""The arithmetic of the state estimator: a Mahony attitude filter and a linear Kalman filter.

`StateEstimator` (the LeafSystem) keeps the filters' state in its Context, one vector laid out by
`StateLayout`, and calls compiled kernels once a sample: `attitude_sample` (the Mahony filter),
the legs' kinematics (`drake_a1.leg_kinematics.leg_kinematics_into`), `legs_sample` (the stance
velocities, the rolling feet, the contact schedule's trust, the footholds and latched ground
heights), the estimator's `ground_heights` (the height each stance foot is measured at),
`correct_sample` (the Kalman filter) and, after the kinematics of the estimate, `write_outputs`.
(A kernel calls no kernel of another module: numba's cache would not see that module change.)

The Kalman filter's state is x = [p_WB (3), v_WB (3), p_WF (4 × 3)], the trunk origin's position and
velocity and the four foot centres, all in W. Its prediction integrates the accelerometer (rotated
to W, gravity added back); a stance foot's centre moves as its sphere rolls on the ground
(``w_calf × r n``, n the normal of the plane through the four last footholds), a swing foot with a
large process noise. Its measurements, per leg: the foot relative to the trunk from the encoders
(``p_WF − p_WB = R_WB p_BF(q)``); for a stance foot, the trunk velocity that moves the foot so
(``v_WB = w_calf × r n − (w_WB × (p_WF − p_WB) + J q̇)``); and for a stance foot, its height equal
to its touchdown height, so that the absolute height follows the ground the feet stand on,
whatever its shape, not a flat floor at 0. A landing foot's height is measured from the feet that
were down: the trunk's height at the last sample as their latched heights and their legs'
``p_WF − p_WB`` then put it (an offset from the trunk's estimate then), plus the landing leg's.
Over the trust ramp that follows, while the foot settles under its load, its height follows the
leg on the trunk's estimate moved by that offset. (The trunk's estimate alone is used when no foot
was down, after a flight.) So the trunk's vertical errors between two touchdowns are not handed on
from foot to foot: the footholds keep the heights the legs measure between them.
The measurements' noises are independent, so they are applied one scalar row at a time (the same
posterior as the batch update, with no matrix inverse).

The attitude is a Mahony filter on the accelerometer's reading less the trunk's own acceleration:
``u = (f_B − R_WBᵀ a_W) / g`` is "up" (the specific force of gravity alone), with f_B the last
sample's reading and a_W the change of the Kalman filter's velocity over that sample (the
acceleration the reading stood for). The error between it and the estimate's up,
``e = u × R_WBᵀ e_z``, turns the estimate towards it at ``attitude_gain`` and feeds a gyroscope-bias
estimate at ``attitude_integral_gain``. As the filter predicts its velocity from that same reading
rotated by the attitude, u is the estimate's up less the legs' velocity corrections over g dt: a
tilt shows as the horizontal velocity the legs keep taking back, and the trunk's own acceleration
(speeding up, a foot's impact) leaves no tilt behind. Nothing observes the yaw: it follows the
gyroscope and drifts with its bias and noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from drake_a1._jit import nested_kernel
from drake_a1.sensing_config import KalmanConfig

# Kalman state layout: [p_WB, v_WB, p_WF of each leg].
POSITION, VELOCITY = slice(0, 3), slice(3, 6)
FEET_START = 6
KALMAN_SIZE = 18
LEG_COUNT = 4
# A swing foot's process noise, m/√s: it moves at up to a few m/s relative to the ground.
SWING_FOOT_PROCESS_NOISE = 1.0
# A time long before the run: a foot in stance from the start has been down "forever".
LONG_AGO = -1e9
# Indices into the parameter vector handed to the kernels (`parameters`).
(_ATTITUDE_GAIN, _INTEGRAL_GAIN, _Q_POSITION, _Q_VELOCITY, _Q_FOOT, _R_FOOT, _R_VELOCITY, _R_HEIGHT, _RAMP, _SCALE,
 _DT, _GRAVITY_NORM, _MPC_PERIOD, _FOOT_RADIUS) = range(14)


def parameters(config: KalmanConfig, period: float, gravity_norm: float, mpc_period: float,
               foot_radius: float) -> np.ndarray:
    """The filter's numbers, as the kernels take them."""
    return np.array([config.attitude_gain, config.attitude_integral_gain, config.position_process_noise,
                     config.velocity_process_noise, config.foot_process_noise, config.foot_position_noise,
                     config.foot_velocity_noise, config.foot_height_noise, config.trust_ramp, config.trust_scale,
                     period, gravity_norm, mpc_period, foot_radius], dtype=float)


@dataclass(frozen=True)
class StateLayout:
    """Where each part of the estimator's state vector starts (sizes in `SIZES`)."""

    nq: int
    nv: int
    PARTS = ("quaternion", "gyro_bias", "mean", "covariance", "touchdown", "height", "latched", "was_stance", "last",
             "plant_state", "body_state", "trunk_state", "foot_positions", "footholds", "landing_offset",
             "previous_velocity", "previous_reading", "previous_relative")

    def sizes(self) -> dict[str, int]:
        legs = LEG_COUNT
        return {"quaternion": 4, "gyro_bias": 3, "mean": KALMAN_SIZE, "covariance": KALMAN_SIZE ** 2,
                "touchdown": legs, "height": legs, "latched": legs, "was_stance": legs, "last": 1,
                "plant_state": self.nq + self.nv, "body_state": 12, "trunk_state": 12, "foot_positions": 3 * legs,
                "footholds": 3 * legs, "landing_offset": legs, "previous_velocity": 3,
                "previous_reading": 3, "previous_relative": legs}

    def slices(self) -> dict[str, slice]:
        slices, start = {}, 0
        for name, size in self.sizes().items():
            slices[name] = slice(start, start + size)
            start += size
        return slices

    def size(self) -> int:
        return sum(self.sizes().values())

    def starts(self) -> np.ndarray:
        """The starts in PARTS order, then nq and nv (the kernels' `layout`)."""
        slices = self.slices()
        return np.array([slices[name].start for name in self.PARTS] + [self.nq, self.nv], dtype=np.int64)


(_QUATERNION, _GYRO_BIAS, _MEAN, _COVARIANCE, _TOUCHDOWN, _HEIGHT, _LATCHED, _WAS_STANCE, _LAST, _PLANT, _BODY, _TRUNK,
 _FEET, _FOOTHOLDS, _OFFSET, _PREVIOUS_VELOCITY, _PREVIOUS_READING,
 _PREVIOUS_RELATIVE, _NQ, _NV) = range(20)


@nested_kernel
def _ground_normal(vector, footholds_start, legs):
    """The unit normal of the least-squares plane z = a + b x + c y through the feet's last
    footholds; e_z when they do not span a plane (collinear)."""
    M, rhs = np.zeros((3, 3)), np.zeros(3)
    for leg in range(legs):
        row = (1.0, vector[footholds_start + 3 * leg], vector[footholds_start + 3 * leg + 1])
        z = vector[footholds_start + 3 * leg + 2]
        for i in range(3):
            rhs[i] += row[i] * z
            for j in range(3):
                M[i, j] += row[i] * row[j]
    normal = np.array([0.0, 0.0, 1.0])
    if abs(np.linalg.det(M)) > 1e-8:
        coefficients = np.linalg.solve(M, rhs)
        normal[0], normal[1] = -coefficients[1], -coefficients[2]
        normal /= math.sqrt(normal[0] ** 2 + normal[1] ** 2 + 1.0)
    return normal


@nested_kernel
def _rotate_about(axis, angle, R):
    """R = the rotation by `angle` about the unit `axis` (Rodrigues)."""
    x, y, z = axis[0], axis[1], axis[2]
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    R[0, 0], R[0, 1], R[0, 2] = c + t * x * x, t * x * y - s * z, t * x * z + s * y
    R[1, 0], R[1, 1], R[1, 2] = t * x * y + s * z, c + t * y * y, t * y * z - s * x
    R[2, 0], R[2, 1], R[2, 2] = t * x * z - s * y, t * y * z + s * x, c + t * z * z


@njit(cache=True)
def attitude_sample(vector, new, acceleration_B, angular_velocity_B, joint_positions, joint_velocities, params, layout,
                    plant):
    """The first part of a sample: copies `vector` (the state before) into `new` and writes there
    the new attitude and gyroscope-bias estimate (the Mahony filter); writes into `plant` the plant
    state [q, v] of the new attitude, the prior trunk position and velocity, the encoders' joints
    and w_WB in B (rotated to W by `legs_sample`), for the legs' kinematics."""
    nq, nv = layout[_NQ], layout[_NV]
    for i in range(vector.shape[0]):
        new[i] = vector[i]
    dt = params[_DT]
    g = params[_GRAVITY_NORM]
    # Attitude (Mahony).
    q0 = layout[_QUATERNION]
    b0 = layout[_GYRO_BIAS]
    w, x, y, z = vector[q0], vector[q0 + 1], vector[q0 + 2], vector[q0 + 3]
    omega_B = np.empty(3)
    for i in range(3):
        omega_B[i] = angular_velocity_B[i] - vector[b0 + i]
    rate = omega_B.copy()
    # The last reading less the trunk's acceleration then (R_WBᵀ a_W, a_W from the Kalman filter's velocity).
    m0, v0, f0 = layout[_MEAN], layout[_PREVIOUS_VELOCITY], layout[_PREVIOUS_READING]
    a0, a1, a2 = ((vector[m0 + 3] - vector[v0]) / dt, (vector[m0 + 4] - vector[v0 + 1]) / dt,
                  (vector[m0 + 5] - vector[v0 + 2]) / dt)
    ax = vector[f0] - ((1 - 2 * (y * y + z * z)) * a0 + 2 * (x * y + w * z) * a1 + 2 * (x * z - w * y) * a2)
    ay = vector[f0 + 1] - (2 * (x * y - w * z) * a0 + (1 - 2 * (x * x + z * z)) * a1 + 2 * (y * z + w * x) * a2)
    az = vector[f0 + 2] - (2 * (x * z + w * y) * a0 + 2 * (y * z - w * x) * a1 + (1 - 2 * (x * x + y * y)) * a2)
    ux, uy, uz = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)  # R_WBᵀ e_z
    error = ((ay * uz - az * uy) / g, (az * ux - ax * uz) / g, (ax * uy - ay * ux) / g)
    for i in range(3):
        rate[i] += params[_ATTITUDE_GAIN] * error[i]
        new[b0 + i] = vector[b0 + i] - params[_INTEGRAL_GAIN] * error[i] * dt
        new[f0 + i] = acceleration_B[i]
    angle = math.sqrt(rate[0] * rate[0] + rate[1] * rate[1] + rate[2] * rate[2]) * dt
    if angle > 0.0:
        s = math.sin(0.5 * angle) * dt / angle
        a, b, c, d = math.cos(0.5 * angle), s * rate[0], s * rate[1], s * rate[2]
        w, x, y, z = (w * a - x * b - y * c - z * d, w * b + x * a + y * d - z * c, w * c - x * d + y * a + z * b,
                      w * d + x * c - y * b + z * a)
        n = math.sqrt(w * w + x * x + y * y + z * z)
        w, x, y, z = w / n, x / n, y / n, z / n
    new[q0], new[q0 + 1], new[q0 + 2], new[q0 + 3] = w, x, y, z
    # The legs' kinematics at the new attitude and the prior trunk position and velocity.
    plant[0], plant[1], plant[2], plant[3] = w, x, y, z
    for i in range(3):
        plant[4 + i] = vector[m0 + i]
        plant[nq + 3 + i] = vector[m0 + 3 + i]
        plant[nq + i] = 0.0
    for i in range(nq - 7):
        plant[7 + i] = joint_positions[i]
    for i in range(nv - 6):
        plant[nq + 6 + i] = joint_velocities[i]
    for i in range(3):
        plant[nq + i] = omega_B[i]


@njit(cache=True)
def legs_sample(vector, new, now, acceleration_B, contact, horizon, params, layout, gravity, plant, R, feet, jacobians,
                joint_rotations, axes, child_rotations, position_indices, velocity_indices, relative,
                stance_velocities, trust, acceleration_W, rolling):
    """The second part: from the legs' kinematics at `plant` (`R` = R_WB, (4, 3) `feet`, their (4, 3, 3)
    `jacobians`, from `leg_kinematics_into`) writes into the last five arrays the Kalman filter's
    inputs: (4, 3) relative feet and stance velocities, (4,) trust, (3,) the trunk's acceleration
    in W, (4, 3) the velocity of each foot's centre as its sphere rolls on the ground; and into
    `new` the estimated plant state (w_WB in W), touchdown times, footholds and latched heights.
    `horizon` is (N, 4) stance flags; the chain arrays are `LegChains`'."""
    nq, nv = layout[_NQ], layout[_NV]
    dt = params[_DT]
    m0 = layout[_MEAN]
    legs = trust.shape[0]
    ax, ay, az = acceleration_B[0], acceleration_B[1], acceleration_B[2]
    omega_W = R @ plant[nq:nq + 3]
    p0 = layout[_PLANT]
    for i in range(3):
        plant[nq + i] = omega_W[i]
    for i in range(nq + nv):
        new[p0 + i] = plant[i]
    radius = params[_FOOT_RADIUS]
    normal = _ground_normal(vector, layout[_FOOTHOLDS], legs)
    R_link, R_frame, R_moving, R_joint = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    for leg in range(legs):
        # The calf's angular velocity in W: the trunk's plus each joint's rate about its axis.
        w_calf = omega_W.copy()
        for i in range(3):
            for k in range(3):
                R_link[i, k] = R[i, k]
        for j in range(position_indices.shape[1]):
            R_frame[:, :] = R_link @ joint_rotations[leg, j]
            axis = R_frame @ axes[leg, j]
            for i in range(3):
                w_calf[i] += axis[i] * plant[velocity_indices[leg, j]]
            _rotate_about(axes[leg, j], plant[position_indices[leg, j]], R_joint)
            R_moving[:, :] = R_frame @ R_joint
            R_link[:, :] = R_moving @ child_rotations[leg, j]
        # The sphere rolls on the ground: its centre moves at w_calf × r n.
        rolling[leg, 0] = radius * (w_calf[1] * normal[2] - w_calf[2] * normal[1])
        rolling[leg, 1] = radius * (w_calf[2] * normal[0] - w_calf[0] * normal[2])
        rolling[leg, 2] = radius * (w_calf[0] * normal[1] - w_calf[1] * normal[0])
        for i in range(3):
            relative[leg, i] = feet[leg, i] - vector[m0 + i]
        new[layout[_PREVIOUS_RELATIVE] + leg] = relative[leg, 2]
        r = relative[leg]
        for i in range(3):
            foot_rate = 0.0
            for j in range(3):
                foot_rate += jacobians[leg, i, j] * plant[velocity_indices[leg, j]]
            stance_velocities[leg, i] = rolling[leg, i] - foot_rate
        stance_velocities[leg, 0] -= omega_W[1] * r[2] - omega_W[2] * r[1]
        stance_velocities[leg, 1] -= omega_W[2] * r[0] - omega_W[0] * r[2]
        stance_velocities[leg, 2] -= omega_W[0] * r[1] - omega_W[1] * r[0]
    for i in range(3):
        acceleration_W[i] = (R[i, 0] * ax + R[i, 1] * ay + R[i, 2] * az) + gravity[i]
    # The schedule: touchdowns, trust, latched ground heights.
    ramp = params[_RAMP]
    mpc_period = params[_MPC_PERIOD]
    tick = max(0, math.floor(now / mpc_period + 1e-6))
    for leg in range(legs):
        stance = contact[leg] > 0.5
        if stance and vector[layout[_WAS_STANCE] + leg] < 0.5:
            new[layout[_TOUCHDOWN] + leg] = now
        new[layout[_WAS_STANCE] + leg] = 1.0 if stance else 0.0
        if not stance:
            trust[leg] = 0.0
            new[layout[_LATCHED] + leg] = 0.0
            continue
        until = math.inf
        for k in range(horizon.shape[0]):
            if horizon[k, leg] < 0.5:
                until = (tick + k) * mpc_period - now
                break
        since = now - new[layout[_TOUCHDOWN] + leg]
        trust[leg] = 1.0 if ramp <= 0.0 else min(1.0, max(0.0, min(since, until) / ramp))
        if new[layout[_LATCHED] + leg] < 0.5:  # touchdown: the foothold from the legs' kinematics
            # The trunk's height at the last sample as the feet down then put it (their latched
            # heights less their legs' p_WF − p_WB then), against the estimate's then.
            trunk_height, down = 0.0, 0
            for other in range(legs):
                if other != leg and vector[layout[_LATCHED] + other] > 0.5:
                    trunk_height += vector[layout[_HEIGHT] + other] - vector[layout[_PREVIOUS_RELATIVE] + other]
                    down += 1
            new[layout[_OFFSET] + leg] = trunk_height / down - vector[m0 + 2] if down > 0 else 0.0
            for i in range(2):
                new[layout[_FOOTHOLDS] + 3 * leg + i] = vector[m0 + i] + relative[leg, i]
        if new[layout[_LATCHED] + leg] < 0.5 or since < ramp:
            # Landing and settling: the foot's height follows the leg, on the trunk's height at the
            # last sample moved by the offset found at the touchdown.
            height = vector[m0 + 2] + new[layout[_OFFSET] + leg] + relative[leg, 2]
            new[layout[_HEIGHT] + leg] = height
            new[layout[_FOOTHOLDS] + 3 * leg + 2] = height
            new[layout[_LATCHED] + leg] = 1.0
        else:  # the centre of a rolling sphere rises or sinks on a slope
            new[layout[_HEIGHT] + leg] += dt * rolling[leg, 2]


@nested_kernel
def _scalar_update(x, P, i, j, value, variance, ph):
    """x, P after the measurement ``x[i] − x[j] = value`` (no j when j < 0) of noise `variance`."""
    n = x.shape[0]
    for r in range(n):
        ph[r] = P[r, i] - (P[r, j] if j >= 0 else 0.0)
    s = ph[i] - (ph[j] if j >= 0 else 0.0) + variance
    innovation = value - (x[i] - (x[j] if j >= 0 else 0.0))
    for r in range(n):
        x[r] += ph[r] / s * innovation
    for r in range(n):
        gain = ph[r] / s
        for c in range(n):
            P[r, c] -= gain * ph[c]


@njit(cache=True)
def correct_sample(new, now, relative, stance_velocities, trust, acceleration_W, rolling, height_targets, params,
                   layout):
    """The second half of a sample: the Kalman filter's prediction and correction on `new`'s mean
    and covariance (`height_targets`, (4,), where each latched stance foot's height is measured),
    then the estimated plant state's trunk position and velocity."""
    nq = layout[_NQ]
    dt = params[_DT]
    m0, c0 = layout[_MEAN], layout[_COVARIANCE]
    n = KALMAN_SIZE
    x = new[m0:m0 + n].copy()
    P = new[c0:c0 + n * n].copy().reshape(n, n)
    legs = trust.shape[0]
    for i in range(3):  # the velocity before this sample's step (the attitude filter's a_W)
        new[layout[_PREVIOUS_VELOCITY] + i] = x[3 + i]
    # Predict: x = A x + B a, P = A P Aᵀ + Q with A = [[I, dt I], [0, I]] on (p, v), the feet still.
    for i in range(3):
        x[i] += dt * x[3 + i] + 0.5 * dt * dt * acceleration_W[i]
        x[3 + i] += dt * acceleration_W[i]
    for leg in range(legs):  # a stance foot's centre moves as its sphere rolls
        if trust[leg] > 0.0:
            for i in range(3):
                x[FEET_START + 3 * leg + i] += dt * rolling[leg, i]
    for i in range(3):
        for c in range(n):
            P[i, c] += dt * P[3 + i, c]
    for i in range(3):
        for r in range(n):
            P[r, i] += dt * P[r, 3 + i]
    for i in range(3):
        P[i, i] += params[_Q_POSITION] ** 2 * dt
        P[3 + i, 3 + i] += params[_Q_VELOCITY] ** 2 * dt
    for leg in range(legs):
        scale = 1.0 + params[_SCALE] * (1.0 - trust[leg])
        foot = params[_Q_FOOT] ** 2 * scale if trust[leg] > 0.0 else SWING_FOOT_PROCESS_NOISE ** 2
        for i in range(3):
            P[FEET_START + 3 * leg + i, FEET_START + 3 * leg + i] += foot * dt
    # Correct, one scalar row at a time.
    ph = np.empty(n)
    for leg in range(legs):
        scale = 1.0 + params[_SCALE] * (1.0 - trust[leg])
        foot = FEET_START + 3 * leg
        for i in range(3):
            _scalar_update(x, P, foot + i, i, relative[leg, i], params[_R_FOOT] ** 2 * scale, ph)
        if trust[leg] > 0.0:
            for i in range(3):
                _scalar_update(x, P, 3 + i, -1, stance_velocities[leg, i], params[_R_VELOCITY] ** 2 * scale, ph)
        if new[layout[_LATCHED] + leg] > 0.5:
            _scalar_update(x, P, foot + 2, -1, height_targets[leg], params[_R_HEIGHT] ** 2 * scale, ph)
    for r in range(n):
        new[m0 + r] = x[r]
        for c in range(n):
            new[c0 + r * n + c] = 0.5 * (P[r, c] + P[c, r])
    new[layout[_LAST]] = now
    # The estimated plant state (the legs' kinematics of it: `write_outputs`).
    p0 = layout[_PLANT]
    for i in range(3):
        new[p0 + 4 + i] = x[i]
        new[p0 + nq + 3 + i] = x[3 + i]


@njit(cache=True)
def write_outputs(new, R, feet, com, com_velocity, layout):
    """Writes into `new` the body, trunk and foot states of its estimated plant state, from the legs'
    kinematics there (`leg_kinematics_into`: R_WB, the (4, 3) feet, the CoM and its velocity)."""
    nq = layout[_NQ]
    p0 = layout[_PLANT]
    roll = math.atan2(R[2, 1], R[2, 2])
    pitch = math.atan2(-R[2, 0], math.sqrt(R[0, 0] * R[0, 0] + R[1, 0] * R[1, 0]))
    yaw = math.atan2(R[1, 0], R[0, 0])
    b0, t0, f0 = layout[_BODY], layout[_TRUNK], layout[_FEET]
    for start in (b0, t0):
        new[start], new[start + 1], new[start + 2] = roll, pitch, yaw
    for i in range(3):
        new[b0 + 3 + i] = com[i]
        new[b0 + 6 + i] = new[p0 + nq + i]
        new[b0 + 9 + i] = com_velocity[i]
        new[t0 + 3 + i] = new[p0 + 4 + i]
        new[t0 + 6 + i] = new[p0 + nq + i]
        new[t0 + 9 + i] = new[p0 + nq + 3 + i]
    for leg in range(feet.shape[0]):
        for i in range(3):
            new[f0 + 3 * leg + i] = feet[leg, i]
