"""Shared fixtures: a finalized A1 plant and its derived parameters."""

import pytest
from pydrake.multibody.plant import MultibodyPlant

from drake_a1.model import add_a1, nominal_foot_positions_in_trunk, whole_body_parameters


@pytest.fixture(scope="session")
def a1():
    plant = MultibodyPlant(0.001)
    model_instance = add_a1(plant)
    plant.Finalize()
    return plant, model_instance


@pytest.fixture(scope="session")
def body(a1):
    return whole_body_parameters(*a1)


@pytest.fixture(scope="session")
def anchors(a1):
    return nominal_foot_positions_in_trunk(*a1)
