"""The force QP of the convex MPC on a persistent OSQP workspace.

Variables are the forces of the stance feet only (3 each). For a given number of stance
foot-steps the sparsity of the QP never changes (dense Hessian, block-diagonal friction pyramid),
so one OSQP workspace per count is set up once and afterwards only its Hessian values and linear
term are updated, warm-started from the previous plan. A trot has the same count at every tick.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import osqp
from scipy import sparse

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ForceQpSettings:
    friction: float  # pyramid coefficient
    fz_min: float  # N
    fz_max: float  # N
    tolerance: float  # OSQP eps_abs and eps_rel
    max_iterations: int


@dataclass(frozen=True)
class ForceQpResult:
    forces: np.ndarray  # (3 n_stance,) N
    solved: bool
    status: str
    iterations: int


def friction_pyramid(settings: ForceQpSettings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows, lower and upper bounds on one foot's [fx, fy, fz]: |fx|, |fy| ≤ mu fz, fz in bounds."""
    mu = settings.friction
    rows = np.array([[1.0, 0.0, -mu], [1.0, 0.0, mu], [0.0, 1.0, -mu], [0.0, 1.0, mu], [0.0, 0.0, 1.0]])
    lower = np.array([-np.inf, 0.0, -np.inf, 0.0, settings.fz_min])
    upper = np.array([0.0, np.inf, 0.0, np.inf, settings.fz_max])
    return rows, lower, upper


class ForceQp:
    """min ½ uᵀHu + gᵀu subject to the friction pyramid on each stance foot."""

    def __init__(self, settings: ForceQpSettings):
        self._settings = settings
        self._workspaces: dict[int, tuple[osqp.OSQP, tuple[np.ndarray, np.ndarray]]] = {}

    def _workspace(self, n_var: int):
        if n_var not in self._workspaces:
            feet = n_var // 3
            rows, lower, upper = friction_pyramid(self._settings)
            A = sparse.kron(sparse.identity(feet), sparse.csc_matrix(rows), format="csc")
            i, j = np.tril_indices(n_var)  # (i ≥ j), ordered by i: the CSC order of the upper triangle
            P = sparse.csc_matrix((np.ones(len(i)), (j, i)), shape=(n_var, n_var))
            solver = osqp.OSQP()
            solver.setup(P, np.zeros(n_var), A, np.tile(lower, feet), np.tile(upper, feet),
                         verbose=False, eps_abs=self._settings.tolerance, eps_rel=self._settings.tolerance,
                         max_iter=self._settings.max_iterations, polishing=False, warm_starting=True)
            _log.debug("OSQP workspace set up for %d force variables", n_var)
            self._workspaces[n_var] = (solver, (i, j))
        return self._workspaces[n_var]

    def solve(self, hessian: np.ndarray, gradient: np.ndarray, warm_start: np.ndarray | None = None) -> ForceQpResult:
        n_var = len(gradient)
        if n_var == 0:
            return ForceQpResult(np.zeros(0), True, "no variables", 0)
        solver, (i, j) = self._workspace(n_var)
        # The weights make the Hessian tiny (≈ 1e-4); scaling the cost leaves the minimiser unchanged
        # and keeps OSQP's tolerances meaningful.
        scale = 1.0 / max(float(np.mean(np.diag(hessian))), 1e-12)
        solver.update(Px=hessian[i, j] * scale, q=gradient * scale)
        if warm_start is not None:
            solver.warm_start(x=warm_start)
        result = solver.solve(raise_error=False)
        status = str(result.info.status)
        solved = status.lower() == "solved" and np.all(np.isfinite(result.x))
        return ForceQpResult(np.asarray(result.x), solved, status, int(result.info.iter))
