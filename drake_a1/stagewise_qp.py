"""The MPC's force QP solved on its stage-wise structure, without forming the condensed Hessian.

The condensed QP (`drake_a1.mpc_cost`) is ``min ½ uᵀHu + gᵀu`` over the stance forces, subject to
each stance foot's friction pyramid and normal-force bounds. H is dense, its size three times the
stance foot-steps (192 with four feet down over 16 steps), and building and factoring it costs the
square and the cube of that size. Written over the states, ``x_{k+1} = A_k x_k + B_k u_k + d_k``,
the same problem is banded: a backward Riccati recursion factors it in N steps of 12 × 12
matrices, and a forward pass gives its minimiser, the cost growing with N rather than N³.

Where that minimiser leaves a constraint violated, a dual active-set method (Goldfarb and Idnani's)
starts from it and takes the most violated constraint into its working set at a time, each time
solving ``H y = a_j`` by the same factorisation (a backward and a forward pass of vectors), and
dropping a constraint whose multiplier would turn negative. Every iterate is the minimiser over its
working set with non-negative multipliers; it stops when every constraint holds within the
tolerance: the QP's solution, the one the dense solvers reach too (to their tolerances). It gives
up (a status below 0) on an iteration cap, an infeasible or singular step or a Hessian that is not
positive definite; the caller then solves the dense QP (`drake_a1.force_qp`).

The model is `drake_a1.srb_model`'s, step by step, with the same arithmetic as its condensing.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from drake_a1._jit import nested_kernel
from drake_a1.force_qp import ForceQpResult, ForceQpSettings
from drake_a1.srb_model import GRAVITY, STATE_SIZE as _STATE
from drake_a1.mpc_cost import _WEIGHT_REFERENCE, _ZERO_REFERENCE, FORCE_REFERENCES

_GRAVITY_Z = GRAVITY[2]
# Status codes of `_stagewise_solve`: solved, and the reasons to give up.
UNCONSTRAINED, ACTIVE_SET, ITERATION_LIMIT, INFEASIBLE, NOT_POSITIVE_DEFINITE = 0, 1, -1, -2, -3
STATUS = {UNCONSTRAINED: "unconstrained minimiser feasible", ACTIVE_SET: "active set",
          ITERATION_LIMIT: "iteration limit", INFEASIBLE: "infeasible or singular step",
          NOT_POSITIVE_DEFINITE: "Hessian not positive definite"}
# The rows of one foot-step's constraints a·[fx, fy, fz] ≤ b: ±fx − mu fz ≤ 0, ±fy − mu fz ≤ 0,
# fz ≤ fz_max, −fz ≤ −fz_min.
_ROWS = 6


@nested_kernel
def _transition_rows(M: np.ndarray, Rz: np.ndarray, dt: float) -> None:
    """M ← Aᵀ M for A = I + dt A_c (the w rows gain dt R_z (theta rows), the v rows dt (p rows))."""
    for k in range(M.shape[1]):
        t0, t1, t2 = M[0, k], M[1, k], M[2, k]
        for r in range(3):
            M[6 + r, k] += dt * (Rz[r, 0] * t0 + Rz[r, 1] * t1 + Rz[r, 2] * t2)
            M[9 + r, k] += dt * M[3 + r, k]


@nested_kernel
def _stage_model(yaws, lever_arms, wrench, contact, dt, mass, inertia_B, B, d, Rz_all, width):
    """Per step k: the stance columns of B_k (into B[k, :, :width[k]]), d_k and R_z(yaw_k)."""
    n, legs = contact.shape
    M = inertia_B
    c00 = M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1]
    c01 = M[1, 2] * M[2, 0] - M[1, 0] * M[2, 2]
    c02 = M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]
    det = M[0, 0] * c00 + M[0, 1] * c01 + M[0, 2] * c02
    inv = np.empty((3, 3))
    inv[0, 0], inv[1, 0], inv[2, 0] = c00 / det, c01 / det, c02 / det
    inv[0, 1] = (M[0, 2] * M[2, 1] - M[0, 1] * M[2, 2]) / det
    inv[1, 1] = (M[0, 0] * M[2, 2] - M[0, 2] * M[2, 0]) / det
    inv[2, 1] = (M[0, 1] * M[2, 0] - M[0, 0] * M[2, 1]) / det
    inv[0, 2] = (M[0, 1] * M[1, 2] - M[0, 2] * M[1, 1]) / det
    inv[1, 2] = (M[0, 2] * M[1, 0] - M[0, 0] * M[1, 2]) / det
    inv[2, 2] = (M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]) / det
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
                if k == 0:
                    s0, s1, s2 = 0.0, rz, -ry
                elif k == 1:
                    s0, s1, s2 = -rz, 0.0, rx
                else:
                    s0, s1, s2 = ry, -rx, 0.0
                for r in range(_STATE):
                    B[i, r, column] = 0.0
                for r in range(3):
                    B[i, 6 + r, column] += dt * (IW[r, 0] * s0 + IW[r, 1] * s1 + IW[r, 2] * s2)
                for r in range(3):
                    theta = 0.0
                    for j in range(3):
                        theta += Rz[j, r] * (IW[j, 0] * s0 + IW[j, 1] * s1 + IW[j, 2] * s2)
                    B[i, r, column] += half_dt2 * theta
                B[i, 9 + k, column] += dt / mass
                B[i, 3 + k, column] += half_dt2 / mass
                column += 1
        width[i] = column
        for r in range(_STATE):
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


@nested_kernel
def _cholesky_solve(L, m, b) -> None:
    """b[:m] ← (L Lᵀ)⁻¹ b[:m], L lower triangular (m × m used)."""
    for i in range(m):
        total = b[i]
        for k in range(i):
            total -= L[i, k] * b[k]
        b[i] = total / L[i, i]
    for i in range(m - 1, -1, -1):
        total = b[i]
        for k in range(i + 1, m):
            total -= L[k, i] * b[k]
        b[i] = total / L[i, i]


@nested_kernel
def _cholesky(M, m, L) -> bool:
    """L ← the Cholesky factor of M[:m, :m]; False if M is not (numerically) positive definite."""
    for j in range(m):
        total = M[j, j]
        for k in range(j):
            total -= L[j, k] * L[j, k]
        if not total > 0.0:
            return False
        L[j, j] = math.sqrt(total)
        for i in range(j + 1, m):
            total = M[i, j]
            for k in range(j):
                total -= L[i, k] * L[j, k]
            L[i, j] = total / L[j, j]
    return True


@nested_kernel
def _backward(B, Rz_all, width, start, dt, linear, Luu, Qux, kff, P, p, first) -> None:
    """The backward pass of the linear terms alone: with P the Hessians of the value functions
    already factored (`Luu`, `Qux`), p (12) ← the value's gradient at x_0 and kff[k] the feed-forward
    for input linear terms `linear` (n_var) at steps ≤ `first` (zero after it) and no state terms."""
    n = width.shape[0]
    for r in range(_STATE):
        p[r] = 0.0
    h = np.empty(_STATE)
    for k in range(n - 1, -1, -1):
        m = width[k]
        if k > first:
            for c in range(m):
                kff[k, c] = 0.0
            continue
        for r in range(_STATE):
            h[r] = p[r]
        for c in range(m):
            total = linear[start[k] + c]
            for r in range(_STATE):
                total += B[k, r, c] * h[r]
            kff[k, c] = -total
        _cholesky_solve(Luu[k], m, kff[k])
        # p ← Aᵀ h + Quxᵀ kff.
        _transition_rows(h.reshape(_STATE, 1), Rz_all[k], dt)
        for r in range(_STATE):
            total = h[r]
            for c in range(m):
                total += Qux[k, c, r] * kff[k, c]
            p[r] = total


@nested_kernel
def _forward(B, d, Rz_all, width, start, dt, K, kff, x0, with_offsets, u) -> None:
    """u ← the inputs of the forward pass u_k = K_k x_k + kff_k from x_0 (with the d_k if `with_offsets`)."""
    n = width.shape[0]
    x = np.empty(_STATE)
    for r in range(_STATE):
        x[r] = x0[r]
    for k in range(n):
        m = width[k]
        for c in range(m):
            total = kff[k, c]
            for r in range(_STATE):
                total += K[k, c, r] * x[r]
            u[start[k] + c] = total
        Rz = Rz_all[k]
        for r in range(3):  # x ← A x: theta += dt R_zᵀ w, p += dt v
            x[r] += dt * (Rz[0, r] * x[6] + Rz[1, r] * x[7] + Rz[2, r] * x[8])
            x[3 + r] += dt * x[9 + r]
        for r in range(_STATE):
            total = d[k, r] if with_offsets else 0.0
            for c in range(m):
                total += B[k, r, c] * u[start[k] + c]
            x[r] += total


@nested_kernel
def _constraint(u, index, friction, fz_min, fz_max) -> tuple:
    """(a·u − b, the variable indices of a's two entries, their coefficients) of constraint `index`."""
    foot, row = index // _ROWS, index % _ROWS
    i, j = 3 * foot, 3 * foot + 2
    if row < 4:
        sign = 1.0 if row % 2 == 0 else -1.0
        i = 3 * foot + row // 2
        return sign * u[i] - friction * u[j], i, j, sign, -friction
    if row == 4:
        return u[j] - fz_max, j, j, 1.0, 0.0
    return fz_min - u[j], j, j, -1.0, 0.0


@njit(cache=True)
def _stagewise_solve(yaws, lever_arms, wrench, contact, dt, mass, inertia_B, x0, x_ref, weights, force_weight,
                     force_reference, extra_diagonal, extra_linear, friction, fz_min, fz_max, tolerance,
                     max_iterations):
    """(u, status, iterations) of the MPC's force QP (`drake_a1.mpc_cost.condensed_cost`'s H and g
    plus `extra_diagonal` and `extra_linear` on the variables, in their order), see the module."""
    n, legs = contact.shape
    B = np.empty((n, _STATE, 3 * legs))
    d = np.empty((n, _STATE))
    Rz_all = np.zeros((n, 3, 3))
    width = np.empty(n, dtype=np.int64)
    _stage_model(yaws, lever_arms, wrench, contact, dt, mass, inertia_B, B, d, Rz_all, width)
    start = np.zeros(n + 1, dtype=np.int64)
    for k in range(n):
        start[k + 1] = start[k] + width[k]
    n_var = start[n]
    u = np.zeros(n_var)
    if n_var == 0:
        return u, UNCONSTRAINED, 0
    # Backward Riccati recursion on the value V_k(x) = ½ xᵀ P x + pᵀ x at x_k.
    P = np.zeros((_STATE, _STATE))
    p = np.empty(_STATE)
    for r in range(_STATE):
        P[r, r] = 2.0 * weights[r]
        p[r] = -2.0 * weights[r] * x_ref[n - 1, r]
    Luu = np.zeros((n, 3 * legs, 3 * legs))
    Qux = np.empty((n, 3 * legs, _STATE))
    K = np.empty((n, 3 * legs, _STATE))
    kff = np.empty((n, 3 * legs))
    PB = np.empty((_STATE, 3 * legs))
    Quu = np.empty((3 * legs, 3 * legs))
    PA = np.empty((_STATE, _STATE))
    h = np.empty(_STATE)
    column = np.empty(3 * legs)
    for k in range(n - 1, -1, -1):
        m, Rz, first = width[k], Rz_all[k], start[k]
        for r in range(_STATE):  # h = P d_k + p
            total = p[r]
            for c in range(_STATE):
                total += P[r, c] * d[k, c]
            h[r] = total
        # PA = P A = (Aᵀ P)ᵀ (P symmetric).
        for r in range(_STATE):
            for c in range(_STATE):
                PA[r, c] = P[c, r]
        _transition_rows(PA, Rz, dt)
        for r in range(_STATE):
            for c in range(r):
                PA[r, c], PA[c, r] = PA[c, r], PA[r, c]
        for r in range(_STATE):
            for c in range(m):
                total = 0.0
                for j in range(_STATE):
                    total += P[r, j] * B[k, j, c]
                PB[r, c] = total
        for a in range(m):
            for c in range(a + 1):
                total = 0.0
                for r in range(_STATE):
                    total += B[k, r, a] * PB[r, c]
                Quu[a, c] = total
                Quu[c, a] = total
            Quu[a, a] += 2.0 * force_weight + extra_diagonal[first + a]
            for c in range(_STATE):
                total = 0.0
                for r in range(_STATE):
                    total += B[k, r, a] * PA[r, c]
                Qux[k, a, c] = total
            total = extra_linear[first + a]
            for r in range(_STATE):
                total += B[k, r, a] * h[r]
            if force_reference != _ZERO_REFERENCE:  # − 2 force_weight u_ref: a share of the held force
                axis = a % 3
                if axis == 2 or force_reference != _WEIGHT_REFERENCE:
                    held = -((mass * _GRAVITY_Z if axis == 2 else 0.0) + wrench[k, axis])
                    total -= (2.0 * force_weight) * (held / (m // 3))
            kff[k, a] = -total
        if not _cholesky(Quu, m, Luu[k]):
            return u, NOT_POSITIVE_DEFINITE, 0
        for c in range(_STATE):  # K = −Quu⁻¹ Qux, column by column
            for a in range(m):
                column[a] = -Qux[k, a, c]
            _cholesky_solve(Luu[k], m, column)
            for a in range(m):
                K[k, a, c] = column[a]
        _cholesky_solve(Luu[k], m, kff[k])
        # P ← Aᵀ P A + Quxᵀ K (+ 2W at x_k, k ≥ 1), p ← Aᵀ h + Quxᵀ kff (− 2W r_k).
        _transition_rows(PA, Rz, dt)
        _transition_rows(h.reshape(_STATE, 1), Rz, dt)
        for r in range(_STATE):
            for c in range(r + 1):
                total = PA[r, c]
                for a in range(m):
                    total += Qux[k, a, r] * K[k, a, c]
                P[r, c] = total
                P[c, r] = total
            total = h[r]
            for a in range(m):
                total += Qux[k, a, r] * kff[k, a]
            p[r] = total
            if k >= 1:
                P[r, r] += 2.0 * weights[r]
                p[r] -= 2.0 * weights[r] * x_ref[k - 1, r]
    _forward(B, d, Rz_all, width, start, dt, K, kff, x0, True, u)

    # The dual active set, from the unconstrained minimiser.
    n_constraints = _ROWS * (n_var // 3)
    capacity = n_var
    active = np.empty(capacity, dtype=np.int64)
    multipliers = np.empty(capacity)
    Y = np.empty((capacity, n_var))  # H⁻¹ a_i of the active constraints
    M = np.empty((capacity, capacity))  # a_iᵀ H⁻¹ a_j
    L = np.empty((capacity, capacity))
    y, z, a, r_dual = np.empty(n_var), np.empty(n_var), np.zeros(n_var), np.empty(capacity)
    foot_step = np.empty(n_var // 3, dtype=np.int64)  # each foot-step's horizon step
    for k in range(n):
        for f in range(start[k] // 3, start[k + 1] // 3):
            foot_step[f] = k
    size, iterations = 0, 0
    while True:
        worst, chosen = tolerance, -1
        for index in range(n_constraints):
            violation = _constraint(u, index, friction, fz_min, fz_max)[0]
            if violation > worst:
                worst, chosen = violation, index
        if chosen < 0:
            return u, UNCONSTRAINED if iterations == 0 else ACTIVE_SET, iterations
        if iterations >= max_iterations:
            return u, ITERATION_LIMIT, iterations
        iterations += 1
        violation, i, j, ci, cj = _constraint(u, chosen, friction, fz_min, fz_max)
        a[i] += ci
        a[j] += cj
        _backward(B, Rz_all, width, start, dt, -a, Luu, Qux, kff, P, p, foot_step[chosen // _ROWS])
        _forward(B, d, Rz_all, width, start, dt, K, kff, x0 * 0.0, False, y)
        a[i], a[j] = 0.0, 0.0
        y_norm = ci * y[i] + (cj * y[j] if j != i else 0.0)
        added = 0.0
        while True:
            for w in range(size):  # r = M⁻¹ A_W y, z = y − Y_Wᵀ r
                _, wi, wj, wci, wcj = _constraint(y, active[w], friction, fz_min, fz_max)
                r_dual[w] = wci * y[wi] + (wcj * y[wj] if wj != wi else 0.0)
            if size > 0:
                if not _cholesky(M, size, L):
                    return u, INFEASIBLE, iterations
                _cholesky_solve(L, size, r_dual)
            for v in range(n_var):
                total = y[v]
                for w in range(size):
                    total -= Y[w, v] * r_dual[w]
                z[v] = total
            curvature = ci * z[i] + (cj * z[j] if j != i else 0.0)
            full = violation / curvature if curvature > 1e-10 * y_norm else np.inf
            partial, blocking = np.inf, -1
            for w in range(size):
                if r_dual[w] > 0.0 and multipliers[w] / r_dual[w] < partial:
                    partial, blocking = multipliers[w] / r_dual[w], w
            step = min(full, partial)
            if not np.isfinite(step):
                return u, INFEASIBLE, iterations
            for v in range(n_var):
                u[v] -= step * z[v]
            for w in range(size):
                multipliers[w] -= step * r_dual[w]
            added += step
            violation -= step * curvature
            if full <= partial:
                break
            # Drop the blocking constraint and take the step again over the smaller working set.
            for w in range(blocking, size - 1):
                active[w], multipliers[w] = active[w + 1], multipliers[w + 1]
                for v in range(n_var):
                    Y[w, v] = Y[w + 1, v]
                for c in range(size):
                    M[w, c] = M[w + 1, c]
            for w in range(size - 1):
                for c in range(blocking, size - 1):
                    M[w, c] = M[w, c + 1]
            size -= 1
        if size >= capacity:
            return u, INFEASIBLE, iterations
        active[size], multipliers[size] = chosen, added
        for v in range(n_var):
            Y[size, v] = y[v]
        for w in range(size):
            _, wi, wj, wci, wcj = _constraint(y, active[w], friction, fz_min, fz_max)
            value = wci * y[wi] + (wcj * y[wj] if wj != wi else 0.0)
            M[w, size], M[size, w] = value, value
        M[size, size] = y_norm
        size += 1


def solve_stagewise(yaws: np.ndarray, lever_arms: np.ndarray, wrench: np.ndarray, contact: np.ndarray, dt: float,
                    mass: float, inertia_B: np.ndarray, x0: np.ndarray, x_ref: np.ndarray, state_weights: np.ndarray,
                    force_weight: float, force_reference: str, extra_diagonal: np.ndarray,
                    extra_linear: np.ndarray, settings: ForceQpSettings) -> ForceQpResult:
    """The QP of `condensed_cost(condensed_prediction(yaws, lever_arms, wrench, contact, dt, mass,
    inertia_B), yaws, contact, dt, x0, x_ref, state_weights, force_weight, force_reference, wrench,
    mass)`, its Hessian's diagonal plus `extra_diagonal` and its linear term plus `extra_linear`
    (n_var each), under `settings`' friction pyramid and normal-force bounds, solved stage-wise (see
    the module). `solved` is False where the method gives up: the dense QP is then the way."""
    f64 = np.float64
    u, status, iterations = _stagewise_solve(
        np.ascontiguousarray(yaws, dtype=f64), np.ascontiguousarray(lever_arms, dtype=f64),
        np.ascontiguousarray(wrench, dtype=f64), np.ascontiguousarray(contact, dtype=np.bool_), float(dt),
        float(mass), np.ascontiguousarray(inertia_B, dtype=f64), np.ascontiguousarray(x0, dtype=f64),
        np.ascontiguousarray(x_ref, dtype=f64), np.ascontiguousarray(state_weights, dtype=f64), float(force_weight),
        FORCE_REFERENCES.index(force_reference), np.ascontiguousarray(extra_diagonal, dtype=f64),
        np.ascontiguousarray(extra_linear, dtype=f64), float(settings.friction), float(settings.fz_min),
        float(settings.fz_max), float(settings.tolerance), int(settings.max_iterations))
    solved = status >= 0 and bool(np.all(np.isfinite(u)))
    return ForceQpResult(u, solved, f"stage-wise: {STATUS[status]}", int(iterations))
