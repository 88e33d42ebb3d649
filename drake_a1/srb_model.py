"""The discrete single-rigid-body model of the paper (eq. 11) and its condensed prediction.

State ``x = [theta (rpy), p, w, v]`` (12), inputs the ground-reaction forces of the four feet in W
(12), and a known external wrench ``[f, tau]`` (6) on the CoM in W. With small roll and pitch the
continuous model is

    theta' = R_z(yaw)^T w,  p' = v,
    w' = I_W^-1 (sum r_i x f_i + tau),  v' = g + (sum f_i + f) / m,

with ``I_W = R_z I_B R_z^T``. Its state matrix is nilpotent of order 2 (``A_c² = 0``), so the
zero-order-hold discretisation is exact in closed form: ``A = I + A_c dt`` and
``B = (I dt + A_c dt²/2) B_c``. The paper's unknown-force vector ``xi = [f_unk, t_unk]`` enters with
the opposite sign: ``xi = −[f, tau]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STATE_SIZE = 12
GRAVITY = np.array([0.0, 0.0, -9.81])
# Slices of the state vector.
THETA, POSITION, OMEGA, VELOCITY = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)


def skew(r: np.ndarray) -> np.ndarray:
    """[r]×, for (..., 3) vectors."""
    r = np.asarray(r)
    zero = np.zeros(r.shape[:-1])
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    return np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1),
                     np.stack([-y, x, zero], -1)], -2)


def _yaw_rotations(yaws: np.ndarray) -> np.ndarray:
    c, s = np.cos(yaws), np.sin(yaws)
    R = np.zeros((len(yaws), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R


@dataclass(frozen=True)
class DiscreteSrbModel:
    """Per-step matrices of the discrete model over a horizon of N steps."""

    A: np.ndarray  # (N, 12, 12)
    B: np.ndarray  # (N, 12, 12): columns foot-major (foot 0 fx fy fz, foot 1 ...)
    d: np.ndarray  # (N, 12): affine term from gravity and the known external wrench


def _continuous_parts(yaws: np.ndarray, dt: float, inertia_B: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per step: I_W^-1 (N, 3, 3), A_c (N, 12, 12) and ∫_0^dt exp(A_c s) ds = I dt + A_c dt²/2."""
    Rz = _yaw_rotations(np.asarray(yaws, dtype=float))
    inertia_W_inv = Rz @ np.linalg.inv(inertia_B) @ Rz.transpose(0, 2, 1)
    Ac = np.zeros((len(Rz), STATE_SIZE, STATE_SIZE))
    Ac[:, THETA, OMEGA] = Rz.transpose(0, 2, 1)
    Ac[:, POSITION, VELOCITY] = np.eye(3)
    integrator = np.eye(STATE_SIZE) * dt + Ac * (0.5 * dt * dt)
    return inertia_W_inv, Ac, integrator


def discretize(yaws: np.ndarray, lever_arms: np.ndarray, wrench: np.ndarray, dt: float, mass: float,
               inertia_B: np.ndarray) -> DiscreteSrbModel:
    """The discrete model for each step.

    Args:
        yaws: (N,) yaw about which step i is linearised, rad.
        lever_arms: (N, 4, 3) r_i = p_foot − p_com at each step, m (W).
        wrench: (N, 6) external [f (N), tau (N·m)] on the CoM in W during each step.
        dt: step, s. mass: kg. inertia_B: (3, 3) about the CoM in the body frame, kg·m².
    """
    n = len(yaws)
    inertia_W_inv, Ac, integrator = _continuous_parts(yaws, dt, inertia_B)
    Bc = np.zeros((n, STATE_SIZE, 12))
    Bc[:, OMEGA, :] = np.einsum("nij,nfjk->nifk", inertia_W_inv, skew(lever_arms)).reshape(n, 3, 12)
    Bc[:, VELOCITY, :] = np.tile(np.eye(3), (1, 4)) / mass
    dc = np.zeros((n, STATE_SIZE))
    dc[:, OMEGA] = np.einsum("nij,nj->ni", inertia_W_inv, wrench[:, 3:])
    dc[:, VELOCITY] = GRAVITY + wrench[:, :3] / mass
    return DiscreteSrbModel(A=np.eye(STATE_SIZE) + Ac * dt, B=integrator @ Bc,
                            d=np.einsum("nij,nj->ni", integrator, dc))


def wrench_input_matrix(yaw: float, dt: float, mass: float, inertia_B: np.ndarray) -> np.ndarray:
    """Q_d (12, 6): how an external wrench [f, tau] on the CoM, held for one step, moves the state.

    The units the paper leaves out are here: the v rows are ``dt/m`` and the w rows ``dt I_W^-1``
    (with the exact ``dt²/2`` terms in the p and theta rows)."""
    inertia_W_inv, _, integrator = _continuous_parts(np.array([yaw]), dt, inertia_B)
    Bw = np.zeros((STATE_SIZE, 6))
    Bw[OMEGA, 3:] = inertia_W_inv[0]
    Bw[VELOCITY, :3] = np.eye(3) / mass
    return integrator[0] @ Bw


@dataclass(frozen=True)
class CondensedPrediction:
    """Predicted states ``X = S_x x0 + S_u u + c`` for the stacked x_1..x_N, with u only the forces
    of stance feet (3 per stance foot and step, in step-then-foot order)."""

    S_x: np.ndarray  # (12N, 12)
    S_u: np.ndarray  # (12N, 3 n_stance)
    c: np.ndarray  # (12N,)

    def predict(self, x0: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self.S_x @ x0 + self.S_u @ u + self.c


def condense(model: DiscreteSrbModel, contact: np.ndarray) -> CondensedPrediction:
    """Eliminates the states, keeping as variables the forces of the feet in stance at each step.

    Args:
        contact: (N, 4) bool, foot j in stance during step i.
    """
    n = model.A.shape[0]
    columns = np.repeat(contact.ravel(), 3)  # which of the N·12 force components are variables
    B_stance = [model.B[i][:, columns[12 * i:12 * (i + 1)]] for i in range(n)]
    n_var = int(columns.sum())
    S_x = np.zeros((n * STATE_SIZE, STATE_SIZE))
    S_u = np.zeros((n * STATE_SIZE, n_var))
    c = np.zeros(n * STATE_SIZE)
    phi, row_u, row_c, first = np.eye(STATE_SIZE), np.zeros((STATE_SIZE, n_var)), np.zeros(STATE_SIZE), 0
    for i in range(n):
        A = model.A[i]
        phi, row_u, row_c = A @ phi, A @ row_u, A @ row_c + model.d[i]
        width = B_stance[i].shape[1]
        row_u[:, first:first + width] += B_stance[i]
        first += width
        S_x[STATE_SIZE * i:STATE_SIZE * (i + 1)] = phi
        S_u[STATE_SIZE * i:STATE_SIZE * (i + 1)] = row_u
        c[STATE_SIZE * i:STATE_SIZE * (i + 1)] = row_c
    return CondensedPrediction(S_x, S_u, c)
