"""The MPC's force QP in stage-wise form: the discrete single-rigid-body model of
`drake_a1.srb_model` step by step, in factored form, and `solve_stagewise`, its solution by
`drake_a1.stagewise_qp` without the condensed Hessian.

The input matrix of step k factors as ``B_k = T_k C_k``: ``C_k`` (6 × 3 per stance foot) takes the
stance forces to the angular and linear accelerations ``[I_W⁻¹ Σ r × f; Σ f / m]``, and ``T_k``
(12 × 6) integrates those over the step (theta rows ``dt²/2 R_zᵀ``, p rows ``dt²/2``, w and v rows
``dt``). Six columns stand for up to twelve forces, which is what `drake_a1.stagewise_qp` builds on.
The affine term ``d_k`` (gravity, the known wrench) and ``A_k = I + dt A_c`` are those of
`drake_a1.srb_model.discretize`.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

from drake_a1.force_qp import ForceQpResult, ForceQpSettings, pyramid_rows
from drake_a1.srb_model import GRAVITY, STATE_SIZE
from drake_a1.stagewise_qp import STATUS, _stagewise_solve

_GRAVITY_Z = GRAVITY[2]


@njit(cache=True)
def stage_model(yaws, lever_arms, wrench, contact, dt, mass, inertia_B_inv):
    """(C, d, R_z, width) of each step k: C_k (6 × width[k]) the stance forces' [I_W⁻¹ [r]×; I / m]
    (so that B_k = T C_k), d_k (12) and R_z(yaw_k) (3 × 3), as `drake_a1.srb_model` discretises them;
    `inertia_B_inv` the inverse of the body-frame inertia."""
    n, legs = contact.shape
    inv = inertia_B_inv
    C = np.empty((n, 6, 3 * legs))
    d = np.empty((n, STATE_SIZE))
    Rz_all = np.zeros((n, 3, 3))
    width = np.empty(n, dtype=np.int64)
    IW = np.empty((3, 3))
    half_dt2 = 0.5 * dt * dt
    for i in range(n):
        Rz = Rz_all[i]
        cy, sy = math.cos(yaws[i]), math.sin(yaws[i])
        Rz[0, 0], Rz[0, 1], Rz[1, 0], Rz[1, 1], Rz[2, 2] = cy, -sy, sy, cy, 1.0
        for r in range(3):
            for k in range(3):
                total = 0.0
                for a in range(3):
                    for b in range(3):
                        total += Rz[r, a] * inv[a, b] * Rz[k, b]
                IW[r, k] = total
        column = 0
        for leg in range(legs):
            if not contact[i, leg]:
                continue
            rx, ry, rz = lever_arms[i, leg, 0], lever_arms[i, leg, 1], lever_arms[i, leg, 2]
            for k in range(3):
                if k == 0:  # column k of [r]×
                    s0, s1, s2 = 0.0, rz, -ry
                elif k == 1:
                    s0, s1, s2 = -rz, 0.0, rx
                else:
                    s0, s1, s2 = ry, -rx, 0.0
                for r in range(3):
                    C[i, r, column] = IW[r, 0] * s0 + IW[r, 1] * s1 + IW[r, 2] * s2
                    C[i, 3 + r, column] = 1.0 / mass if r == k else 0.0
                column += 1
        width[i] = column
        for r in range(STATE_SIZE):
            d[i, r] = 0.0
        for r in range(3):
            w_dot = IW[r, 0] * wrench[i, 3] + IW[r, 1] * wrench[i, 4] + IW[r, 2] * wrench[i, 5]
            v_dot = (_GRAVITY_Z if r == 2 else 0.0) + wrench[i, r] / mass
            d[i, 6 + r] += dt * w_dot
            d[i, 9 + r] += dt * v_dot
            d[i, 3 + r] += half_dt2 * v_dot
        for r in range(3):
            theta_dot = 0.0
            for j in range(3):
                theta_dot += Rz[j, r] * (IW[j, 0] * wrench[i, 3] + IW[j, 1] * wrench[i, 4] + IW[j, 2] * wrench[i, 5])
            d[i, r] += half_dt2 * theta_dot
    return C, d, Rz_all, width


def solve_stagewise(yaws: np.ndarray, lever_arms: np.ndarray, wrench: np.ndarray, contact: np.ndarray, dt: float,
                    mass: float, inertia_B: np.ndarray, x0: np.ndarray, x_ref: np.ndarray, state_weights: np.ndarray,
                    force_weight: float, force_reference: str, extra_diagonal: np.ndarray,
                    extra_linear: np.ndarray, settings: ForceQpSettings, normal: np.ndarray | None = None
                    ) -> ForceQpResult:
    """The QP of `condensed_cost(condensed_prediction(yaws, lever_arms, wrench, contact, dt, mass,
    inertia_B), yaws, contact, dt, x0, x_ref, state_weights, force_weight, force_reference, wrench,
    mass)` with `extra_diagonal` on its Hessian's diagonal and `extra_linear` on its linear term
    (n_var each), under `settings`' constraints about the ground's `normal` (None: up), solved stage-wise (see the module). `solved` is False
    where the method gives up: the dense QP is then the way."""
    f64 = np.float64
    contact = np.ascontiguousarray(contact, dtype=np.bool_)
    wrench = np.ascontiguousarray(wrench, dtype=f64)
    C, d, Rz_all, width = stage_model(np.ascontiguousarray(yaws, dtype=f64), np.ascontiguousarray(lever_arms, dtype=f64),
                                      wrench, contact, float(dt), float(mass), _inverse(inertia_B))
    linear = np.array(extra_linear, dtype=f64)
    if force_reference != "zero":  # − 2 force_weight u_ref: each stance foot's share of −(m g + f)
        held = -(mass * GRAVITY + wrench[:, :3])
        if force_reference == "weight":
            held[:, :2] = 0.0
        feet = np.count_nonzero(contact, axis=1)
        linear -= (2.0 * force_weight) * np.repeat(held / np.maximum(feet, 1)[:, None], feet, axis=0).ravel()
    u, status, iterations = _stagewise_solve(
        C, d, Rz_all, width, float(dt), np.ascontiguousarray(x0, dtype=f64), np.ascontiguousarray(x_ref, dtype=f64),
        np.ascontiguousarray(state_weights, dtype=f64), float(force_weight),
        np.ascontiguousarray(extra_diagonal, dtype=f64), linear, _pyramid_rows(settings, normal),
        float(settings.tolerance), int(settings.max_iterations))
    solved = status >= 0 and bool(np.all(np.isfinite(u)))
    return ForceQpResult(u, solved, f"stage-wise: {STATUS[status]}", int(iterations))


# The MPC's inertia and constraints are the same at nearly every tick (the ground's normal changes
# only where the ground-plane estimate refits): each is computed once per value, keyed by its bytes.
def _inverse(matrix: np.ndarray) -> np.ndarray:
    """`np.linalg.inv` of the (3, 3) `matrix`, computed once per value."""
    return _cached_inverse(np.asarray(matrix, dtype=np.float64).tobytes()).copy()


@functools.lru_cache(maxsize=16)
def _cached_inverse(key: bytes) -> np.ndarray:
    return np.linalg.inv(np.frombuffer(key).reshape(3, 3))


def _pyramid_rows(settings: ForceQpSettings, normal: np.ndarray | None) -> np.ndarray:
    """`drake_a1.force_qp.pyramid_rows`, computed once per settings and normal."""
    key = None if normal is None else np.asarray(normal, dtype=np.float64).tobytes()
    return _cached_pyramid_rows(settings, key).copy()


@functools.lru_cache(maxsize=16)
def _cached_pyramid_rows(settings: ForceQpSettings, key: bytes | None) -> np.ndarray:
    return pyramid_rows(settings, None if key is None else np.frombuffer(key))
