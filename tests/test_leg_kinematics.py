"""The closed-form leg kinematics against the plant's own answers, on every robot."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, SpatialInertia, UnitInertia

from drake_a1.leg_kinematics import LegChains, body_states, leg_kinematics
from drake_a1.model import A1Indices, add_robot, nominal_positions


def random_states(plant, model_instance, count, seed=3):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = nominal_positions(plant, model_instance)
        q[:4] = rng.normal(size=4)
        q[:4] /= np.linalg.norm(q[:4])
        q[4:7] = rng.normal(size=3)
        q[7:] += rng.normal(scale=0.8, size=plant.num_positions() - 7)
        yield np.concatenate([q, rng.normal(size=plant.num_velocities())])


def test_feet_jacobians_gravity_and_com_equal_the_plants(robot_plant):
    plant, model_instance = robot_plant
    chains = LegChains.from_plant(plant, model_instance).arrays()
    indices = A1Indices.from_plant(plant, model_instance)
    context = plant.CreateDefaultContext()
    world = plant.world_frame()
    for state in random_states(plant, model_instance, 20):
        plant.SetPositionsAndVelocities(context, state)
        R_WB, feet, jacobians, gravity, com, com_velocity = leg_kinematics(state, *chains)
        tau_g = plant.CalcGravityGeneralizedForces(context)
        for leg, frame in enumerate(indices.foot_frames):
            J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, frame, np.zeros(3),
                                                        world, world)
            np.testing.assert_allclose(feet[leg], frame.CalcPoseInWorld(context).translation(), rtol=0, atol=1e-12)
            np.testing.assert_allclose(jacobians[leg], J[:, indices.velocity_indices[leg]], rtol=0, atol=1e-12)
            np.testing.assert_allclose(gravity[leg], tau_g[indices.velocity_indices[leg]], rtol=0, atol=1e-12)
        np.testing.assert_allclose(R_WB, plant.GetFreeBodyPose(context, plant.GetBodyByName("trunk")).rotation().matrix(),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(com, plant.CalcCenterOfMassPositionInWorld(context, [model_instance]),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            com_velocity, plant.CalcCenterOfMassTranslationalVelocityInWorld(context, [model_instance]),
            rtol=0, atol=1e-12)
        assert np.max(np.abs(gravity)) > 0.1  # the legs weigh something: the check is not on zeros


def test_a_body_on_no_chain_is_refused():
    plant = MultibodyPlant(0.001)
    model_instance = add_robot(plant)
    # A payload on its own free joint: its mass would be missing from the CoM.
    plant.AddRigidBody("payload", model_instance,
                       SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidSphere(0.05)))
    plant.Finalize()
    with pytest.raises(ValueError, match="payload"):
        LegChains.from_plant(plant, model_instance)


def test_a_payload_welded_to_the_trunk_counts_in_the_com():
    plant = MultibodyPlant(0.001)
    model_instance = add_robot(plant)
    payload = plant.AddRigidBody("payload", model_instance,
                                 SpatialInertia(2.0, np.zeros(3), UnitInertia.SolidSphere(0.05)))
    plant.WeldFrames(plant.GetFrameByName("trunk", model_instance), payload.body_frame(),
                     RigidTransform([0.05, -0.02, 0.08]))
    plant.Finalize()
    chains = LegChains.from_plant(plant, model_instance)
    context = plant.CreateDefaultContext()
    for state in random_states(plant, model_instance, 3):
        plant.SetPositionsAndVelocities(context, state)
        _, _, _, _, com, com_velocity = leg_kinematics(state, *chains.arrays())
        np.testing.assert_allclose(com, plant.CalcCenterOfMassPositionInWorld(context, [model_instance]),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            com_velocity, plant.CalcCenterOfMassTranslationalVelocityInWorld(context, [model_instance]),
            rtol=0, atol=1e-12)


def test_body_states_equal_the_plants(robot_plant):
    plant, model_instance = robot_plant
    chains = LegChains.from_plant(plant, model_instance).arrays()
    indices = A1Indices.from_plant(plant, model_instance)
    context = plant.CreateDefaultContext()
    trunk = plant.GetBodyByName("trunk", model_instance)
    for state in random_states(plant, model_instance, 20, seed=5):
        plant.SetPositionsAndVelocities(context, state)
        body, trunk_state, feet = body_states(state, *chains)
        X_WB = trunk.EvalPoseInWorld(context)
        V_WB = trunk.EvalSpatialVelocityInWorld(context)
        rpy = RollPitchYaw(X_WB.rotation()).vector()
        np.testing.assert_allclose(trunk_state, np.concatenate([rpy, X_WB.translation(), V_WB.rotational(),
                                                                V_WB.translational()]), rtol=0, atol=1e-12)
        np.testing.assert_allclose(body[:3], rpy, rtol=0, atol=1e-12)
        np.testing.assert_allclose(body[6:9], V_WB.rotational(), rtol=0, atol=1e-12)
        np.testing.assert_allclose(body[3:6], plant.CalcCenterOfMassPositionInWorld(context, [model_instance]),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(body[9:], plant.CalcCenterOfMassTranslationalVelocityInWorld(context, [model_instance]),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(feet, np.ravel([f.CalcPoseInWorld(context).translation() for f in indices.foot_frames]),
                                   rtol=0, atol=1e-12)
