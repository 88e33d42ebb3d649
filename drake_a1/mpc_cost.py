"""The condensed QP cost of the MPC over the single-rigid-body prediction (`drake_a1.srb_model`):
the state error, the force weight and its reference, the force-rate weight."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drake_a1._jit import nested_kernel
from drake_a1.srb_model import GRAVITY, STATE_SIZE, CondensedPrediction

# What the force weight pulls the forces towards (`MpcConfig.force_reference`); the kernel takes
# the index.
FORCE_REFERENCES = ("zero", "weight", "equilibrium")
_ZERO_REFERENCE, _WEIGHT_REFERENCE = FORCE_REFERENCES.index("zero"), FORCE_REFERENCES.index("weight")


def condensed_cost(prediction: CondensedPrediction, yaws: np.ndarray, contact: np.ndarray, dt: float,
                   x0: np.ndarray, x_ref: np.ndarray, state_weights: np.ndarray, force_weight: float,
                   force_reference: str = "zero", wrench: np.ndarray | None = None,
                   mass: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """H, g of ``Σ_i (x_i − x_ref,i)ᵀ W (x_i − x_ref,i) + force_weight |u − u_ref|²  =  ½ uᵀHu + gᵀu
    + const``, u_ref 0 for `force_reference` "zero" (the paper's); else each stance foot of step i
    carries an equal share of ``−(mass g + f_i)``, f_i the force of `wrench` (N, 6) at that step,
    its vertical component only for "weight", all of it for "equilibrium" (`MpcConfig`).

    The same as ``H = 2 (S_uᵀ W S_u + force_weight I)``, ``g = 2 S_uᵀ W (S_x x0 + c − x_ref)`` over
    the whole horizon, computed from the transition matrices by a backward recursion: with
    ``P_l = W + A_{l+1}ᵀ P_{l+1} A_{l+1}`` (``P_{N−1} = W``) the block of H between the forces of
    steps j ≤ l is ``2 S_{l,j}ᵀ P_l B_l``, about a twentieth of the arithmetic of the dense product.

    Args:
        prediction: from `condensed_prediction` with the same yaws, contact and dt.
        x0: (12,) the state now. x_ref: (N, 12) desired x_1 .. x_N. state_weights: (12,) diagonal of W.
    """
    code = FORCE_REFERENCES.index(force_reference)
    wrench = np.zeros((contact.shape[0], 6)) if wrench is None else np.ascontiguousarray(wrench, dtype=np.float64)
    return _condensed_cost(prediction.S_x, prediction.S_u, prediction.c, np.ascontiguousarray(yaws, dtype=np.float64),
                           np.ascontiguousarray(contact, dtype=np.bool_), float(dt),
                           np.ascontiguousarray(x0, dtype=np.float64),
                           np.ascontiguousarray(x_ref, dtype=np.float64).ravel(),
                           np.ascontiguousarray(state_weights, dtype=np.float64), float(force_weight), code, wrench,
                           float(mass))


@nested_kernel
def _transpose_transition(P: np.ndarray, Rz: np.ndarray, dt: float) -> None:
    """P ← Aᵀ P for A = I + dt A_c: the w rows gain dt R_z (theta rows), the v rows dt (p rows)."""
    for k in range(P.shape[1]):
        t0, t1, t2 = P[0, k], P[1, k], P[2, k]
        for r in range(3):
            P[6 + r, k] += dt * (Rz[r, 0] * t0 + Rz[r, 1] * t1 + Rz[r, 2] * t2)
            P[9 + r, k] += dt * P[3 + r, k]


@njit(cache=True)
def _condensed_cost(S_x, S_u, c, yaws, contact, dt, x0, x_ref, weights, force_weight, force_reference, wrench,
                    mass):
    n = contact.shape[0]
    n_var = S_u.shape[1]
    # Column offsets of each step's stance forces.
    start = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        stance = 0
        for leg in range(contact.shape[1]):
            stance += 1 if contact[i, leg] else 0
        start[i + 1] = start[i] + 3 * stance
    H = np.zeros((n_var, n_var))
    g = np.zeros(n_var)
    P = np.zeros((STATE_SIZE, STATE_SIZE))
    for r in range(STATE_SIZE):
        P[r, r] = weights[r]
    P_T = np.empty((STATE_SIZE, STATE_SIZE))
    lam = np.zeros((STATE_SIZE, 1))
    Rz = np.zeros((3, 3))
    for l in range(n - 1, -1, -1):
        if l < n - 1:
            # P_l = W + A_{l+1}ᵀ P_{l+1} A_{l+1}, lam_l = W e_l + A_{l+1}ᵀ lam_{l+1}.
            cy, sy = math.cos(yaws[l + 1]), math.sin(yaws[l + 1])
            Rz[0, 0], Rz[0, 1], Rz[1, 0], Rz[1, 1], Rz[2, 2] = cy, -sy, sy, cy, 1.0
            _transpose_transition(P, Rz, dt)
            for r in range(STATE_SIZE):
                for k in range(STATE_SIZE):
                    P_T[r, k] = P[k, r]
            _transpose_transition(P_T, Rz, dt)
            for r in range(STATE_SIZE):
                for k in range(STATE_SIZE):
                    P[r, k] = P_T[k, r]
                P[r, r] += weights[r]
            _transpose_transition(lam, Rz, dt)
        for r in range(STATE_SIZE):
            error = c[STATE_SIZE * l + r] - x_ref[STATE_SIZE * l + r]
            for k in range(STATE_SIZE):
                error += S_x[STATE_SIZE * l + r, k] * x0[k]
            lam[r, 0] += weights[r] * error
        a, b = start[l], start[l + 1]
        if b == a:
            continue
        first_row = STATE_SIZE * l
        Y = np.zeros((STATE_SIZE, b - a))  # P_l B_l
        for r in range(STATE_SIZE):
            for k in range(STATE_SIZE):
                p_rk = P[r, k]
                if p_rk != 0.0:
                    for col in range(a, b):
                        Y[r, col - a] += p_rk * S_u[first_row + k, col]
        for col in range(a, b):
            total = 0.0
            for r in range(STATE_SIZE):
                total += S_u[first_row + r, col] * lam[r, 0]
            g[col] = 2.0 * total
        if force_reference != _ZERO_REFERENCE:  # − 2 force_weight u_ref (its share of the held force, per foot)
            for col in range(a, b):
                axis = (col - a) % 3
                if axis < 2 and force_reference == _WEIGHT_REFERENCE:  # the vertical share only
                    continue
                held = -(mass * GRAVITY[axis] + wrench[l, axis])
                g[col] -= (2.0 * force_weight) * (held / ((b - a) // 3))
        for j in range(b):
            for r in range(STATE_SIZE):
                s_rj = S_u[first_row + r, j]
                if s_rj != 0.0:
                    for col in range(a, b):
                        H[j, col] += 2.0 * s_rj * Y[r, col - a]
    # Only the blocks j ≤ l were written: mirror the upper triangle, add the force weight.
    for i in range(n_var):
        for j in range(i):
            H[i, j] = H[j, i]
        H[i, i] += 2.0 * force_weight
    return H, g
