import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import MatrixGain

from drake_a1.config import DisturbanceConfig, ForceTerm, Scenario
from drake_a1.systems.periodic_force_source import PeriodicForceSource, term_value
from drake_a1.diagrams.station import add_robot_plant

DT, H = 0.026, 16


def source(*terms, point=(0.0, 0.0, 0.0)):
    plant, _, model_instance = add_robot_plant(DiagramBuilder(), Scenario())
    trunk = plant.GetBodyByName("trunk", model_instance)
    return PeriodicForceSource(DisturbanceConfig(terms=list(terms), point=list(point)), plant, trunk.index(), H, DT)


def added(*terms, point=(0.0, 0.0, 0.0)):
    """The source through `AddToBuilder`, alone in a diagram: the diagram, the source and its ports."""
    builder = DiagramBuilder()
    plant, _, model_instance = add_robot_plant(builder, Scenario())
    trunk = plant.GetBodyByName("trunk", model_instance)
    system, ports = PeriodicForceSource.AddToBuilder(builder, DisturbanceConfig(terms=list(terms), point=list(point)),
                                                     plant, trunk.index(), H, DT, name="source")
    return builder.Build(), system, ports


SINUSOIDS = (ForceTerm(offset=-10.0, amplitude=15.0, frequency=0.33, phase=0.7, direction=[2.0, 1.0, 0.0]),
             ForceTerm(offset=3.0, direction=[0.0, 1.0, 1.0]),
             ForceTerm(kind="torque", offset=0.5, amplitude=2.0, frequency=1.3, direction=[0.0, 0.0, -1.0]))
TIMED = ForceTerm(amplitude=4.0, frequency=0.5, frequency_rate=0.2, start_time=0.3, end_time=2.0, ramp_time=0.5)


def test_the_source_is_a_leaf_system():
    assert issubclass(PeriodicForceSource, LeafSystem)


def names(system):
    return [system.get_output_port(i).get_name() for i in range(system.num_output_ports())]


def test_ports_by_where_the_force_acts():
    # The plant-facing port is the one the plant's input of that name takes: generalized forces at
    # the trunk origin (exact there), spatial forces elsewhere, none without terms.
    assert sorted(names(source())) == ["wrench", "wrench_horizon"]
    assert sorted(names(source(ForceTerm(offset=1.0)))) == ["applied_generalized_force", "wrench", "wrench_horizon"]
    assert sorted(names(source(ForceTerm(offset=1.0), point=(0.1, 0.0, 0.0)))) == [
        "applied_spatial_force", "wrench", "wrench_horizon"]


def test_force_and_torque_terms_sum_along_their_directions():
    system = source(ForceTerm(offset=-10.0, amplitude=15.0, frequency=0.33, phase=0.7, direction=[2.0, 0.0, 0.0]),
                    ForceTerm(offset=3.0, direction=[0.0, 1.0, 1.0]),
                    ForceTerm(kind="torque", amplitude=2.0, frequency=1.0, direction=[0.0, 0.0, -1.0]),
                    point=(0.1, 0.0, 0.05))
    context = system.CreateDefaultContext()
    t = 1.7
    context.SetTime(t)
    fx = -10.0 + 15.0 * np.sin(2 * np.pi * 0.33 * t + 0.7)
    tz = -2.0 * np.sin(2 * np.pi * t)
    expected = [fx, 3 / np.sqrt(2), 3 / np.sqrt(2), 0.0, 0.0, tz]
    np.testing.assert_allclose(system.get_wrench_output_port().Eval(context), expected, atol=1e-12)
    (force,) = system.GetOutputPort("applied_spatial_force").Eval(context)
    assert force.body_index == system.body_index()
    np.testing.assert_allclose(force.p_BoBq_B, [0.1, 0.0, 0.05])
    np.testing.assert_allclose(force.F_Bq_W.translational(), expected[:3], atol=1e-12)
    np.testing.assert_allclose(force.F_Bq_W.rotational(), expected[3:], atol=1e-12)
    horizon = system.get_wrench_horizon_output_port().Eval(context).reshape(H, 6)
    np.testing.assert_allclose(horizon, system.wrench_at(t + (np.arange(H) + 0.5) * DT), atol=1e-12)


def test_no_terms_gives_no_force():
    system = source()
    context = system.CreateDefaultContext()
    np.testing.assert_array_equal(system.get_wrench_output_port().Eval(context), 0.0)
    np.testing.assert_array_equal(system.get_wrench_horizon_output_port().Eval(context), 0.0)


@pytest.mark.parametrize("term, field", [
    (ForceTerm(direction=[0.0, 0.0, 0.0]), "direction"), (ForceTerm(kind="moment"), "kind"),
    (ForceTerm(frequency=-1.0), "frequency"), (ForceTerm(amplitude=float("nan")), "amplitude"),
    (ForceTerm(start_time=-1.0), "start_time"), (ForceTerm(start_time=2.0, end_time=2.0), "end_time"),
    (ForceTerm(end_time=float("inf")), "end_time"), (ForceTerm(ramp_time=-0.1), "ramp_time"),
    (ForceTerm(frequency_rate=float("nan")), "frequency_rate")])
def test_bad_terms_are_rejected(term, field):
    with pytest.raises(ValueError, match=rf"disturbance.terms\[0\].{field}"):
        source(term)


@pytest.mark.parametrize("point", [(0.0, 0.0, 0.0), (0.05, 0.0, 0.02)])
@pytest.mark.parametrize("timed", [False, True])
def test_the_plant_receives_the_wrench_of_the_source(point, timed):
    # At the trunk origin the source gives generalized forces (compiled); elsewhere spatial forces.
    # Either way the plant gets the source's wrench, also from terms that start, stop and chirp.
    from drake_a1.diagrams.quadruped import build_quadruped_diagram, set_standing_state

    scenario = Scenario()
    timing = dict(start_time=0.3, end_time=2.0, ramp_time=0.5, frequency_rate=0.2) if timed else {}
    scenario.disturbance = DisturbanceConfig(point=list(point), terms=[
        ForceTerm(offset=-10.0, amplitude=15.0, frequency=0.33, phase=0.7, direction=[1.0, 1.0, 0.0], **timing),
        ForceTerm(kind="torque", offset=0.5, amplitude=2.0, frequency=1.3, direction=[0.0, 0.0, 1.0])])
    diagram, handles = build_quadruped_diagram(scenario)
    context = diagram.CreateDefaultContext()
    set_standing_state(diagram, handles, context)
    plant, source = handles.plant, handles.disturbance_source
    plant_context = plant.GetMyContextFromRoot(context)
    trunk = plant.get_body(source.body_index())
    start = trunk.floating_velocities_start_in_v()
    for t in (0.0, 0.4, 1.7, 2.2, 3.3):
        context.SetTime(t)
        expected = source.wrench_at(t)[0]
        if any(point):
            (force,) = plant.get_applied_spatial_force_input_port().Eval(plant_context)
            np.testing.assert_allclose(force.F_Bq_W.translational(), expected[:3], atol=1e-12)
            np.testing.assert_allclose(force.F_Bq_W.rotational(), expected[3:], atol=1e-12)
            assert not plant.get_applied_generalized_force_input_port().HasValue(plant_context)
        else:
            generalized = plant.get_applied_generalized_force_input_port().Eval(plant_context)
            np.testing.assert_allclose(generalized[start:start + 3], expected[3:], atol=1e-12)
            np.testing.assert_allclose(generalized[start + 3:start + 6], expected[:3], atol=1e-12)
            np.testing.assert_array_equal(np.delete(generalized, np.s_[start:start + 6]), 0.0)
            assert not plant.get_applied_spatial_force_input_port().HasValue(plant_context)


def test_a_term_starts_stops_and_chirps():
    # Before start_time nothing; a half-cosine rise over ramp_time to the full value; a fall over
    # ramp_time from end_time; a step without a ramp.
    term = ForceTerm(offset=2.0, start_time=10.0, end_time=15.0, ramp_time=1.0)
    t = np.array([0.0, 9.99, 10.0, 10.5, 11.0, 14.9, 15.0, 15.5, 16.0, 20.0])
    np.testing.assert_allclose(term_value(term, t), [0, 0, 0, 1, 2, 2, 2, 1, 0, 0], atol=1e-12)
    step = ForceTerm(offset=2.0, start_time=10.0, end_time=15.0)
    np.testing.assert_allclose(term_value(step, t), [0, 0, 2, 2, 2, 2, 0, 0, 0, 0])
    # A chirp from 0.25 Hz at 0.55/30 Hz/s: its instantaneous frequency (the rate of its phase,
    # from the sine and the cosine term) is 0.25 + 0.55/30 t Hz, 0.8 Hz at 30 s.
    rate = 0.55 / 30.0
    sine, cosine = (ForceTerm(amplitude=1.0, frequency=0.25, frequency_rate=rate, phase=phase)
                    for phase in (0.0, np.pi / 2))
    t = np.linspace(0.0, 30.0, 30001)
    phase = np.unwrap(np.arctan2(term_value(sine, t), term_value(cosine, t)))
    frequency = np.gradient(phase, t) / (2 * np.pi)
    # (the ends are one-sided differences, off by rate · Δt / 2 = 9e-6 Hz)
    np.testing.assert_allclose(frequency[[0, 15000, 30000]], [0.25, 0.525, 0.8], atol=2e-5)
    chirp = sine
    # The oracle's horizon follows the same function.
    system = source(term, chirp)
    context = system.CreateDefaultContext()
    context.SetTime(9.9)
    horizon = system.get_wrench_horizon_output_port().Eval(context).reshape(H, 6)
    times = 9.9 + (np.arange(H) + 0.5) * DT
    np.testing.assert_allclose(horizon[:, 0], term_value(term, times) + term_value(chirp, times), atol=1e-12)
    assert term_value(term, times[:1])[0] == 0.0 and term_value(term, times[-1:])[0] > 0.2  # the rise, ahead


def test_a_push_that_starts_later_leaves_the_run_unchanged_until_then():
    from drake_a1.diagrams.simulation import run_scenario

    def run(terms):
        scenario = Scenario(duration=2.0, controller="baseline")
        scenario.gait.kind = "stand"
        scenario.disturbance.terms = terms
        return run_scenario(scenario, progress_interval=0)

    still = run([])
    pushed = run([ForceTerm(offset=8.0, direction=[0.0, 1.0, 0.0], start_time=1.0)])
    before, after = pushed.times < 1.0, pushed.times > 1.2
    np.testing.assert_array_equal(pushed.body_state[:, before], still.body_state[:, before])
    np.testing.assert_array_equal(pushed.disturbance[1], np.where(pushed.times >= 1.0, 8.0, 0.0))
    assert np.max(np.abs(pushed.body_state[10, after] - still.body_state[10, after])) > 1e-3  # vy moved


@pytest.mark.parametrize("point", [(0.0, 0.0, 0.0), (0.05, 0.0, 0.02)])
def test_add_to_builder_computes_the_plant_input_in_compiled_systems(point):
    # Terms of fixed frequency: the wrench and the plant's input from the Sine through MatrixGains
    # (off the trunk origin, the compiled wrench into spatial forces); the horizon is the source's.
    diagram, system, ports = added(*SINUSOIDS, point=point)
    plant_input = "applied_spatial_force" if any(point) else "applied_generalized_force"
    assert sorted(ports) == sorted(["wrench", "wrench_horizon", plant_input])
    assert sorted(names(system)) == sorted(ports)
    assert isinstance(ports["wrench"].get_system(), MatrixGain)
    assert ports["wrench_horizon"].get_system() is system
    assert system.get_name() == "source"
    assert {s.get_name() for s in diagram.GetSystems()} >= {"source", "source_sinusoids", "source_wrench"}
    if any(point):
        assert ports[plant_input].get_system().get_input_port().get_name() == "wrench"
    else:
        assert isinstance(ports[plant_input].get_system(), MatrixGain)


@pytest.mark.parametrize("terms", [(), (TIMED, *SINUSOIDS)])
def test_add_to_builder_without_terms_or_with_timed_ones_gives_the_source_s_own_ports(terms):
    diagram, system, ports = added(*terms)
    assert len(diagram.GetSystems()) == 3  # the plant, the scene graph and the source
    assert sorted(ports) == sorted(names(system))
    assert all(port.get_system() is system for port in ports.values())


@pytest.mark.parametrize("point", [(0.0, 0.0, 0.0), (0.05, 0.0, 0.02)])
def test_the_leaf_system_alone_gives_the_wrench_of_the_compiled_path(point):
    # The same wrench, generalized and spatial forces from Python (`wrench_at`) as from the Sine and
    # gains, up to rounding (the compiled path multiplies 2 pi f by t; `wrench_at`, f by t first).
    diagram, _, ports = added(*SINUSOIDS, point=point)
    alone = source(*SINUSOIDS, point=point)
    context, alone_context = diagram.CreateDefaultContext(), alone.CreateDefaultContext()
    for t in (0.0, 0.4, 1.7, 12.3, 29.9):
        context.SetTime(t)
        alone_context.SetTime(t)
        for name, port in ports.items():
            compiled = port.Eval(port.get_system().GetMyContextFromRoot(context))
            own = alone.GetOutputPort(name).Eval(alone_context)
            if name == "applied_spatial_force":
                ((compiled,), (own,)) = compiled, own
                assert own.body_index == compiled.body_index == alone.body_index()
                np.testing.assert_array_equal(own.p_BoBq_B, compiled.p_BoBq_B)
                compiled, own = compiled.F_Bq_W.get_coeffs(), own.F_Bq_W.get_coeffs()
            np.testing.assert_allclose(own, compiled, rtol=0.0, atol=1e-12, err_msg=f"{name} at {t} s")
        np.testing.assert_allclose(alone.get_wrench_output_port().Eval(alone_context), alone.wrench_at(t)[0],
                                   rtol=0.0, atol=0.0)
