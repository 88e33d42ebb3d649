"""PeriodicForceSource: an external force (and torque) ``d_s + A sin(2 pi f t + phi)`` on the trunk."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import BasicVector, Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain, Sine

from drake_a1.config import DisturbanceConfig, ForceTerm
from drake_a1.srb_model import WRENCH_SIZE
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem
from drake_a1.validation import check_disturbance


def term_value(term: ForceTerm, times: np.ndarray) -> np.ndarray:
    """Scalar value of one term at `times`, N or N·m: its envelope times
    ``offset + amplitude sin(2 pi (f t + r t² / 2) + phase)`` (see `ForceTerm`)."""
    t = np.asarray(times, dtype=float)
    cycles = term.frequency * t + 0.5 * term.frequency_rate * t * t
    value = term.offset + term.amplitude * np.sin(2 * np.pi * cycles + term.phase)
    if not term.timed:
        return value
    envelope = _rise(t - term.start_time, term.ramp_time)
    if term.end_time is not None:
        envelope = envelope * (1.0 - _rise(t - term.end_time, term.ramp_time))
    return envelope * value


def _rise(elapsed: np.ndarray, ramp_time: float) -> np.ndarray:
    """0 before `elapsed` = 0, 1 from `ramp_time` on, a half cosine between (a step if 0)."""
    if ramp_time <= 0.0:
        return (elapsed >= 0.0).astype(float)
    s = np.clip(elapsed / ramp_time, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * s))


class PeriodicForceSource(Diagram):
    """A sum of offset-plus-sinusoid forces and torques applied to the trunk.

    .. pydrake_system::

        name: PeriodicForceSource
        output_ports:
        - applied_generalized_force (with terms, at the trunk origin)
        - applied_spatial_force (with terms, elsewhere on the trunk)
        - wrench
        - wrench_horizon

    Each term is ``offset + amplitude sin(2 pi frequency t + phase)`` along a fixed world
    direction, either a force at `point` on the trunk (trunk frame, m) or a torque; a term may
    also start, stop (with a ramp) and chirp (`ForceTerm`, `term_value`).

    - ``applied_generalized_force`` (the plant's velocities): the wrench as generalized forces, for
      the plant's input of that name. Only when the forces act at the trunk origin (the paper's
      protocol), where the free trunk's six velocities are [w_WB, v_WBo] in W, so that the wrench
      [f, tau] enters as [tau, f] (exactly, whatever the attitude).
    - ``applied_spatial_force``: a list of one ExternallyAppliedSpatialForce, for the plant's input of
      that name. Only when the forces act elsewhere on the trunk (their moment then depends on the
      attitude).
    - ``wrench`` (6): [f (N), tau (N·m)] in W now.
    - ``wrench_horizon`` (N × 6): the same at the middle of each of the N MPC steps that start now,
      in the layout of the MPC's ``disturbance`` port (the oracle's prediction). The torque of the
      force about the CoM (the point is a few cm from it) is not included.

    With no terms there is no plant-facing port, and the other two are zeros.

    Inside, the terms are one Drake `Sine` (each offset a sine of frequency 0 and phase pi/2, whose
    value is exactly 1) into `MatrixGain`s: the plant reads its applied forces at every 1 ms step,
    and these are computed in C++ (a Python output port read at every step cost ~35 µs a step).
    Only ``wrench_horizon`` (read at the MPC's ticks) and ``applied_spatial_force`` are Python.
    Terms that start, stop or chirp are not sinusoids of fixed frequency: with any of them the
    wrench comes from `wrench_at` in a Python system read at every step instead.
    A source of your own for `drake_a1.diagrams.build_quadruped_diagram` needs only ports of these names.
    """

    def __init__(self, config: DisturbanceConfig, plant: MultibodyPlant, trunk_body_index: BodyIndex,
                 horizon: int, mpc_period: float):
        super().__init__()
        check_disturbance(config)
        self._terms = list(config.terms)
        self._point = np.asarray(config.point, dtype=float)
        self._body_index = trunk_body_index
        self._directions = np.zeros((WRENCH_SIZE, len(self._terms)))
        for i, term in enumerate(self._terms):
            start = 0 if term.kind == "force" else 3
            self._directions[start:start + 3, i] = np.asarray(term.direction, dtype=float) / np.linalg.norm(
                term.direction)
        builder = DiagramBuilder()
        horizon_system = builder.AddNamedSystem("wrench_horizon", _WrenchAhead(
            self.wrench_at, (np.arange(horizon) + 0.5) * mpc_period, "wrench_horizon"))
        builder.ExportOutput(horizon_system.get_output_port(), "wrench_horizon")
        if not self._terms:
            zeros = builder.AddNamedSystem("no_wrench", ConstantVectorSource(np.zeros(WRENCH_SIZE)))
            builder.ExportOutput(zeros.get_output_port(), "wrench")
        elif any(term.timed for term in self._terms):
            self._add_timed(builder, plant)
        else:
            self._add_sinusoids(builder, plant)
        builder.BuildInto(self)

    def _add_timed(self, builder: DiagramBuilder, plant: MultibodyPlant) -> None:
        """Terms that start, stop or chirp: the wrench from `wrench_at` (Python, read at every plant
        step), and the plant's input from it."""
        wrench = builder.AddNamedSystem("wrench", _WrenchAhead(self.wrench_at, np.zeros(1), "wrench"))
        builder.ExportOutput(wrench.get_output_port(), "wrench")
        self._add_plant_input(builder, plant, wrench.get_output_port(), wrench.get_output_port(), np.eye(WRENCH_SIZE))

    def _add_sinusoids(self, builder: DiagramBuilder, plant: MultibodyPlant) -> None:
        """The terms' `Sine` and the gains that map them to the wrench and to the plant's input."""
        offsets, amplitudes, omegas, phases, directions = self.sinusoids()
        n = len(offsets)
        sines = builder.AddNamedSystem("sinusoids", Sine(
            np.concatenate([amplitudes, offsets]), np.concatenate([omegas, np.zeros(n)]),
            np.concatenate([phases, np.full(n, math.pi / 2)])))
        to_wrench = np.hstack([directions, directions])
        wrench = builder.AddNamedSystem("wrench", MatrixGain(to_wrench))
        builder.Connect(sines.get_output_port(0), wrench.get_input_port())
        builder.ExportOutput(wrench.get_output_port(), "wrench")
        self._add_plant_input(builder, plant, wrench.get_output_port(), sines.get_output_port(0), to_wrench)

    def _add_plant_input(self, builder: DiagramBuilder, plant: MultibodyPlant, wrench, values,
                         to_wrench: np.ndarray) -> None:
        """The plant-facing port: spatial forces from the `wrench` port when the forces act off the
        trunk origin; else generalized forces in one gain straight from the `values` port (which
        `to_wrench`, 6 × k, maps to the wrench), so that no other system sits on the 1 ms path."""
        if np.any(self._point != 0.0):
            spatial = builder.AddNamedSystem("spatial_force", _SpatialForce(self._body_index, self._point))
            builder.Connect(wrench, spatial.get_input_port())
            builder.ExportOutput(spatial.get_output_port(), "applied_spatial_force")
            return
        start = plant.get_body(self._body_index).floating_velocities_start_in_v()
        wrench_to_generalized = np.zeros((plant.num_velocities(), WRENCH_SIZE))
        wrench_to_generalized[start:start + 3, 3:] = np.eye(3)  # torques on w_WB
        wrench_to_generalized[start + 3:start + 6, :3] = np.eye(3)  # forces on v_WBo
        generalized = builder.AddNamedSystem("generalized_force", MatrixGain(wrench_to_generalized @ to_wrench))
        builder.Connect(values, generalized.get_input_port())
        builder.ExportOutput(generalized.get_output_port(), "applied_generalized_force")

    def get_wrench_output_port(self):
        return self.GetOutputPort("wrench")

    def get_wrench_horizon_output_port(self):
        return self.GetOutputPort("wrench_horizon")

    def body_index(self) -> BodyIndex:
        """The body the forces act on (the trunk)."""
        return self._body_index

    def has_terms(self) -> bool:
        return bool(self._terms)

    def application_point(self) -> np.ndarray:
        """Where the forces act, in the trunk frame, m."""
        return self._point.copy()

    def sinusoids(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The terms as arrays: offsets, amplitudes, angular frequencies ``2 pi f`` (rad/s) and
        phases (n each), and the (6, n) matrix that maps the n term values to the wrench [f, tau] in W."""
        return (np.array([t.offset for t in self._terms], dtype=float),
                np.array([t.amplitude for t in self._terms], dtype=float),
                np.array([2 * math.pi * t.frequency for t in self._terms], dtype=float),
                np.array([t.phase for t in self._terms], dtype=float), self._directions.copy())

    def wrench_at(self, times: np.ndarray) -> np.ndarray:
        """(len(times), 6) applied [f, tau] in W."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        wrench = np.zeros((len(times), WRENCH_SIZE))
        for i, term in enumerate(self._terms):
            wrench += term_value(term, times)[:, None] * self._directions[:, i]
        return wrench


class _WrenchAhead(WitnessFreeLeafSystem):
    """A wrench function of time at fixed offsets from now (len(offsets) × 6, row-major by offset):
    ``wrench`` now (offset 0), ``wrench_horizon`` at the middles of the N MPC steps from now."""

    def __init__(self, wrench_at, offsets: np.ndarray, name: str):
        super().__init__()
        self._wrench_at = wrench_at
        self._offsets = np.asarray(offsets, dtype=float)
        self.DeclareVectorOutputPort(name, len(self._offsets) * WRENCH_SIZE, self._calc,
                                     prerequisites_of_calc={self.time_ticket()})

    def _calc(self, context, output: BasicVector):
        output.SetFromVector(self._wrench_at(context.get_time() + self._offsets).ravel())


class _SpatialForce(WitnessFreeLeafSystem):
    """``applied_spatial_force``: the input wrench [f, tau] (W) at a point of one body, as a list of one
    ExternallyAppliedSpatialForce."""

    def __init__(self, body_index: BodyIndex, p_BoBq_B: np.ndarray):
        super().__init__()
        self._wrench_port = self.DeclareVectorInputPort("wrench", WRENCH_SIZE)
        self._force = ExternallyAppliedSpatialForce()
        self._force.body_index = body_index
        self._force.p_BoBq_B = p_BoBq_B
        self.DeclareAbstractOutputPort("applied_spatial_force",
                                       lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

    def _calc(self, context, output):
        wrench = self._wrench_port.Eval(context)
        self._force.F_Bq_W = SpatialForce(tau=wrench[3:], f=wrench[:3])  # one reused force object
        output.set_value([self._force])
