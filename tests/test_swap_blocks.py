"""Swapping a block through the public API: an MPC, an estimator, a disturbance source of one's own,
connected by port name, run by `run_scenario`; and the errors a block that does not fit gets."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from drake_a1.config import CommandSegment, ForceTerm, Scenario, load_scenario
from drake_a1.diagrams import build_quadruped_diagram
from drake_a1.diagrams.simulation import run_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


class LowPassObserver(LeafSystem):
    """A user's estimator: the force residual m Δv/dt − m g − Σ u through a first-order low-pass,
    held over the horizon (forces only)."""

    def __init__(self, mass: float, period: float, horizon: int, time_constant: float = 0.05):
        super().__init__()
        self._mass, self._period, self._horizon = mass, period, horizon
        self._alpha = period / (time_constant + period)
        self._body = self.DeclareVectorInputPort("body_state", 12)
        self._forces = self.DeclareVectorInputPort("forces", 12)
        # [previous v_com (3), estimate (3), have previous]
        self._state = self.DeclareDiscreteState(7)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("disturbance", 6 * horizon, self._calc)

    def _update(self, context, discrete_state):
        previous = np.array(context.get_discrete_state(self._state).get_value())
        v = np.asarray(self._body.Eval(context))[9:12]
        estimate = previous[3:6]
        if previous[6] > 0.5:
            ground = np.asarray(self._forces.Eval(context)).reshape(4, 3).sum(axis=0)
            residual = self._mass * (v - previous[:3]) / self._period - self._mass * np.array([0, 0, -9.81]) - ground
            estimate = estimate + self._alpha * (residual - estimate)
        discrete_state.get_mutable_vector(self._state).SetFromVector(np.concatenate([v, estimate, [1.0]]))

    def _calc(self, context, output: BasicVector):
        estimate = np.asarray(context.get_discrete_state(self._state).get_value())[3:6]
        output.SetFromVector(np.tile(np.concatenate([estimate, np.zeros(3)]), self._horizon))


class SidePush(LeafSystem):
    """A user's disturbance source: a push of `force` N along world y on the trunk from `start` s."""

    def __init__(self, trunk_index, force: float, start: float, horizon: int, period: float):
        super().__init__()
        self._trunk, self._force, self._start = trunk_index, force, start
        self._offsets = (np.arange(horizon) + 0.5) * period
        self.DeclareAbstractOutputPort("applied_spatial_force",
                                       lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc_push)
        self.DeclareVectorOutputPort("wrench", 6, self._calc_wrench)
        self.DeclareVectorOutputPort("wrench_horizon", 6 * horizon, self._calc_horizon)

    def wrench(self, t) -> np.ndarray:
        return np.array([0.0, self._force if t >= self._start else 0.0, 0.0, 0.0, 0.0, 0.0])

    def _calc_push(self, context, output):
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._trunk
        push.F_Bq_W = SpatialForce(tau=np.zeros(3), f=self.wrench(context.get_time())[:3])
        output.set_value([push])

    def _calc_wrench(self, context, output):
        output.SetFromVector(self.wrench(context.get_time()))

    def _calc_horizon(self, context, output):
        output.SetFromVector(np.concatenate([self.wrench(context.get_time() + dt) for dt in self._offsets]))


def side_push(scenario, plant, model_instance):
    return SidePush(plant.GetBodyByName("trunk", model_instance).index(), 8.0, 1.0, scenario.mpc.horizon,
                    scenario.mpc.period)


def observer(scenario, station):
    return LowPassObserver(station.body.mass, scenario.mpc.period, scenario.mpc.horizon)


def periodic_push_scenario(duration: float = 8.0) -> Scenario:
    scenario = Scenario(duration=duration)
    scenario.command.segments = [CommandSegment(duration=duration, vx=0.3)]
    scenario.disturbance.terms = [ForceTerm(amplitude=15.0, frequency=0.33)]
    return scenario


def test_the_swap_example_runs_and_reports_what_its_block_does_not_offer(tmp_path):
    html = tmp_path / "swap.html"
    output = subprocess.run([sys.executable, str(EXAMPLES / "swap_controller.py"), "--html", str(html)],
                            capture_output=True, text=True, timeout=300)
    assert output.returncode == 0, output.stderr
    assert "no fall" in output.stdout and "MPC update: median n/a" in output.stdout
    height = float(output.stdout.split("mean CoM height: ")[1].split()[0])
    assert abs(height - Scenario().mpc.body_height) < 0.01  # the even split's height PD holds it
    assert html.stat().st_size > 100_000


def test_a_user_mpc_replaces_the_convex_mpc():
    sys.path.insert(0, str(EXAMPLES))
    try:
        from swap_controller import EvenSplitController, even_split
    finally:
        sys.path.remove(str(EXAMPLES))
    scenario = load_scenario(EXAMPLES / "scenarios" / "trot.yaml", "{duration: 4}")
    diagram, handles = build_quadruped_diagram(scenario, mpc=even_split)
    assert isinstance(handles.mpc, EvenSplitController)
    result = run_scenario(scenario, progress_interval=0, mpc=even_split)
    assert not result.summary.fell
    assert result.summary.mpc_failures is None and len(result.mpc_update_times) == 0
    # The leg controller received the user's forces: the stance feet carry the weight between them.
    stance = result.contact > 0.5
    carried = np.array([result.forces[2::3][:, k][stance[:, k]].sum() for k in range(result.forces.shape[1])])
    assert np.median(carried[result.times > 1.0]) == pytest.approx(handles.station.body.mass * 9.81, rel=0.05)


def test_a_user_estimator_feeds_the_mpc():
    scenario = periodic_push_scenario()
    baseline = run_scenario(scenario, progress_interval=0).summary
    observed = run_scenario(scenario, progress_interval=0, estimator=observer)
    assert not observed.summary.fell
    # Measured: 6.32 baseline, 0.65 with the observer; without the estimate reaching the MPC the two
    # would be equal.
    assert observed.summary.mse_vx_x1000 < 0.5 * baseline.mse_vx_x1000
    # The user's estimator logs no parameters; the regressor, in every run, logs its residual.
    assert observed.parameters.size == 0 and observed.residual.shape == (6, len(observed.regressor_times))
    assert len(observed.regressor_update_times) == len(observed.regressor_times)


def test_no_estimator_leaves_the_mpc_without_a_disturbance():
    scenario = periodic_push_scenario(duration=2.0)
    diagram, handles = build_quadruped_diagram(scenario, estimator=lambda scenario, station: None)
    context = diagram.CreateDefaultContext()
    assert handles.estimator is None
    assert not handles.mpc.get_disturbance_input_port().HasValue(handles.mpc.GetMyContextFromRoot(context))


def test_a_user_disturbance_source_pushes_the_robot_and_is_logged():
    scenario = Scenario(duration=3.0, controller="oracle")
    scenario.gait.kind = "stand"
    # The paper's weights, whose weak y position weight lets the push show as a lean (the default
    # all_directions set holds y 10 × stiffer: 1.4 mm).
    scenario.mpc.preset = "paper"
    pushed = run_scenario(scenario, progress_interval=0, disturbance_source=side_push)
    still = run_scenario(Scenario(duration=3.0, gait=scenario.gait, mpc=scenario.mpc), progress_interval=0)
    np.testing.assert_array_equal(pushed.disturbance[1], np.where(pushed.times >= 1.0, 8.0, 0.0))
    # The plant felt it: the CoM leans towards +y (the stance feet do not slide), the unpushed one not.
    lean = pushed.body_state[4, -1] - pushed.body_state[4, 0]
    assert lean > 0.002 and abs(still.body_state[4, -1] - still.body_state[4, 0]) < 0.5 * lean
    # The oracle read the source's own wrench_horizon: the MPC's plan pushes back with −8 N in y.
    late = pushed.times > 2.0
    assert np.mean(pushed.forces[1::3][:, late].sum(axis=0)) == pytest.approx(-8.0, abs=1.5)


def test_the_prebuild_hook_sees_the_builder_and_every_signal():
    seen = {}

    def log_contact(builder, handles):
        seen["logger"] = LogVectorOutput(handles.station.signals["contact"], builder, publish_period=0.026)
        seen["names"] = set(handles.station.signals)

    diagram, _ = build_quadruped_diagram(Scenario(duration=1.0, controller="periodic"), prebuild=log_contact)
    assert {"state", "body_state", "forces", "actuation", "sample", "residual", "disturbance", "parameters", "wrench",
            "command"} <= seen["names"]
    assert seen["logger"] in diagram.GetSystems()


class _Ports(LeafSystem):
    def __init__(self, inputs=(), outputs=()):
        super().__init__()
        for name, size in inputs:
            self.DeclareVectorInputPort(name, size)
        for name, size in outputs:
            self.DeclareVectorOutputPort(name, size, lambda context, output: output.SetFromVector(
                np.zeros(output.size())))


@pytest.mark.parametrize("block, match", [
    (_Ports(inputs=[("body_state", 12), ("imu", 6)], outputs=[("forces", 12)]), "input port 'imu' is not a signal"),
    (_Ports(inputs=[("body_state", 9)], outputs=[("forces", 12)]), "'body_state' has size 9"),
    (_Ports(inputs=[("body_state", 12)], outputs=[("grf", 12)]), "no output port named 'forces'"),
    (_Ports(outputs=[("forces", 12), ("command", 3)]), "'command' is already a signal"),
])
def test_a_block_that_does_not_fit_is_a_clear_error(block, match):
    with pytest.raises(ValueError, match=match):
        build_quadruped_diagram(Scenario(), mpc=lambda scenario, station: block)
