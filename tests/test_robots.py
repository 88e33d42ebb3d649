"""The Go1 and the Go2 beside the A1: their plants carry the published parameters, a scenario that
names a robot gets its profile, and each robot stands and trots."""

import numpy as np
import pytest
from pydrake.common.yaml import yaml_dump_typed
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

from drake_a1.config import Scenario, load_scenario, robot_scenario
from drake_a1.metrics import METRIC_START
from drake_a1.model import LEGS, A1Indices, add_robot, model_geometry, robot_of
from drake_a1.robots import PROFILE_FIELDS, PROFILES, ROBOTS
from drake_a1.validation import validate_scenario

# The published left-front leg and trunk (go1_description / go2_description of unitree_ros, as the
# example-robot-data wheel ships them): mass kg, CoM m, inertia about the CoM (ixx iyy izz ixy ixz iyz)
# kg·mm².
ROTOR = (0.089, (0.0, 0.0, 0.0))  # every motor's rotor; the hip's about x, the others' about y
ROTOR_X = (111.842, 59.647, 59.647, 0, 0, 0)
ROTOR_Y = (59.647, 111.842, 59.647, 0, 0, 0)
PUBLISHED = {
    "go1": dict(
        trunk=(5.204, (0.0223, 0.002, -0.0005),
               (16812.8557, 63009.565, 71654.7275, -229.6769, -294.5293, -41.8731)),
        hip=(0.591, (-0.005657, -0.008752, -0.000102),
             (334.008405, 619.101213, 400.57614, -10.826066, 1.290732, 1.643194)),
        thigh=(0.92, (-0.003342, -0.018054, -0.033451),
               (4431.760472, 4485.671726, 740.309489, 57.496807, -218.457134, 572.001265)),
        calf=(0.135862, (0.006197, 0.001408, -0.116695),
              (1088.793059, 1100.428748, 24.787446, -0.255679, 7.117814, 2.077264)),
        foot=0.06, foot_radius=0.02, hip_xy=(0.1881, 0.04675), thigh_y=0.08, thigh_length=0.213, calf_length=0.213,
        effort=(23.7, 23.7, 35.55), velocity=(30.1, 30.1, 20.06),
        ranges=((-0.863, 0.863), (-0.686, 4.501), (-2.818, -0.888)), rear_thigh_range=(-0.686, 4.501),
        rotors=dict(hip=(0.11215, 0.04675, 0.0), thigh=(0.0, -0.00015, 0.0), calf=(0.0, -0.03235, 0.0))),
    "go2": dict(
        trunk=(6.921, (0.021112, 0.0, -0.005366), (24480, 98077, 107000, 121.66, 1484.9, -31.2)),
        hip=(0.678, (-0.0054, 0.00194, -0.000105), (480, 884, 596, -3.01, 1.11, -1.42)),
        thigh=(1.152, (-0.00374, -0.0223, -0.0327), (5840, 5800, 1030, 87.2, -289, 808)),
        calf=(0.154, (0.00548, -0.000975, -0.115), (1080, 1100, 32.9, 0.34, 17.2, 8.28)),
        foot=0.04, foot_radius=0.022, hip_xy=(0.1934, 0.0465), thigh_y=0.0955, thigh_length=0.213, calf_length=0.213,
        effort=(23.7, 23.7, 45.43), velocity=(30.1, 30.1, 15.70),
        ranges=((-1.0472, 1.0472), (-1.5708, 3.4907), (-2.7227, -0.83776)), rear_thigh_range=(-0.5236, 4.5379),
        rotors=dict(hip=(0.11215, 0.04675, 0.0), thigh=(0.0, -0.00015, 0.0), calf=(0.0, -0.03235, 0.0))),
}


def spatial(mass, com, moments, rotor_offset=None) -> SpatialInertia:
    """A published body's spatial inertia about its link origin (a rotor's: at `rotor_offset`)."""
    ixx, iyy, izz, ixy, ixz, iyz = np.multiply(moments, 1e-6)  # kg·mm² → kg·m²
    about_com = RotationalInertia(ixx, iyy, izz, ixy, ixz, iyz)
    p = np.asarray(com if rotor_offset is None else rotor_offset, dtype=float)
    return SpatialInertia.MakeFromCentralInertia(mass, p, about_com)


def plant_of(robot):
    plant = MultibodyPlant(0.001)
    model_instance = add_robot(plant, robot)
    plant.Finalize()
    return plant, model_instance


def assert_same_inertia(actual: SpatialInertia, expected: SpatialInertia):
    assert actual.get_mass() == pytest.approx(expected.get_mass(), rel=1e-9)
    np.testing.assert_allclose(actual.get_com(), expected.get_com(), rtol=0, atol=1e-8)
    np.testing.assert_allclose(actual.CopyToFullMatrix6(), expected.CopyToFullMatrix6(), rtol=0, atol=1e-8)


@pytest.mark.parametrize("robot", ["go1", "go2"])
def test_the_plant_carries_the_published_links_with_each_rotor_merged_into_its_link(robot):
    published = PUBLISHED[robot]
    plant, model_instance = plant_of(robot)
    assert plant.num_bodies() == plant_of("a1")[0].num_bodies()  # the rotors add no body
    rotor = published["rotors"]
    expected = {"trunk": spatial(*published["trunk"]),
                "FL_hip": spatial(*published["hip"]), "FL_thigh": spatial(*published["thigh"]),
                "FL_calf": spatial(*published["calf"])}
    # Each rotor welded where the description puts it: the hip's on the trunk (one per leg, mirrored
    # in x and y), the thigh's on the hip, the knee's on the thigh.
    for sx in (1, -1):
        for sy in (1, -1):
            offset = np.multiply(rotor["hip"], (sx, sy, 1))
            expected["trunk"] += spatial(ROTOR[0], None, ROTOR_X, offset)
    expected["FL_hip"] += spatial(ROTOR[0], None, ROTOR_Y, rotor["thigh"])
    expected["FL_thigh"] += spatial(ROTOR[0], None, ROTOR_Y, rotor["calf"])
    for name, inertia in expected.items():
        body = plant.GetBodyByName(name, model_instance)
        assert_same_inertia(body.default_spatial_inertia(), inertia)
    assert plant.GetBodyByName("FL_foot", model_instance).default_mass() == pytest.approx(published["foot"])
    legs = sum(published[link][0] for link in ("hip", "thigh", "calf")) + published["foot"]
    total = published["trunk"][0] + 4 * legs + 12 * ROTOR[0]
    assert plant.CalcTotalMass(plant.CreateDefaultContext(), [model_instance]) == pytest.approx(total, rel=1e-9)


@pytest.mark.parametrize("robot", ["go1", "go2"])
def test_the_plant_carries_the_published_placements_limits_and_foot(robot):
    published = PUBLISHED[robot]
    plant, model_instance = plant_of(robot)
    indices = A1Indices.from_plant(plant, model_instance)
    np.testing.assert_array_equal(indices.effort_limits, np.tile(published["effort"], (4, 1)))
    signs = {"FR": (1, -1), "FL": (1, 1), "RR": (-1, -1), "RL": (-1, 1)}
    for leg in LEGS:
        sx, sy = signs[leg]
        joints = [plant.GetJointByName(f"{leg}_{name}_joint", model_instance) for name in ("hip", "thigh", "calf")]
        ranges = list(published["ranges"])
        if sx < 0:
            ranges[1] = published["rear_thigh_range"]
        for joint, (lower, upper), velocity in zip(joints, ranges, published["velocity"]):
            assert (joint.position_lower_limits()[0], joint.position_upper_limits()[0]) == (lower, upper)
            assert joint.velocity_upper_limits()[0] == velocity
        placements = [joint.frame_on_parent().GetFixedPoseInBodyFrame().translation() for joint in joints]
        np.testing.assert_allclose(placements[0], [sx * published["hip_xy"][0], sy * published["hip_xy"][1], 0])
        np.testing.assert_allclose(placements[1], [0, sy * published["thigh_y"], 0])
        np.testing.assert_allclose(placements[2], [0, 0, -published["thigh_length"]])
        foot, calf = (plant.GetFrameByName(f"{leg}_{name}", model_instance) for name in ("foot", "calf"))
        np.testing.assert_allclose(foot.CalcPose(plant.CreateDefaultContext(), calf).translation(),
                                   [0, 0, -published["calf_length"]])
    assert model_geometry(robot).foot_radius == published["foot_radius"]
    assert robot_of(plant, model_instance) == robot


def test_a_scenario_that_names_a_robot_gets_its_profile_where_it_sets_nothing(tmp_path):
    go1 = PROFILES["go1"].scenario_fields
    assert set(go1) == set(PROFILE_FIELDS)
    assert load_scenario(scenario_text="{robot: go1}").mpc.body_height == go1["mpc.body_height"]
    assert load_scenario(scenario_text="{robot: go1, mpc: {body_height: 0.27}}").mpc.body_height == 0.27
    # A field the file sets wins over the profile of a robot the text names after it.
    path = tmp_path / "scenario.yaml"
    path.write_text("mpc: {body_height: 0.26}\n")
    assert load_scenario(path, "{robot: go2}").mpc.body_height == 0.26
    assert load_scenario(path, "{robot: go2}").robot == "go2"
    # Back to the A1: its profile is the Scenario's defaults.
    back = load_scenario(scenario_text="{robot: a1}", defaults=robot_scenario("go1"))
    assert yaml_dump_typed(back) == yaml_dump_typed(Scenario())
    assert yaml_dump_typed(robot_scenario("a1")) == yaml_dump_typed(Scenario())
    assert robot_scenario("go2").mpc.body_height == PROFILES["go2"].scenario_fields["mpc.body_height"]


def test_an_unknown_robot_is_one_line_naming_the_robots():
    with pytest.raises(ValueError, match=r"^robot = 'go3': must be one of a1, go1, go2$"):
        validate_scenario(load_scenario(scenario_text="{robot: go3}"))


@pytest.mark.slow
@pytest.mark.parametrize("robot", [robot for robot in ROBOTS if robot != "a1"])
def test_each_robot_stands_and_trots(robot):
    """The A1's bars (tests/test_closed_loop.py): stand within 1 cm of the commanded height, 2 cm
    of drift and 2° of tilt; trot at 0.3 then 0.7 m/s with 1000 × MSE vx ≤ 2 and the mean height
    within 4 mm. The robots are of one size, so the A1's bars hold for each."""
    from drake_a1.diagrams.simulation import run_scenario

    stand = run_scenario(load_scenario(scenario_text=f"{{robot: {robot}, duration: 8, gait: {{kind: stand}}}}"),
                         progress_interval=0)
    settled = stand.times >= METRIC_START
    assert np.max(np.abs(stand.body_state[5, settled] - stand.scenario.mpc.body_height)) < 0.01
    assert stand.summary.horizontal_drift < 0.02
    assert np.degrees(np.max(np.abs(stand.trunk_state[:2]))) < 2.0
    assert not stand.summary.fell
    trot = run_scenario(load_scenario(scenario_text=(
        f"{{robot: {robot}, duration: 10, command: {{segments: [{{duration: 5, vx: 0.3}}, {{duration: 5, vx: 0.7}}]}}}}")),
        progress_interval=0)
    summary = trot.summary
    print(f"\n[{robot}]\n{stand.summary.format()}\n{summary.format()}")
    assert not summary.fell and summary.mpc_failures == 0
    assert summary.mse_vx_x1000 <= 2.0
    assert summary.mean_com_height == pytest.approx(trot.scenario.mpc.body_height, abs=0.004)
    assert trot.trunk_state[3, -1] > 0.3 * 5 + 0.7 * 5 - 1.0  # it went, less the ramps
