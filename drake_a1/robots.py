"""The robots the package simulates, and what each one's Scenario defaults to.

Each robot has a model file `drake_a1/models/<name>.urdf` (the same link, joint and actuator names
in every file, so that `A1Indices` and `LegChains` read any of them), a nominal standing pose, and a
`RobotProfile`: the values of the Scenario fields that depend on the robot's legs. A scenario that
sets ``robot`` gets its robot's profile on every one of those fields that the scenario does not set
itself (`drake_a1.config.load_scenario`); `drake_a1.config.robot_scenario(name)` is that
robot's default Scenario.

The A1, the Go1 and the Go2 are of one size (legs of 0.20 and 0.213 m, 13–16 kg): they share the
pose, the gait, the swing and the leg gains; the commanded height is the CoM height of the shared
pose on each robot's legs (docs/robots.md has the measurements behind each value).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from drake_a1.yaml_schema import top_level_scalar

# The robots with a model file, the A1 the default.
ROBOTS = ("a1", "go1", "go2")
DEFAULT_ROBOT = "a1"
# How the reports name them.
DISPLAY_NAMES = {"a1": "A1", "go1": "Go1", "go2": "Go2"}


@dataclass(frozen=True)
class RobotProfile:
    """One robot's pose and the Scenario values that suit its legs."""

    # The nominal standing pose, joint angles of every leg, rad.
    nominal_joint_angles: dict = field(default_factory=lambda: {"hip": 0.0, "thigh": 0.8, "calf": -1.6})
    # The Scenario fields that follow the robot, by dotted path, and their values (units as the fields').
    scenario_fields: dict = field(default_factory=dict)


# What differs between the robots. What they share (the gait of 0.468 s, the swing height of
# 0.09 m, the leg gains) stays the Scenario's defaults; the A1's entries equal those defaults, so
# that a scenario that names the A1 is the default Scenario.
PROFILES = {
    "a1": RobotProfile(scenario_fields={"mpc.body_height": 0.28}),  # m
    "go1": RobotProfile(scenario_fields={"mpc.body_height": 0.30}),
    "go2": RobotProfile(scenario_fields={"mpc.body_height": 0.30}),
}
# The fields a profile may set: every profile sets all of them, so that changing the robot
# changes each one.
PROFILE_FIELDS = tuple(PROFILES[DEFAULT_ROBOT].scenario_fields)


def model_url(robot: str) -> str:
    """The `package://` URL of the robot's model file."""
    check_robot(robot)
    return f"package://drake_a1/models/{robot}.urdf"


def check_robot(robot) -> None:
    """ValueError of one line unless `robot` is one of ROBOTS."""
    if robot not in ROBOTS:
        raise ValueError(f"robot = {robot!r}: must be one of {', '.join(ROBOTS)}")


def apply_profile(scenario, robot: str):
    """Sets `scenario.robot` and every profile field of `robot` in place; returns `scenario`. An
    unknown robot sets the name alone (`drake_a1.validation` names it)."""
    scenario.robot = robot
    if robot not in PROFILES:
        return scenario
    for path, value in PROFILES[robot].scenario_fields.items():
        *parents, name = path.split(".")
        target = scenario
        for parent in parents:
            target = getattr(target, parent)
        setattr(target, name, list(value) if isinstance(value, list) else value)
    return scenario


def named_robot(sources) -> str | None:
    """The robot that the last of the (where, YAML text, its top-level keys) sources that sets
    ``robot`` names, or None. Each text has passed `drake_a1.yaml_schema.check_yaml` against the
    Scenario: a mapping whose ``robot`` is a string."""
    robot = None
    for where, text, keys in sources:
        if keys is not None and "robot" in keys:
            robot = top_level_scalar(text, where, "robot")
    return robot
