"""The robot models: loading, names and indices, the nominal pose, whole-body inertia.

The model files `drake_a1/models/{a1,go1,go2}.urdf` are written from the published Unitree
descriptions with primitive geometry; each resolves as ``package://drake_a1/models/<robot>.urdf``
(`drake_a1.robots.model_url`). Every file has the same link, joint and actuator names; the model
instance a file adds is named after its robot, which is how the functions below that take a plant
know which robot's pose and geometry apply (`robot_of`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
from pydrake.geometry import Box, CollisionFilterDeclaration, GeometrySet, ProximityProperties
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import PackageMap, Parser
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, ModelInstanceIndex, SpatialInertia
from pydrake.systems.framework import Context

from drake_a1.robots import DEFAULT_ROBOT, PROFILES, ROBOTS, check_robot, model_url

LEGS = ("FR", "FL", "RR", "RL")
LEG_JOINTS = ("hip", "thigh", "calf")
PACKAGE_DIR = Path(__file__).resolve().parent
TRUNK_BODY = "trunk"
# The ground box, m.
GROUND_SIZE = 200.0
GROUND_THICKNESS = 1.0


@dataclass(frozen=True)
class ModelGeometry:
    """The collision geometry the controllers and metrics need, as the model file has it."""

    foot_radius: float  # the feet's collision spheres, m
    trunk_half_extents: np.ndarray  # (3,) half sizes of the trunk's collision box, m (a trunk touching the ground)


@functools.cache
def model_geometry(robot: str = DEFAULT_ROBOT) -> ModelGeometry:
    """The robot's foot radius and trunk box, read from its model file, so that they are defined once."""
    check_robot(robot)
    filename = f"{robot}.urdf"
    root = ElementTree.parse(PACKAGE_DIR / "models" / filename).getroot()

    def collision(link: str, shape: str) -> ElementTree.Element:
        found = root.find(f"./link[@name='{link}']/collision/geometry/{shape}")
        if found is None:
            raise ValueError(f"{filename}: link {link} has no collision {shape}")
        return found

    radii = {float(collision(f"{leg}_foot", "sphere").get("radius")) for leg in LEGS}
    if len(radii) != 1:
        raise ValueError(f"{filename}: the feet's collision spheres differ ({sorted(radii)} m)")
    box = np.array([float(v) for v in collision(TRUNK_BODY, "box").get("size").split()])
    return ModelGeometry(foot_radius=radii.pop(), trunk_half_extents=box / 2)


def add_package(package_map: PackageMap) -> None:
    """Registers the `drake_a1` package (its `package.xml` is beside this module)."""
    if not package_map.Contains("drake_a1"):
        package_map.AddPackageXml(str(PACKAGE_DIR / "package.xml"))


def add_robot(plant: MultibodyPlant, robot: str = DEFAULT_ROBOT,
              scene_graph: SceneGraph | None = None) -> ModelInstanceIndex:
    """Adds `robot` (`drake_a1.robots.ROBOTS`) to an unfinalized plant and returns its model
    instance (named after the robot).

    With `scene_graph`, every collision between two geometries of the robot is filtered out: Drake
    filters only bodies joined by a joint, and the link geometries overlap elsewhere.
    """
    parser = Parser(plant)
    add_package(parser.package_map())
    (model_instance,) = parser.AddModels(url=model_url(robot))
    if scene_graph is not None:
        geometries = GeometrySet()
        for body_index in plant.GetBodyIndices(model_instance):
            geometries.Add(plant.GetCollisionGeometriesForBody(plant.get_body(body_index)))
        scene_graph.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(geometries))
    return model_instance


def robot_of(plant: MultibodyPlant, model_instance: ModelInstanceIndex) -> str:
    """The robot whose model instance this is (its name: `add_robot` names it after the robot)."""
    name = plant.GetModelInstanceName(model_instance)
    if name not in ROBOTS:
        raise ValueError(f"model instance {name!r} is none of the robots ({', '.join(ROBOTS)})")
    return name


# The payload's shape: a cube of this side, m (its inertia is a solid cube's; it draws, and does
# not collide).
PAYLOAD_SIDE = 0.08


def add_payload(plant: MultibodyPlant, robot: ModelInstanceIndex, mass: float, p_BP: np.ndarray) -> ModelInstanceIndex:
    """Welds a payload of `mass` kg centred at `p_BP` (trunk frame, m) to the robot's trunk, in a model
    instance of its own ("payload"), and returns that instance. Being outside the robot's instance,
    it is in none of the robot's figures (`whole_body_parameters`, `BodyState`'s CoM): the MPC does
    not know it, but the plant carries it."""
    instance = plant.AddModelInstance("payload")
    body = plant.AddRigidBody("payload", instance,
                              SpatialInertia.SolidBoxWithMass(mass, PAYLOAD_SIDE, PAYLOAD_SIDE, PAYLOAD_SIDE))
    plant.WeldFrames(plant.GetBodyByName(TRUNK_BODY, robot).body_frame(), body.body_frame(),
                     RigidTransform(np.asarray(p_BP, dtype=float)))
    if plant.geometry_source_is_registered():
        plant.RegisterVisualGeometry(body, RigidTransform(), Box(PAYLOAD_SIDE, PAYLOAD_SIDE, PAYLOAD_SIDE),
                                     "payload", np.array([0.9, 0.6, 0.1, 1.0]))
    return instance


def add_ground(plant: MultibodyPlant, friction: float = 0.8) -> None:
    """Adds flat ground with its top face at z = 0 and the given Coulomb friction.

    A large box rather than a HalfSpace: Meshcat draws boxes, not half-spaces, and a box draws no
    warnings from the deformable-contact pipeline. 200 m × 200 m is far larger than any run.
    """
    properties = ProximityProperties()
    properties.AddProperty("material", "coulomb_friction", CoulombFriction(friction, friction))
    X_WG = RigidTransform([0.0, 0.0, -0.5 * GROUND_THICKNESS])
    ground = Box(GROUND_SIZE, GROUND_SIZE, GROUND_THICKNESS)
    plant.RegisterCollisionGeometry(plant.world_body(), X_WG, ground, "ground", properties)
    plant.RegisterVisualGeometry(plant.world_body(), X_WG, ground, "ground_visual",
                                 np.array([0.55, 0.6, 0.55, 1.0]))


@dataclass(frozen=True)
class A1Indices:
    """Where each quantity of the robot (any of them: they share the names) sits in the plant's vectors, taken from names."""

    trunk_body_index: object
    foot_frames: tuple  # one Frame per leg, in LEGS order
    # [leg][joint] → index into q (positions), v (velocities) and u (actuation).
    position_indices: np.ndarray  # (4, 3) int
    velocity_indices: np.ndarray  # (4, 3) int
    actuation_indices: np.ndarray  # (4, 3) int
    effort_limits: np.ndarray  # (4, 3) N·m

    @staticmethod
    def from_plant(plant: MultibodyPlant, model_instance: ModelInstanceIndex) -> "A1Indices":
        q_idx = np.zeros((len(LEGS), len(LEG_JOINTS)), dtype=int)
        v_idx = np.zeros_like(q_idx)
        u_idx = np.zeros_like(q_idx)
        limits = np.zeros(q_idx.shape)
        for i, leg in enumerate(LEGS):
            for j, name in enumerate(LEG_JOINTS):
                joint = plant.GetJointByName(f"{leg}_{name}_joint", model_instance)
                actuator = plant.GetJointActuatorByName(f"{leg}_{name}_motor", model_instance)
                q_idx[i, j] = joint.position_start()
                v_idx[i, j] = joint.velocity_start()
                u_idx[i, j] = actuator.input_start()
                limits[i, j] = actuator.effort_limit()
        feet = tuple(plant.GetFrameByName(f"{leg}_foot", model_instance) for leg in LEGS)
        trunk = plant.GetBodyByName(TRUNK_BODY, model_instance)
        return A1Indices(trunk.index(), feet, q_idx, v_idx, u_idx, limits)


def nominal_positions(plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                      context: Context | None = None) -> np.ndarray:
    """The plant's positions at the nominal standing pose, feet resting on the ground (z = 0).

    The trunk is level, at the origin in x and y, at the height that puts the lowest foot sphere on
    the ground; the joint angles are the robot's profile's (`drake_a1.robots.PROFILES`).
    """
    robot = robot_of(plant, model_instance)
    context = context if context is not None else plant.CreateDefaultContext()
    indices = A1Indices.from_plant(plant, model_instance)
    q = plant.GetPositions(context).copy()
    q[:7] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    for j, name in enumerate(LEG_JOINTS):
        q[indices.position_indices[:, j]] = PROFILES[robot].nominal_joint_angles[name]
    plant.SetPositions(context, q)
    foot_z = [frame.CalcPoseInWorld(context).translation()[2] for frame in indices.foot_frames]
    q[6] = model_geometry(robot).foot_radius - min(foot_z)
    return q


@dataclass(frozen=True)
class RigidBodyParameters:
    """Whole-robot mass and rotational inertia about the CoM in the trunk frame, at a pose."""

    mass: float  # kg
    inertia: np.ndarray  # (3, 3) kg·m², about the whole-robot CoM, expressed in the trunk frame
    p_TrunkCom_Trunk: np.ndarray  # (3,) m, whole-robot CoM seen from the trunk origin


def whole_body_parameters(plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                          positions: np.ndarray | None = None) -> RigidBodyParameters:
    """Computes mass and inertia of the whole robot from the plant (default: at the nominal pose)."""
    context = plant.CreateDefaultContext()
    q = nominal_positions(plant, model_instance) if positions is None else positions
    plant.SetPositions(context, q)
    trunk_frame = plant.GetBodyByName(TRUNK_BODY, model_instance).body_frame()
    spatial_inertia = plant.CalcSpatialInertia(context, trunk_frame, plant.GetBodyIndices(model_instance))
    p_com = spatial_inertia.get_com()
    about_com = spatial_inertia.Shift(p_com)
    inertia = about_com.CalcRotationalInertia().CopyToFullMatrix3()
    return RigidBodyParameters(spatial_inertia.get_mass(), inertia, np.asarray(p_com))


def nominal_foot_positions_in_trunk(plant: MultibodyPlant, model_instance: ModelInstanceIndex) -> np.ndarray:
    """(4, 3) foot-centre positions in the trunk frame at the nominal pose (the footholds' anchors)."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, nominal_positions(plant, model_instance))
    trunk_frame = plant.GetBodyByName(TRUNK_BODY, model_instance).body_frame()
    indices = A1Indices.from_plant(plant, model_instance)
    return np.array([frame.CalcPose(context, trunk_frame).translation() for frame in indices.foot_frames])


def standing_torques(plant: MultibodyPlant, model_instance: ModelInstanceIndex) -> np.ndarray:
    """Actuation (plant actuator order, N·m) that holds the nominal pose standing: each foot
    pushing down with a quarter of the whole robot's weight, each leg's own weight cancelled."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, nominal_positions(plant, model_instance))
    indices = A1Indices.from_plant(plant, model_instance)
    gravity = plant.CalcGravityGeneralizedForces(context)
    weight = whole_body_parameters(plant, model_instance).mass * 9.81 / len(LEGS)
    tau = np.zeros(plant.num_actuators())
    for leg, frame in enumerate(indices.foot_frames):
        J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, frame, np.zeros(3),
                                                    plant.world_frame(), plant.world_frame())
        rows = indices.velocity_indices[leg]
        tau[indices.actuation_indices[leg]] = -J[:, rows].T @ [0.0, 0.0, weight] - gravity[rows]
    return tau
