"""PeriodicForceSource: an external force (and torque) ``d_s + A sin(2 pi f t + phi)`` on the trunk."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import BasicVector

from drake_a1.config import DisturbanceConfig, ForceTerm
from drake_a1.systems.leaf_system import WitnessFreeLeafSystem

WRENCH_SIZE = 6
TERM_KINDS = ("force", "torque")


def _unit(direction, what: str) -> np.ndarray:
    direction = np.asarray(direction, dtype=float)
    norm = np.linalg.norm(direction) if direction.shape == (3,) else 0.0
    if not np.isfinite(norm) or norm < 1e-9:
        raise ValueError(f"{what}.direction = {list(direction)} must be a finite 3-vector of non-zero length")
    return direction / norm


def term_value(term: ForceTerm, times: np.ndarray) -> np.ndarray:
    """Scalar value of one term at `times`, N or N·m."""
    return term.offset + term.amplitude * np.sin(2 * np.pi * term.frequency * np.asarray(times) + term.phase)


class PeriodicForceSource(WitnessFreeLeafSystem):
    """A sum of offset-plus-sinusoid forces and torques applied to the trunk.

    .. pydrake_system::

        name: PeriodicForceSource
        output_ports:
        - spatial_forces
        - wrench
        - wrench_horizon

    Each term is ``offset + amplitude sin(2 pi frequency t + phase)`` along a fixed world
    direction, either a force at `point` on the trunk (trunk frame, m) or a torque.

    - ``spatial_forces``: list of one ExternallyAppliedSpatialForce for the plant's
      ``applied_spatial_force`` input.
    - ``wrench`` (6): [f (N), tau (N·m)] in W now.
    - ``wrench_horizon`` (N × 6): the same at the middle of each of the N MPC steps that start now,
      in the layout of the MPC's ``disturbance`` port (the oracle's prediction). The torque of the
      force about the CoM (the point is a few cm from it) is not included.
    """

    def __init__(self, config: DisturbanceConfig, trunk_body_index, horizon: int, mpc_period: float):
        super().__init__()
        for i, term in enumerate(config.terms):
            what = f"disturbance.terms[{i}]"
            if term.kind not in TERM_KINDS:
                raise ValueError(f"{what}.kind = {term.kind!r} is not one of {TERM_KINDS}")
            if not (np.isfinite(term.frequency) and term.frequency >= 0):
                raise ValueError(f"{what}.frequency = {term.frequency} must be a finite number ≥ 0 (Hz)")
            for name in ("offset", "amplitude", "phase"):
                if not np.isfinite(getattr(term, name)):
                    raise ValueError(f"{what}.{name} = {getattr(term, name)} must be finite")
        self._terms = list(config.terms)
        self._axes = [(_unit(t.direction, f"disturbance.terms[{i}]"), 0 if t.kind == "force" else 3)
                      for i, t in enumerate(self._terms)]
        self._point = np.asarray(config.point, dtype=float)
        self._body_index = trunk_body_index
        self._force = ExternallyAppliedSpatialForce()
        self._force.body_index = trunk_body_index
        self._force.p_BoBq_B = self._point
        self._force_list = [self._force]
        self._horizon = horizon
        self._mpc_period = mpc_period
        time_only = {self.time_ticket()}
        self._forces_port = self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_spatial_forces, prerequisites_of_calc=time_only)
        self._wrench_port = self.DeclareVectorOutputPort(
            "wrench", WRENCH_SIZE, self._calc_wrench, prerequisites_of_calc=time_only)
        self._horizon_port = self.DeclareVectorOutputPort(
            "wrench_horizon", horizon * WRENCH_SIZE, self._calc_wrench_horizon, prerequisites_of_calc=time_only)

    def get_spatial_forces_output_port(self):
        return self._forces_port

    def get_wrench_output_port(self):
        return self._wrench_port

    def get_wrench_horizon_output_port(self):
        return self._horizon_port

    def body_index(self):
        """The body the forces act on (the trunk)."""
        return self._body_index

    def has_terms(self) -> bool:
        return bool(self._terms)

    def application_point(self) -> np.ndarray:
        """Where the forces act, in the trunk frame, m."""
        return self._point.copy()

    def sinusoids(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The terms as arrays, for a compiled copy of this source (see `diagrams.quadruped`):
        offsets, amplitudes, angular frequencies ``2 pi f`` (rad/s) and phases (n each), and the
        (6, n) matrix that maps the n term values to the wrench [f, tau] in W."""
        directions = np.zeros((WRENCH_SIZE, len(self._terms)))
        for i, (axis, start) in enumerate(self._axes):
            directions[start:start + 3, i] = axis
        return (np.array([t.offset for t in self._terms], dtype=float),
                np.array([t.amplitude for t in self._terms], dtype=float),
                np.array([2 * math.pi * t.frequency for t in self._terms], dtype=float),
                np.array([t.phase for t in self._terms], dtype=float), directions)

    def wrench_at(self, times: np.ndarray) -> np.ndarray:
        """(len(times), 6) applied [f, tau] in W."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        wrench = np.zeros((len(times), WRENCH_SIZE))
        for term, (axis, start) in zip(self._terms, self._axes):
            wrench[:, start:start + 3] += term_value(term, times)[:, None] * axis
        return wrench

    def _calc_spatial_forces(self, context, output):
        # With no terms the list stays empty.
        if not self._terms:
            output.set_value([])
            return
        # One reused force object. At the trunk origin the diagram applies a compiled copy of the
        # terms instead (`diagrams.quadruped.connect_disturbance`), so this is not the 1 kHz path.
        wrench = self.wrench_at(context.get_time())[0]
        self._force.F_Bq_W = SpatialForce(tau=wrench[3:], f=wrench[:3])
        output.set_value(self._force_list)

    def _calc_wrench(self, context, output: BasicVector):
        output.SetFromVector(self.wrench_at(context.get_time())[0])

    def _calc_wrench_horizon(self, context, output: BasicVector):
        times = context.get_time() + (np.arange(self._horizon) + 0.5) * self._mpc_period
        output.SetFromVector(self.wrench_at(times).ravel())
