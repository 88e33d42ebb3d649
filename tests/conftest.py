"""Shared fixtures: a finalized A1 plant and its derived parameters, a plant of each robot; whether a
process group lives on."""

import os
import time

import pytest
from pydrake.multibody.plant import MultibodyPlant

from drake_a1.model import add_robot, nominal_foot_positions_in_trunk, whole_body_parameters
from drake_a1.robots import ROBOTS


@pytest.fixture(scope="session")
def a1():
    plant = MultibodyPlant(0.001)
    model_instance = add_robot(plant)
    plant.Finalize()
    return plant, model_instance


@pytest.fixture(scope="session", params=ROBOTS)
def robot_plant(request):
    """(plant, model instance) of each robot in turn, finalized."""
    plant = MultibodyPlant(0.001)
    model_instance = add_robot(plant, request.param)
    plant.Finalize()
    return plant, model_instance


@pytest.fixture(scope="session")
def body(a1):
    return whole_body_parameters(*a1)


@pytest.fixture(scope="session")
def anchors(a1):
    return nominal_foot_positions_in_trunk(*a1)


def _session_alive_after(session: int, seconds: float) -> bool:
    """Whether a process of the session (its process group) is still there after `seconds`."""
    deadline = time.monotonic() + seconds
    while True:
        try:
            os.killpg(session, 0)
        except ProcessLookupError:
            return False
        if time.monotonic() > deadline:
            return True
        time.sleep(0.2)


@pytest.fixture
def session_alive_after():
    return _session_alive_after
