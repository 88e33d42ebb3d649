import pytest
import numpy as np
from pydrake.math import RollPitchYaw, RigidTransform

from drake_a1.metrics import FALL_DROP, FALL_HEIGHT, fall_time, heading_velocity, lowest_trunk_corner, summarize
from drake_a1.model import model_geometry


def test_lowest_trunk_corner_is_the_lowest_box_corner_in_the_world():
    rng = np.random.default_rng(3)
    trunk = np.zeros((12, 40))
    trunk[:3] = rng.uniform(-np.pi, np.pi, (3, 40))
    trunk[3:6] = rng.uniform(-1.0, 1.0, (3, 40))
    corners = [np.array([sx, sy, sz]) * model_geometry().trunk_half_extents for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    expected = [min((RigidTransform(RollPitchYaw(s[:3]), s[3:6]) @ c)[2] for c in corners) for s in trunk.T]
    np.testing.assert_allclose(lowest_trunk_corner(trunk), expected, rtol=0, atol=1e-12)


def test_fall_time_is_the_first_fallen_sample():
    times = np.arange(5) * 0.1
    trunk = np.zeros((12, 5))
    trunk[5] = [0.3, 0.3, 0.3, 0.1, 0.3]  # a level trunk 10 cm up: too low
    assert fall_time(times, trunk) == times[3]
    trunk[5, 3] = 0.3
    assert fall_time(times, trunk) is None
    trunk[1, 1] = np.radians(70.0)  # pitched past the tilt limit
    assert fall_time(times, trunk) == times[1]


def test_the_fall_height_is_below_the_commanded_height():
    times = np.arange(3) * 0.1
    trunk = np.zeros((12, 3))
    trunk[5] = 0.13  # a level trunk standing low: the box clears the ground
    assert lowest_trunk_corner(trunk).min() > 0.0
    assert fall_time(times, trunk, commanded_height=0.14) is None  # commanded that low: standing
    assert fall_time(times, trunk, commanded_height=0.28) == 0.0  # commanded 0.28 m: collapsed
    assert fall_time(times, trunk) == 0.0  # no command: the absolute FALL_HEIGHT
    assert 0.28 - FALL_DROP == pytest.approx(FALL_HEIGHT)  # the same test at the default height


def test_the_heading_frame_follows_the_measured_yaw():
    # A trunk walking a circle at 0.3 m/s, 0.4 rad/s: in W its velocity turns, in its heading frame
    # it is the command, whatever the yaw's wrapping (it passes ±π twice).
    times = np.arange(0.0, 20.0, 0.002)
    yaw = 0.4 * times
    trunk = np.zeros((12, len(times)))
    trunk[2] = np.angle(np.exp(1j * yaw))  # wrapped to (−π, π], as RollPitchYaw gives it
    trunk[5], trunk[8] = 0.28, 0.4
    trunk[9], trunk[10] = 0.3 * np.cos(yaw), 0.3 * np.sin(yaw)
    np.testing.assert_allclose(heading_velocity(trunk), [np.full(len(times), 0.3), np.zeros(len(times))], atol=1e-12)
    command = np.stack([np.full(len(times), 0.3), np.zeros(len(times)), np.full(len(times), 0.4)])
    summary = summarize(times, command, trunk, trunk, [(0.0, 20.0)], 1.0, np.zeros(0), commanded_height=0.28)
    assert summary.mse_planar_x1000 == pytest.approx(0.0, abs=1e-20)
    assert summary.mse_yaw_rate_x1000 == pytest.approx(0.0, abs=1e-20)
    # Compared in W, the same walk is 2 × 1000 × 0.3² off on average.
    world = 1000 * np.mean((0.3 - trunk[9]) ** 2 + trunk[10] ** 2)
    assert world > 100.0


def test_the_planar_error_is_the_mean_of_both_squared_velocity_errors():

    times = np.arange(0.0, 3.0, 0.002)
    command = np.zeros((3, len(times)))
    command[0] = 0.3
    trunk = np.zeros((12, len(times)))
    trunk[5] = 0.3  # standing height, no fall
    trunk[9] = 0.3 + 0.02 * np.sin(times)
    trunk[10] = 0.05 * np.cos(3 * times)
    summary = summarize(times, command, trunk, trunk, [(0.0, 3.0)], 1.0, np.zeros(0))
    late = times >= 1.0 - 1e-9
    expected = 1000 * np.mean((command[0, late] - trunk[9, late]) ** 2 + (command[1, late] - trunk[10, late]) ** 2)
    assert summary.mse_planar_x1000 == pytest.approx(expected, rel=1e-12)
    assert summary.mse_planar_x1000 > summary.mse_vx_x1000 > 0.0
    # The roll rate against 0 and the CoM height against the commanded one, over the same samples.
    trunk[6] = 0.1 * np.sin(5 * times)
    body = trunk.copy()
    body[5] = 0.28 + 0.01 * np.cos(times)
    summary = summarize(times, command, trunk, body, [(0.0, 3.0)], 1.0, np.zeros(0), commanded_height=0.28)
    assert summary.mse_roll_rate_x1000 == pytest.approx(1000 * np.mean(trunk[6, late] ** 2), rel=1e-12)
    assert summary.mse_height_x1000 == pytest.approx(1000 * np.mean((0.01 * np.cos(times[late])) ** 2), rel=1e-12)
    assert np.isnan(summarize(times, command, trunk, body, [(0.0, 3.0)], 1.0, np.zeros(0)).mse_height_x1000)
