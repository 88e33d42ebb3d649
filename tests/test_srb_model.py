"""The discrete single-rigid-body model: the readable definition and the compiled fast paths agree."""

import numpy as np
import pytest

from drake_a1.mpc_cost import condensed_cost
from drake_a1.srb_model import (condense, condensed_prediction, discretize, one_step_prediction,
                               wrench_input_matrix)

N, DT, MASS = 16, 0.026, 13.74
INERTIA = np.array([[0.152, 0.0, 0.01], [0.0, 0.369, 0.0], [0.01, 0.0, 0.388]])
WEIGHTS = np.array([0.25, 0.25, 10.0, 10.0, 2.0, 50.0, 0.0, 0.0, 0.3, 0.2, 0.2, 0.1])


def random_horizon(seed):
    rng = np.random.default_rng(seed)
    yaws = rng.uniform(-np.pi, np.pi, N)
    lever_arms = rng.normal(0.0, 0.2, (N, 4, 3))
    wrench = rng.normal(0.0, 10.0, (N, 6))
    contact = rng.random((N, 4)) < 0.6
    contact[0] = [True, False, False, True]
    return rng, yaws, lever_arms, wrench, contact


@pytest.mark.parametrize("seed", range(3))
def test_condensed_prediction_is_the_rollout_of_the_model(seed):
    rng, yaws, lever_arms, wrench, contact = random_horizon(seed)
    model = discretize(yaws, lever_arms, wrench, DT, MASS, INERTIA)
    prediction = condense(model, contact)
    x0 = rng.normal(size=12)
    forces = rng.normal(0.0, 30.0, (N, 12)) * np.repeat(contact, 3, axis=1)  # swing feet carry nothing
    x, rollout = x0, []
    for i in range(N):
        x = model.A[i] @ x + model.B[i] @ forces[i] + model.d[i]
        rollout.append(x)
    u = forces.ravel()[np.repeat(contact.ravel(), 3)]
    np.testing.assert_allclose(prediction.predict(x0, u), np.concatenate(rollout), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_compiled_prediction_equals_the_definition(seed):
    _, yaws, lever_arms, wrench, contact = random_horizon(seed)
    reference = condense(discretize(yaws, lever_arms, wrench, DT, MASS, INERTIA), contact)
    fast = condensed_prediction(yaws, lever_arms, wrench, contact, DT, MASS, INERTIA)
    for name in ("S_x", "S_u", "c"):
        np.testing.assert_allclose(getattr(fast, name), getattr(reference, name), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("seed", range(5))
def test_recursive_cost_equals_the_dense_product(seed):
    rng, yaws, lever_arms, wrench, contact = random_horizon(seed)
    prediction = condensed_prediction(yaws, lever_arms, wrench, contact, DT, MASS, INERTIA)
    x0, x_ref = rng.normal(size=12), rng.normal(size=(N, 12))
    W = np.tile(WEIGHTS, N)
    S_u = prediction.S_u
    expected_H = 2.0 * (S_u.T @ (W[:, None] * S_u)) + 2.0 * 4e-5 * np.eye(S_u.shape[1])
    expected_g = 2.0 * S_u.T @ (W * (prediction.S_x @ x0 + prediction.c - x_ref.ravel()))
    H, g = condensed_cost(prediction, yaws, contact, DT, x0, x_ref, WEIGHTS, 4e-5)
    np.testing.assert_allclose(H, expected_H, rtol=1e-11, atol=1e-12 * np.abs(expected_H).max())
    np.testing.assert_allclose(g, expected_g, rtol=1e-11, atol=1e-12 * np.abs(expected_g).max())
    np.testing.assert_array_equal(H, H.T)


def test_wrench_input_matrix_is_the_wrench_column_of_the_model():
    rng = np.random.default_rng(7)
    yaw, lever = 0.8, rng.normal(0.0, 0.2, (1, 4, 3))
    wrench = rng.normal(0.0, 10.0, 6)
    with_wrench = discretize(np.array([yaw]), lever, wrench[None], DT, MASS, INERTIA).d[0]
    without = discretize(np.array([yaw]), lever, np.zeros((1, 6)), DT, MASS, INERTIA).d[0]
    Q = wrench_input_matrix(yaw, DT, MASS, INERTIA)
    np.testing.assert_allclose(with_wrench - without, Q @ wrench, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(Q[9:, :3], np.eye(3) * DT / MASS)  # the paper's dt/m, in N


@pytest.mark.parametrize("seed", range(3))
def test_one_step_prediction_is_one_step_of_the_model(seed):
    rng, _, lever_arms, _, _ = random_horizon(seed)
    x0 = rng.normal(size=12)
    forces = rng.normal(0.0, 30.0, 12)
    model = discretize(x0[2:3], lever_arms[:1], np.zeros((1, 6)), DT, MASS, INERTIA)
    expected = model.A[0] @ x0 + model.B[0] @ forces + model.d[0]
    np.testing.assert_allclose(one_step_prediction(x0, lever_arms[0], forces, DT, MASS, INERTIA), expected,
                               rtol=1e-12, atol=1e-12)
