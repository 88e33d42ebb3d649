import numpy as np
import pytest

from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

import drake_a1.systems.body_state as body_state_module
from drake_a1.leg_kinematics import LegChains
from drake_a1.model import LEGS, model_geometry, A1Indices, add_robot, add_ground, nominal_positions
from drake_a1.robots import ROBOTS
from drake_a1.systems.body_state import BodyState


def test_mass_and_whole_body_inertia_come_from_the_plant(body):
    assert body.mass == pytest.approx(13.741, abs=0.002)
    np.testing.assert_allclose(np.diag(body.inertia), [0.152, 0.369, 0.388], rtol=0.02)


def test_joints_actuators_and_limits(a1):
    plant, model_instance = a1
    assert plant.num_actuators() == 12
    indices = A1Indices.from_plant(plant, model_instance)
    np.testing.assert_allclose(indices.effort_limits, 33.5)
    for leg in LEGS:
        thigh = plant.GetJointByName(f"{leg}_thigh_joint")
        assert thigh.position_lower_limits()[0] == pytest.approx(-1.0472)
        calf = plant.GetJointByName(f"{leg}_calf_joint")
        assert calf.position_upper_limits()[0] == pytest.approx(-0.916298)


def test_nominal_pose_puts_the_feet_on_the_ground(robot_plant):
    plant, model_instance = robot_plant
    robot = plant.GetModelInstanceName(model_instance)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, nominal_positions(plant, model_instance))
    for frame in A1Indices.from_plant(plant, model_instance).foot_frames:
        assert frame.CalcPoseInWorld(context).translation()[2] == pytest.approx(model_geometry(robot).foot_radius)
    assert 0.28 < plant.GetPositions(context)[6] < 0.33


@pytest.mark.parametrize("robot", ROBOTS)
def test_robot_collisions_are_filtered_except_with_the_ground(robot):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001, contact_model="point"), builder)
    model_instance = add_robot(plant, robot, scene_graph)
    add_ground(plant)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    q = nominal_positions(plant, model_instance)
    q[6] -= 0.01  # feet 1 cm into the ground
    plant.SetPositions(plant_context, q)
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    inspector = query.inspector()
    pairs = query.ComputePointPairPenetration()
    names = sorted({inspector.GetName(inspector.GetFrameId(p.id_A)) + "|" + inspector.GetName(inspector.GetFrameId(p.id_B))
                    for p in pairs})
    assert len(pairs) == 4, names  # the four feet, nothing between links of the robot
    assert all("foot" in n for n in names)


def test_body_state_reads_attitude_com_and_feet(a1):
    plant, model_instance = a1
    system = BodyState(plant, model_instance)
    assert [system.get_output_port(i).get_name() for i in range(3)] == ["body_state", "trunk_state", "foot_positions"]
    q = nominal_positions(plant, model_instance)
    rpy = RollPitchYaw(0.1, -0.05, 2.0)
    q[:4] = rpy.ToQuaternion().wxyz()
    q[4:7] = [1.0, -2.0, 0.3]
    v = np.zeros(plant.num_velocities())
    v[:3] = [0.2, -0.1, 0.3]  # angular velocity in W
    v[3:6] = [0.5, 0.1, 0.0]
    context = system.CreateDefaultContext()
    system.get_state_input_port().FixValue(context, np.concatenate([q, v]))
    state = system.get_body_state_output_port().Eval(context)
    trunk = system.get_trunk_state_output_port().Eval(context)
    np.testing.assert_allclose(state[:3], rpy.vector(), atol=1e-12)
    np.testing.assert_allclose(trunk[3:6], q[4:7])
    np.testing.assert_allclose(trunk[6:9], v[:3])
    np.testing.assert_allclose(trunk[9:12], v[3:6])
    plant_context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(plant_context, np.concatenate([q, v]))
    np.testing.assert_allclose(state[3:6], plant.CalcCenterOfMassPositionInWorld(plant_context))
    np.testing.assert_allclose(state[9:12], plant.CalcCenterOfMassTranslationalVelocityInWorld(plant_context))
    feet = system.get_foot_positions_output_port().Eval(context).reshape(4, 3)
    X_WB = RigidTransform(rpy, q[4:7])
    # FR's foot at the nominal angles sits below its hip: (0.1805, -0.047 - 0.0838, -(trunk height)).
    p_B = X_WB.inverse().multiply(feet[0])
    np.testing.assert_allclose(p_B[:2], [0.1805, -0.1308], atol=1e-9)


def test_body_state_computes_once_per_state_and_follows_a_new_one(a1, monkeypatch):
    plant, model_instance = a1
    system = BodyState(plant, model_instance)
    calls = []
    computed = body_state_module.body_states

    def counted(*args):
        calls.append(1)
        return computed(*args)

    monkeypatch.setattr(body_state_module, "body_states", counted)
    context = system.CreateDefaultContext()
    chains = LegChains.from_plant(plant, model_instance).arrays()
    rng = np.random.default_rng(3)
    for k in range(2):
        q = nominal_positions(plant, model_instance)
        q[:4] = RollPitchYaw(*rng.uniform(-0.3, 0.3, 3)).ToQuaternion().wxyz()
        q[4:7] = rng.uniform(-1, 1, 3)
        x = np.concatenate([q, rng.normal(size=plant.num_velocities())])
        system.get_state_input_port().FixValue(context, x)
        outputs = [system.get_output_port(i).Eval(context) for i in range(3)]
        outputs += [system.get_output_port(i).Eval(context) for i in range(3)]
        assert len(calls) == k + 1  # one evaluation for the three outputs, twice each
        for i, expected in enumerate(computed(x, *chains)):
            np.testing.assert_array_equal(outputs[i], expected)  # the new state's, exactly
            np.testing.assert_array_equal(outputs[3 + i], expected)


def test_a_payload_is_carried_by_the_plant_and_unknown_to_the_mpc():
    # 4 kg welded 5 cm ahead of the trunk origin: the plant weighs it (standing, the feet push up
    # the total weight), the MPC's model does not (its mass is the robot's), so the uncompensated
    # stand sags below the commanded height.
    from drake_a1.diagrams.quadruped import build_quadruped_diagram
    from drake_a1.diagrams.simulation import run_scenario
    from drake_a1.config import Scenario

    def stand(mass):
        scenario = Scenario(duration=3.0)
        scenario.gait.kind = "stand"
        scenario.payload.mass, scenario.payload.position = mass, [0.05, 0.0, 0.0]
        return scenario

    _, handles = build_quadruped_diagram(stand(4.0))
    robot = handles.station.body.mass
    assert handles.plant.CalcTotalMass(handles.plant.CreateDefaultContext()) == pytest.approx(robot + 4.0)
    assert handles.plant.num_velocities() == 18  # welded: no new degrees of freedom
    results = {mass: run_scenario(stand(mass), progress_interval=0) for mass in (0.0, 4.0)}
    for mass, result in results.items():
        late = result.times > 2.0
        assert not result.summary.fell
        assert np.mean(result.forces[2::3][:, late].sum(axis=0)) == pytest.approx((robot + mass) * 9.81, rel=0.01)
    height = {mass: np.mean(r.body_state[5, r.times > 2.0]) for mass, r in results.items()}
    assert height[0.0] - height[4.0] > 0.01  # measured 2.3 cm
