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

`discretize` and `condense` are the readable definition; `condensed_prediction` is the compiled one
the MPC runs at every tick (the tests hold them equal); its cost is in `drake_a1.mpc_cost`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from drake_a1._jit import nested_kernel

# Sizes of the state [rpy, p, w, v] and the wrench [f, tau]: the one definition the ports use.
STATE_SIZE = 12
WRENCH_SIZE = 6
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
    (with the exact ``dt²/2`` terms in the p and theta rows: ``(I dt + A_c dt²/2)`` applied to the
    continuous input matrix, as in `discretize`)."""
    inertia_B_inv = np.empty((3, 3))
    _inverse_3x3(np.ascontiguousarray(inertia_B, dtype=np.float64), inertia_B_inv)
    Q = np.empty((STATE_SIZE, 6))
    _wrench_input_matrix_into(float(yaw), float(dt), float(mass), inertia_B_inv, Q)
    return Q


@njit(cache=True)
def _wrench_input_matrix_into(yaw, dt, mass, inertia_B_inv, Q) -> None:
    """`wrench_input_matrix` written into Q (12, 6), from the inverse body inertia."""
    c, s = math.cos(yaw), math.sin(yaw)
    Rz = np.zeros((3, 3))
    Rz[0, 0], Rz[0, 1], Rz[1, 0], Rz[1, 1], Rz[2, 2] = c, -s, s, c, 1.0
    inertia_W_inv = np.empty((3, 3))
    _rotate_inertia(Rz, inertia_B_inv, inertia_W_inv)
    for r in range(STATE_SIZE):
        for k in range(6):
            Q[r, k] = 0.0
    for r in range(3):
        Q[9 + r, r] = dt / mass
        Q[3 + r, r] = 0.5 * dt * dt / mass
        for k in range(3):
            Q[6 + r, 3 + k] = dt * inertia_W_inv[r, k]
            theta = 0.0  # (R_zᵀ I_W⁻¹)[r, k]
            for j in range(3):
                theta += Rz[j, r] * inertia_W_inv[j, k]
            Q[r, 3 + k] = 0.5 * dt * dt * theta


_NO_WRENCH = np.zeros((1, 6))  # (read only by the kernels)


def residual_wrench(x_prev, lever_arms, forces, x_now, dt, mass, inertia_B, weights) -> np.ndarray:
    """w* (6,) of paper eq. 10 (for the regressor): the weighted least-squares wrench
    ``argmin_w Σ_r weights_r (x_now − x_pred − Q_d w)_r²`` that explains the one-step residual of the
    model from `x_prev` under `forces` (12) on all feet at `lever_arms` (4, 3) (the yaw unwrapped).

    Where the weights leave the wrench underdetermined, the components without a pivot in the
    normal equations are 0: with weights that leave whole blocks of rows out (the default leaves
    theta and p out) that is the least-norm answer, as forces and torques drive disjoint rows.
    NaN if a state is not finite.

    Arrays: float64, C-ordered. The one-step prediction is the MPC's own compiled kernel, called
    from here rather than from inside `_residual_from_prediction`: numba would otherwise compile
    (and optimise) a second copy of it into that kernel, ~2 s of a cold start.
    """
    legs = lever_arms.shape[0]
    S_x, S_u, c = _condensed_prediction(x_prev[2:3].copy(), lever_arms.reshape(1, legs, 3).copy(), _NO_WRENCH,
                                        np.ones((1, legs), dtype=np.bool_), dt, mass, inertia_B)
    return _residual_from_prediction(S_x, S_u, c, x_prev, forces, x_now, dt, mass, inertia_B, weights)


@njit(cache=True)
def _residual_from_prediction(S_x, S_u, c, x_prev, forces, x_now, dt, mass, inertia_B, weights) -> np.ndarray:
    """`residual_wrench` from the one-step prediction ``S_x x_prev + S_u forces + c``."""
    result = np.empty(6)
    for i in range(STATE_SIZE):
        if not (math.isfinite(x_prev[i]) and math.isfinite(x_now[i])):
            for k in range(6):
                result[k] = np.nan
            return result
    residual = np.empty(STATE_SIZE)
    for r in range(STATE_SIZE):
        predicted = c[r]
        for k in range(STATE_SIZE):
            predicted += S_x[r, k] * x_prev[k]
        for k in range(S_u.shape[1]):
            predicted += S_u[r, k] * forces[k]
        now = x_now[r]
        if r == 2:  # unwrap yaw
            turn = x_now[2] - x_prev[2]
            now = x_prev[2] + math.atan2(math.sin(turn), math.cos(turn))
        residual[r] = now - predicted
    inertia_B_inv = np.empty((3, 3))
    _inverse_3x3(inertia_B, inertia_B_inv)
    Q = np.empty((STATE_SIZE, 6))
    _wrench_input_matrix_into(x_prev[2], dt, mass, inertia_B_inv, Q)
    # Normal equations (Qᵀ S Q) w = Qᵀ S residual, by Gaussian elimination with partial pivoting.
    A = np.zeros((6, 7))
    for i in range(6):
        for j in range(6):
            total = 0.0
            for r in range(STATE_SIZE):
                total += Q[r, i] * weights[r] * Q[r, j]
            A[i, j] = total
        total = 0.0
        for r in range(STATE_SIZE):
            total += Q[r, i] * weights[r] * residual[r]
        A[i, 6] = total
    scale = 0.0
    for i in range(6):
        scale = max(scale, abs(A[i, i]))
    free = np.zeros(6, dtype=np.bool_)
    for col in range(6):
        pivot = col
        for row in range(col + 1, 6):
            if abs(A[row, col]) > abs(A[pivot, col]):
                pivot = row
        if abs(A[pivot, col]) <= 1e-12 * scale:
            free[col] = True
            continue
        for k in range(7):
            A[col, k], A[pivot, k] = A[pivot, k], A[col, k]
        for row in range(6):
            if row != col:
                factor = A[row, col] / A[col, col]
                for k in range(col, 7):
                    A[row, k] -= factor * A[col, k]
    for i in range(6):
        result[i] = 0.0 if free[i] else A[i, 6] / A[i, i]
    return result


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


def condensed_prediction(yaws: np.ndarray, lever_arms: np.ndarray, wrench: np.ndarray, contact: np.ndarray,
                         dt: float, mass: float, inertia_B: np.ndarray) -> CondensedPrediction:
    """``condense(discretize(yaws, lever_arms, wrench, dt, mass, inertia_B), contact)``, fast.

    The same prediction built in one compiled pass that uses the model's structure: ``A_i`` only adds
    ``dt R_z_iᵀ w`` to theta and ``dt v`` to p, so it is applied to the rows built so far in place
    instead of as a 12 × 12 product, and only the stance feet's columns of ``B_i`` are formed.
    `condense` and `discretize` stay the readable definition (the tests hold the two equal).
    """
    S_x, S_u, c = _condensed_prediction(np.ascontiguousarray(yaws, dtype=np.float64),
                                        np.ascontiguousarray(lever_arms, dtype=np.float64),
                                        np.ascontiguousarray(wrench, dtype=np.float64),
                                        np.ascontiguousarray(contact, dtype=np.bool_), float(dt), float(mass),
                                        np.ascontiguousarray(inertia_B, dtype=np.float64))
    return CondensedPrediction(S_x, S_u, c)


def one_step_prediction(x: np.ndarray, lever_arms: np.ndarray, forces: np.ndarray, dt: float, mass: float,
                        inertia_B: np.ndarray) -> np.ndarray:
    """x_1 from x_0 = `x` under `forces` (12) on all four feet at `lever_arms` (4, 3), with no
    external wrench: one step of the condensed prediction (the MPC's compiled kernel, for the regressor)."""
    legs = lever_arms.shape[0]
    S_x, S_u, c = _condensed_prediction(np.ascontiguousarray(x[2:3], dtype=np.float64),
                                        np.ascontiguousarray(lever_arms, dtype=np.float64).reshape(1, legs, 3),
                                        np.zeros((1, 6)), np.ones((1, legs), dtype=np.bool_), float(dt), float(mass),
                                        np.ascontiguousarray(inertia_B, dtype=np.float64))
    return S_x @ x + S_u @ forces + c


@nested_kernel
def _apply_transition(rows: np.ndarray, columns: int, Rz: np.ndarray, dt: float) -> None:
    """rows[:, :columns] ← A rows[:, :columns] for A = I + dt A_c (theta += dt R_zᵀ w, p += dt v)."""
    for k in range(columns):
        w0, w1, w2 = rows[6, k], rows[7, k], rows[8, k]
        for r in range(3):
            rows[r, k] += dt * (Rz[0, r] * w0 + Rz[1, r] * w1 + Rz[2, r] * w2)
            rows[3 + r, k] += dt * rows[9 + r, k]


@njit(cache=True)
def _inverse_3x3(M: np.ndarray, out: np.ndarray) -> None:
    """out ← M⁻¹ by cofactors (M: an inertia, symmetric positive definite)."""
    c00 = M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1]
    c01 = M[1, 2] * M[2, 0] - M[1, 0] * M[2, 2]
    c02 = M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]
    det = M[0, 0] * c00 + M[0, 1] * c01 + M[0, 2] * c02
    out[0, 0], out[1, 0], out[2, 0] = c00 / det, c01 / det, c02 / det
    out[0, 1] = (M[0, 2] * M[2, 1] - M[0, 1] * M[2, 2]) / det
    out[1, 1] = (M[0, 0] * M[2, 2] - M[0, 2] * M[2, 0]) / det
    out[2, 1] = (M[0, 1] * M[2, 0] - M[0, 0] * M[2, 1]) / det
    out[0, 2] = (M[0, 1] * M[1, 2] - M[0, 2] * M[1, 1]) / det
    out[1, 2] = (M[0, 2] * M[1, 0] - M[0, 0] * M[1, 2]) / det
    out[2, 2] = (M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]) / det


@nested_kernel
def _rotate_inertia(Rz: np.ndarray, inertia_B_inv: np.ndarray, out: np.ndarray) -> None:
    """out ← R_z I_B⁻¹ R_zᵀ (the inverse inertia in W)."""
    for r in range(3):
        for k in range(3):
            total = 0.0
            for a in range(3):
                for b in range(3):
                    total += Rz[r, a] * inertia_B_inv[a, b] * Rz[k, b]
            out[r, k] = total


# (The kernels below are written with element loops, not array expressions or slice assignments:
# numba compiles each of those with its shape checks and formatted error messages, seconds of a
# first run's compilation, and here they would buy nothing.)
@njit(cache=True)
def _condensed_prediction(yaws, lever_arms, wrench, contact, dt, mass, inertia_B):
    n, legs = contact.shape
    inertia_B_inv = np.empty((3, 3))
    _inverse_3x3(inertia_B, inertia_B_inv)
    stance = 0
    for i in range(n):
        for leg in range(legs):
            stance += 1 if contact[i, leg] else 0
    n_var = 3 * stance
    S_x = np.zeros((n * STATE_SIZE, STATE_SIZE))
    S_u = np.zeros((n * STATE_SIZE, n_var))
    c = np.zeros(n * STATE_SIZE)
    phi = np.zeros((STATE_SIZE, STATE_SIZE))
    for r in range(STATE_SIZE):
        phi[r, r] = 1.0
    row_u = np.zeros((STATE_SIZE, n_var))
    row_c = np.zeros((STATE_SIZE, 1))
    Rz = np.zeros((3, 3))
    inertia_W_inv = np.empty((3, 3))
    half_dt2 = 0.5 * dt * dt
    first = np.int64(0)  # (not the literal 0: numba would compile `_apply_transition` for Literal[int](0) too)
    for i in range(n):
        cy, sy = math.cos(yaws[i]), math.sin(yaws[i])
        Rz[0, 0], Rz[0, 1], Rz[1, 0], Rz[1, 1], Rz[2, 2] = cy, -sy, sy, cy, 1.0
        _rotate_inertia(Rz, inertia_B_inv, inertia_W_inv)
        # (Column counts read off the arrays: a constant would compile a specialization per value.)
        _apply_transition(phi, phi.shape[1], Rz, dt)
        _apply_transition(row_u, first, Rz, dt)
        _apply_transition(row_c, row_c.shape[1], Rz, dt)
        # The stance feet's columns of B_i = (I dt + A_c dt²/2) B_c: w rows dt I_W^-1 [r]×, v rows dt/m.
        for leg in range(legs):
            if not contact[i, leg]:
                continue
            rx, ry, rz = lever_arms[i, leg, 0], lever_arms[i, leg, 1], lever_arms[i, leg, 2]
            for k in range(3):
                # Column k of [r]×.
                if k == 0:
                    s0, s1, s2 = 0.0, rz, -ry
                elif k == 1:
                    s0, s1, s2 = -rz, 0.0, rx
                else:
                    s0, s1, s2 = ry, -rx, 0.0
                column = first + k
                for r in range(3):
                    w_dot = inertia_W_inv[r, 0] * s0 + inertia_W_inv[r, 1] * s1 + inertia_W_inv[r, 2] * s2
                    row_u[6 + r, column] += dt * w_dot
                for r in range(3):
                    w_dot_r = 0.0
                    for j in range(3):
                        w_dot_r += Rz[j, r] * (inertia_W_inv[j, 0] * s0 + inertia_W_inv[j, 1] * s1
                                               + inertia_W_inv[j, 2] * s2)
                    row_u[r, column] += half_dt2 * w_dot_r
                row_u[9 + k, column] += dt / mass
                row_u[3 + k, column] += half_dt2 / mass
            first += 3
        # The affine part: gravity and the known wrench, through the same integrator.
        for r in range(3):
            w_dot = (inertia_W_inv[r, 0] * wrench[i, 3] + inertia_W_inv[r, 1] * wrench[i, 4]
                     + inertia_W_inv[r, 2] * wrench[i, 5])
            v_dot = GRAVITY[r] + wrench[i, r] / mass
            row_c[6 + r, 0] += dt * w_dot
            row_c[9 + r, 0] += dt * v_dot
            row_c[3 + r, 0] += half_dt2 * v_dot
        for r in range(3):
            theta_dot = 0.0
            for j in range(3):
                theta_dot += Rz[j, r] * (inertia_W_inv[j, 0] * wrench[i, 3] + inertia_W_inv[j, 1] * wrench[i, 4]
                                         + inertia_W_inv[j, 2] * wrench[i, 5])
            row_c[r, 0] += half_dt2 * theta_dot
        for r in range(STATE_SIZE):
            row = STATE_SIZE * i + r
            for k in range(STATE_SIZE):
                S_x[row, k] = phi[r, k]
            for k in range(n_var):
                S_u[row, k] = row_u[r, k]
            c[row] = row_c[r, 0]
    return S_x, S_u, c
