"""PeriodicForceSource: an external force (and torque) ``d_s + A sin(2 pi f t + phi)`` on the trunk.

The source is a LeafSystem whose every port is computed in Python from `wrench_at`: complete on
its own. `PeriodicForceSource.AddToBuilder` adds it to a builder together with the path that the
plant reads at every step: for terms of fixed frequency, one Drake `Sine` into `MatrixGain`s,
computed in C++ (a Python output port read at every plant step costs ~35 µs a step). It returns
the source and the output ports to wire, by name, the compiled ones where there are.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import BasicVector, DiagramBuilder, OutputPort
from pydrake.systems.primitives import MatrixGain, Sine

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


class PeriodicForceSource(WitnessFreeLeafSystem):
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

    Every port is computed in Python from `wrench_at`. In a diagram that reads the plant-facing
    port at every plant step, add the source with `AddToBuilder`, which computes that port (and
    ``wrench``) in compiled systems when the terms allow. A source of your own for
    `drake_a1.diagrams.build_quadruped_diagram` needs only ports of these names.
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
        self._horizon_offsets = (np.arange(horizon) + 0.5) * mpc_period
        self._trunk_velocities_start = plant.get_body(trunk_body_index).floating_velocities_start_in_v()
        self._num_velocities = plant.num_velocities()
        time_only = {self.time_ticket()}
        self.DeclareVectorOutputPort("wrench", WRENCH_SIZE, self._calc_wrench, prerequisites_of_calc=time_only)
        self.DeclareVectorOutputPort("wrench_horizon", horizon * WRENCH_SIZE, self._calc_wrench_horizon,
                                     prerequisites_of_calc=time_only)
        if not self._terms:
            return
        if self.acts_off_origin():
            self._spatial_force = _force_on(trunk_body_index, self._point)
            self.DeclareAbstractOutputPort("applied_spatial_force",
                                           lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                                           self._calc_spatial_force, prerequisites_of_calc=time_only)
        else:
            self.DeclareVectorOutputPort("applied_generalized_force", self._num_velocities,
                                         self._calc_generalized_force, prerequisites_of_calc=time_only)

    @staticmethod
    def AddToBuilder(builder: DiagramBuilder, config: DisturbanceConfig, plant: MultibodyPlant,
                     trunk_body_index: BodyIndex, horizon: int, mpc_period: float,
                     name: str = "periodic_force_source") -> tuple[PeriodicForceSource, dict[str, OutputPort]]:
        """Adds the source (named `name`) and the compiled path of its plant input to `builder`.

        Returns the source and the output ports to connect, by port name (``wrench``,
        ``wrench_horizon``, and ``applied_generalized_force`` or ``applied_spatial_force`` when
        there are terms). With terms of fixed frequency, ``wrench`` and the plant-facing port come
        from one Drake `Sine` (each offset a sine of frequency 0 and phase pi/2, whose value is
        exactly 1) into `MatrixGain`s (named ``<name>_sinusoids``, ``<name>_wrench``,
        ``<name>_generalized_force``; off the trunk origin a Python ``<name>_spatial_force`` turns
        the compiled wrench into spatial forces); ``wrench_horizon``, read at the MPC's ticks only,
        is the source's own. With no terms, or with a term that starts, stops or chirps (not a
        sinusoid of fixed frequency), every port is the source's own.
        """
        source = builder.AddNamedSystem(name, PeriodicForceSource(config, plant, trunk_body_index, horizon,
                                                                  mpc_period))
        ports = {source.get_output_port(i).get_name(): source.get_output_port(i)
                 for i in range(source.num_output_ports())}
        if not source.has_terms() or source.is_timed():
            return source, ports
        offsets, amplitudes, omegas, phases, directions = source.sinusoids()
        n = len(offsets)
        sines = builder.AddNamedSystem(f"{name}_sinusoids", Sine(
            np.concatenate([amplitudes, offsets]), np.concatenate([omegas, np.zeros(n)]),
            np.concatenate([phases, np.full(n, math.pi / 2)])))
        to_wrench = np.hstack([directions, directions])
        wrench = builder.AddNamedSystem(f"{name}_wrench", MatrixGain(to_wrench))
        builder.Connect(sines.get_output_port(0), wrench.get_input_port())
        ports["wrench"] = wrench.get_output_port()
        if source.acts_off_origin():
            spatial = builder.AddNamedSystem(f"{name}_spatial_force", _SpatialForce(trunk_body_index,
                                                                                   source.application_point()))
            builder.Connect(wrench.get_output_port(), spatial.get_input_port())
            ports["applied_spatial_force"] = spatial.get_output_port()
        else:
            # Straight from the sines in one gain, so that no other system sits on the plant's path.
            generalized = builder.AddNamedSystem(f"{name}_generalized_force", MatrixGain(
                source.wrench_to_generalized_force() @ to_wrench))
            builder.Connect(sines.get_output_port(0), generalized.get_input_port())
            ports["applied_generalized_force"] = generalized.get_output_port()
        return source, ports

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

    def is_timed(self) -> bool:
        """Whether a term starts, stops or chirps (the wrench is then no sum of fixed sinusoids)."""
        return any(term.timed for term in self._terms)

    def acts_off_origin(self) -> bool:
        """Whether the forces act away from the trunk origin (then through ``applied_spatial_force``)."""
        return bool(np.any(self._point != 0.0))

    def wrench_to_generalized_force(self) -> np.ndarray:
        """The (num_velocities, 6) matrix that maps a wrench [f, tau] in W at the trunk origin to
        the plant's generalized forces: tau on w_WB, f on v_WBo."""
        start = self._trunk_velocities_start
        matrix = np.zeros((self._num_velocities, WRENCH_SIZE))
        matrix[start:start + 3, 3:] = np.eye(3)
        matrix[start + 3:start + 6, :3] = np.eye(3)
        return matrix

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

    def _calc_wrench(self, context, output: BasicVector):
        output.SetFromVector(self.wrench_at(context.get_time())[0])

    def _calc_wrench_horizon(self, context, output: BasicVector):
        output.SetFromVector(self.wrench_at(context.get_time() + self._horizon_offsets).ravel())

    def _calc_generalized_force(self, context, output: BasicVector):
        wrench = self.wrench_at(context.get_time())[0]
        start = self._trunk_velocities_start
        generalized = output.get_mutable_value()
        generalized[:] = 0.0
        generalized[start:start + 3] = wrench[3:]  # torques on w_WB
        generalized[start + 3:start + 6] = wrench[:3]  # forces on v_WBo

    def _calc_spatial_force(self, context, output):
        _set_spatial_force(self._spatial_force, self.wrench_at(context.get_time())[0], output)


def _force_on(body_index: BodyIndex, p_BoBq_B: np.ndarray) -> ExternallyAppliedSpatialForce:
    """An ExternallyAppliedSpatialForce at `p_BoBq_B` (m, in the body frame) of one body, to be filled."""
    force = ExternallyAppliedSpatialForce()
    force.body_index = body_index
    force.p_BoBq_B = p_BoBq_B
    return force


def _set_spatial_force(force: ExternallyAppliedSpatialForce, wrench: np.ndarray, output) -> None:
    """Sets `output` to [`force`] carrying `wrench` [f, tau] (W); the one force object is reused."""
    force.F_Bq_W = SpatialForce(tau=wrench[3:], f=wrench[:3])
    output.set_value([force])


class _SpatialForce(WitnessFreeLeafSystem):
    """``applied_spatial_force``: the input wrench [f, tau] (W) at a point of one body, as a list of one
    ExternallyAppliedSpatialForce."""

    def __init__(self, body_index: BodyIndex, p_BoBq_B: np.ndarray):
        super().__init__()
        self._wrench_port = self.DeclareVectorInputPort("wrench", WRENCH_SIZE)
        self._force = _force_on(body_index, p_BoBq_B)
        self.DeclareAbstractOutputPort("applied_spatial_force",
                                       lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

    def _calc(self, context, output):
        _set_spatial_force(self._force, self._wrench_port.Eval(context), output)
