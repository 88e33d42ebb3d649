"""The regressor as a system: eq. 10 on synthetic single-rigid-body motion, window, modes, outputs."""

import numpy as np
import pytest

from drake_a1.config import RegressorConfig
from drake_a1.srb_model import discretize
from drake_a1.systems.disturbance_regressor import DisturbanceRegressor

DT = 0.026
H = 16
FEET = np.array([[0.18, -0.13, 0.02], [0.18, 0.13, 0.02], [-0.18, -0.13, 0.02], [-0.18, 0.13, 0.02]])


def wrench_at(t):
    """The true wrench on the robot: fx = -10 + 15 sin(2 pi 0.33 t + 0.7), a constant fy, a torque."""
    return np.array([-10.0 + 15.0 * np.sin(2 * np.pi * 0.33 * t + 0.7), 4.0, 0.0, 0.0, 0.5, 0.0])


def drive(regressor, body, duration, wrench=wrench_at, force_noise=0.0, trace=None):
    """Steps the regressor through `duration` s of SRB motion driven by known forces and `wrench(t)`;
    the forces it is told carry Gaussian noise of `force_noise` N (a noisy residual). Appends each
    tick's parameters (6, 4) to `trace` if given."""
    context = regressor.CreateDefaultContext()
    state = regressor.AllocateDiscreteVariables()
    rng = np.random.default_rng(0)
    x = np.zeros(12)
    x[3:6] = [0.0, 0.0, 0.28]
    forces = np.tile([0.0, 0.0, body.mass * 9.81 / 4], 4)
    residuals = []
    for k in range(int(round(duration / DT))):
        t = k * DT
        context.SetTime(t)
        regressor.get_body_state_input_port().FixValue(context, x)
        regressor.get_foot_positions_input_port().FixValue(context, (FEET + x[3:6] - [0, 0, 0.28]).ravel())
        told = forces + (rng.normal(0, force_noise, 12) if force_noise else 0.0)
        regressor.get_forces_input_port().FixValue(context, told)  # commanded over [t - dt, t]
        regressor.CalcForcedDiscreteVariableUpdate(context, state)
        context.SetDiscreteState(state)
        residuals.append(np.array(regressor.get_residual_output_port().Eval(context)))
        if trace is not None:
            trace.append(np.array(regressor.get_parameters_output_port().Eval(context)).reshape(6, 4))
        # The next interval: new forces, the true wrench in the middle of the step, exact SRB model.
        forces = np.tile([0.0, 0.0, body.mass * 9.81 / 4], 4) + rng.normal(0, 3.0, 12)
        lever = FEET + x[3:6] - [0, 0, 0.28] - x[3:6]
        model = discretize(np.array([x[2]]), lever[None], wrench(t + 0.5 * DT)[None], DT, body.mass,
                           body.inertia)
        x = model.A[0] @ x + model.B[0] @ forces + model.d[0]
    return context, np.array(residuals)


def test_ports_and_no_feedthrough(body):
    regressor = DisturbanceRegressor(RegressorConfig(), "periodic", body, DT, H)
    assert [regressor.get_input_port(i).get_name() for i in range(3)] == ["body_state", "foot_positions", "forces"]
    assert [regressor.get_output_port(i).get_name() for i in range(3)] == ["disturbance", "parameters", "residual"]
    assert not regressor.HasAnyDirectFeedthrough()


def test_residual_recovers_the_wrench_in_newtons(body):
    regressor = DisturbanceRegressor(RegressorConfig(), "static", body, DT, H)
    _, residuals = drive(regressor, body, 2.0)
    truth = np.array([wrench_at((k - 0.5) * DT) for k in range(len(residuals))])
    # From the second tick on (the first has no previous state) eq. 10 is exact on this model.
    np.testing.assert_allclose(residuals[1:], truth[1:], atol=1e-6)
    np.testing.assert_array_equal(residuals[0], 0.0)


def test_periodic_mode_fits_and_predicts_over_the_horizon(body):
    regressor = DisturbanceRegressor(RegressorConfig(), "periodic", body, DT, H)
    context, _ = drive(regressor, body, 12.0)
    parameters = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)
    offset, amplitude, frequency, phase = parameters[0]
    assert frequency == pytest.approx(0.33, rel=1e-3)
    assert amplitude == pytest.approx(15.0, rel=1e-2)
    assert offset == pytest.approx(-10.0, abs=0.1)
    assert np.angle(np.exp(1j * (phase - 0.7))) == pytest.approx(0.0, abs=0.02)
    assert parameters[1, 0] == pytest.approx(4.0, abs=1e-6) and parameters[1, 1] == 0.0  # fy: constant
    prediction = regressor.get_disturbance_output_port().Eval(context).reshape(H, 6)
    times = context.get_time() + (np.arange(H) + 0.5) * DT
    np.testing.assert_allclose(prediction[:, 0], [wrench_at(t)[0] for t in times], atol=0.3)
    np.testing.assert_allclose(prediction[:, 1], 4.0, atol=1e-6)
    np.testing.assert_array_equal(prediction[:, 3:], 0.0)  # torques estimated but not compensated


def test_static_mode_is_the_window_mean_and_the_window_is_bounded(body):
    config = RegressorConfig(window=2.0)
    regressor = DisturbanceRegressor(config, "static", body, DT, H)
    context, residuals = drive(regressor, body, 5.0)
    times, samples = regressor.window_samples(context)
    assert len(samples) == round(2.0 / DT)
    np.testing.assert_allclose(samples, residuals[-len(samples):])
    prediction = regressor.get_disturbance_output_port().Eval(context).reshape(H, 6)
    np.testing.assert_allclose(prediction[:, 0], samples[:, 0].mean())
    torque = DisturbanceRegressor(RegressorConfig(window=2.0, compensate_torque=True), "static", body, DT, H)
    context, _ = drive(torque, body, 3.0)
    assert torque.get_disturbance_output_port().Eval(context).reshape(H, 6)[0, 4] == pytest.approx(0.5, abs=1e-6)


def test_warm_up_outputs_are_zero_then_the_mean(body):
    regressor = DisturbanceRegressor(RegressorConfig(min_fit_duration=3.0), "periodic", body, DT, H)
    context = regressor.CreateDefaultContext()
    np.testing.assert_array_equal(regressor.get_disturbance_output_port().Eval(context), 0.0)
    context, _ = drive(regressor, body, 1.0)
    parameters = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)
    assert parameters[0, 1] == 0.0  # no sinusoid before 3 s of samples
    _, samples = regressor.window_samples(context)
    assert parameters[0, 0] == pytest.approx(samples[:, 0].mean())


def test_mode_none_outputs_zeros_and_non_finite_samples_are_dropped(body):
    regressor = DisturbanceRegressor(RegressorConfig(), "none", body, DT, H)
    context, _ = drive(regressor, body, 1.0)
    np.testing.assert_array_equal(regressor.get_disturbance_output_port().Eval(context), 0.0)
    _, before = regressor.window_samples(context)
    state = regressor.AllocateDiscreteVariables()
    context.SetTime(1.1)
    regressor.get_forces_input_port().FixValue(context, np.full(12, np.nan))
    regressor.CalcForcedDiscreteVariableUpdate(context, state)
    context.SetDiscreteState(state)
    _, after = regressor.window_samples(context)
    assert len(after) == len(before) and np.all(np.isfinite(after))


@pytest.mark.parametrize("changes, match", [({"window": 0.0}, "regressor.window"), ({"window": float("nan")}, "regressor.window"),
                                            ({"residual_weights": [1.0] * 6}, "regressor.residual_weights"),
                                            ({"min_frequency": 3.0}, "regressor.max_frequency"),
                                            ({"adaptive_terms": 3}, "regressor.adaptive_terms"),
                                            ({"change_recent": 10.0}, "regressor.change_recent"),
                                            ({"change_floor": 0.0}, "regressor.change_floor"),
                                            ({"drift_ratio": -1.0}, "regressor.drift_ratio"),
                                            ({"adaptive_torque_f_statistic": -1.0},
                                             "regressor.adaptive_torque_f_statistic"),
                                            ({"adaptive_min_fit_duration": -0.5},
                                             "regressor.adaptive_min_fit_duration"),
                                            ({"adaptive_filter_max_frequency": float("inf")},
                                             "regressor.adaptive_filter_max_frequency"),
                                            ({"adaptive_filter_min_amplitude": -1.0},
                                             "regressor.adaptive_filter_min_amplitude"),
                                            ({"adaptive_stride_profile": [0.0, 1.5, 0.0]},
                                             r"regressor.adaptive_stride_profile\[1\]"),
                                            ({"adaptive_stride_profile": [0.0, 0.1]},
                                             "regressor.adaptive_stride_profile")])
def test_bad_config_is_rejected(body, changes, match):
    with pytest.raises(ValueError, match=match):
        DisturbanceRegressor(RegressorConfig(**changes), "periodic", body, DT, H)
    with pytest.raises(ValueError, match="mode"):
        DisturbanceRegressor(RegressorConfig(), "sinusoidal", body, DT, H)


def test_observer_is_a_first_order_low_pass_of_the_residual_held_over_the_horizon(body):
    config = RegressorConfig(observer_time_constant=0.05)
    regressor = DisturbanceRegressor(config, "observer", body, DT, H)
    context, residuals = drive(regressor, body, 2.0)
    # The recursion e_k = e_{k−1} + a (w*_k − e_{k−1}), a = dt / (tau + dt), from 0 at the first sample.
    gain = DT / (0.05 + DT)
    expected = np.zeros(6)
    for sample in residuals[1:]:
        expected = expected + gain * (sample - expected)
    parameters = np.array(regressor.get_parameters_output_port().Eval(context)).reshape(6, 4)
    np.testing.assert_allclose(parameters[:, 0], expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(parameters[:, 1:], 0.0)  # no sinusoid
    # Held over the horizon, forces only (compensate_torque is off): every step the same estimate.
    horizon = np.array(regressor.get_disturbance_output_port().Eval(context)).reshape(H, 6)
    np.testing.assert_allclose(horizon, np.tile(np.concatenate([expected[:3], np.zeros(3)]), (H, 1)), atol=1e-12)
    # It lags the wrench it follows by about tau, but is close to it: within 1.5 N of the truth here.
    assert abs(expected[0] - wrench_at(2.0 - 0.5 * DT - 0.05)[0]) < 1.5


def test_adaptive_is_the_periodic_fit_when_the_fit_explains_the_residual(body):
    fit = DisturbanceRegressor(RegressorConfig(), "periodic", body, DT, H)
    adaptive = DisturbanceRegressor(RegressorConfig(), "adaptive", body, DT, H)
    (fit_context, _), (context, _) = drive(fit, body, 12.0), drive(adaptive, body, 12.0)
    parameters = adaptive.get_parameters_output_port().Eval(context).reshape(6, 4)
    np.testing.assert_allclose(parameters[:, 1:], fit.get_parameters_output_port().Eval(fit_context).reshape(6, 4)[:, 1:])
    # Nothing left unexplained on this exact model: the observer's part of the offset is ~0.
    np.testing.assert_allclose(parameters[:, 0], fit.get_parameters_output_port().Eval(fit_context).reshape(6, 4)[:, 0],
                               atol=0.05)
    # Forecast over the preview, then held at its last value.
    prediction = adaptive.get_disturbance_output_port().Eval(context).reshape(H, 6)
    preview = int(round(RegressorConfig().adaptive_preview / DT))
    assert 1 < preview < H
    times = context.get_time() + (np.minimum(np.arange(H), preview - 1) + 0.5) * DT
    np.testing.assert_allclose(prediction[:, 0], [wrench_at(t)[0] for t in times], atol=0.3)
    assert np.ptp(prediction[preview - 1:, 0]) == 0.0 and np.ptp(prediction[:preview, 0]) > 0.5
    whole = DisturbanceRegressor(RegressorConfig(adaptive_preview=H * DT), "adaptive", body, DT, H)
    whole_context, _ = drive(whole, body, 12.0)
    np.testing.assert_allclose(whole.get_disturbance_output_port().Eval(whole_context).reshape(H, 6)[:, 0],
                               [wrench_at(t)[0] for t in context.get_time() + (np.arange(H) + 0.5) * DT], atol=0.3)


def stepped(t):
    """`wrench_at` with 8 N more along y from t = 11 s: a change the 10 s window has not caught."""
    return wrench_at(t) + (np.array([0.0, 8.0, 0.0, 0.0, 0.0, 0.0]) if t >= 11.0 else 0.0)


def test_adaptive_follows_what_the_fit_misses_within_a_few_ticks(body):
    for mode, expected in (("periodic", 4.0 + 8.0 * 0.3 / 10.0), ("adaptive", 12.0)):
        regressor = DisturbanceRegressor(RegressorConfig(), mode, body, DT, H)
        context, _ = drive(regressor, body, 11.3, wrench=stepped)
        fy = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)[1, 0]
        # 0.3 s after the step: the window mean has moved by 3 % of it, the adaptive estimate all of it.
        assert fy == pytest.approx(expected, abs=0.5), mode


def test_adaptive_torques_are_the_fit_alone(body):
    # With the torques compensated, their estimate is the periodic fit's, bit for bit (the filter
    # adds only to the forces), while the force the window has not caught up with is followed.
    def stepped_torque(t):
        return stepped(t) + (np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.5]) if t >= 11.0 else 0.0)
    # (The change detection off: it would start the adaptive window over at the step, and the
    # periodic one would not.)
    config = RegressorConfig(compensate_torque=True, change_ratio=0.0)
    offsets = {}
    for mode in ("periodic", "adaptive"):
        regressor = DisturbanceRegressor(config, mode, body, DT, H)
        context, _ = drive(regressor, body, 11.3, wrench=stepped_torque)
        offsets[mode] = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)[:, 0]
    np.testing.assert_array_equal(offsets["adaptive"][3:], offsets["periodic"][3:])
    assert offsets["adaptive"][1] - offsets["periodic"][1] > 6.0


def test_the_threshold_keeps_a_large_change_and_drops_what_is_within_the_noise(body):
    # A noisy residual (3 N on each force told): unshrunk, the filter's part of the offset wanders
    # with the noise; with a threshold of 2 spreads most of that is cut to 0, while the 8 N step
    # along y, far above the spread, still comes through (less the threshold).
    def unexplained(config, duration, wrench=wrench_at):
        regressor = DisturbanceRegressor(config, "adaptive", body, DT, H)
        fit = DisturbanceRegressor(config, "periodic", body, DT, H)
        (context, _), (fit_context, _) = (drive(r, body, duration, wrench=wrench, force_noise=3.0)
                                          for r in (regressor, fit))
        offsets = [r.get_parameters_output_port().Eval(c).reshape(6, 4)[:, 0] for r, c in
                   ((regressor, context), (fit, fit_context))]
        return offsets[0] - offsets[1]
    quiet_free = unexplained(RegressorConfig(), 10.0)
    quiet_cut = unexplained(RegressorConfig(adaptive_threshold=2.0), 10.0)
    print(f"\nunexplained offsets, free {np.round(quiet_free[:3], 3)}, cut {np.round(quiet_cut[:3], 3)}")
    assert np.sum(quiet_cut[:3] == 0.0) >= 2 and np.all(np.abs(quiet_cut[:3]) <= np.abs(quiet_free[:3]) + 1e-12)
    step = unexplained(RegressorConfig(adaptive_threshold=2.0), 11.3, wrench=stepped)
    print(f"8 N step along y, 0.3 s on: {step[1]:.3f} N")
    assert 4.0 < step[1] < 8.5


def test_adaptive_gain_falls_with_the_measured_noise(body):
    # White noise of σ on the residual: a filter of fixed gain a (the observer) passes a spread
    # σ √(a / (2 − a)) ∝ σ; the adaptive one sets its gain ≈ √(drift² dt) / σ from the measured
    # innovation variance, so its spread grows more slowly (∝ √σ).
    config = RegressorConfig()

    def expected(gain, sigma):
        return sigma * np.sqrt(gain / (2.0 - gain))

    spread = {}
    for mode in ("observer", "adaptive"):
        for noise in (3.0, 12.0):
            trace = []
            drive(DisturbanceRegressor(config, mode, body, DT, H), body, 8.0, force_noise=noise, trace=trace)
            spread[mode, noise] = np.std([p[1, 0] for p in trace[-150:]])  # fy: a constant 4 N
    sigma = {noise: 2.0 * noise for noise in (3.0, 12.0)}  # fy's noise: the sum of 4 feet's
    a = DT / (config.observer_time_constant + DT)
    for noise in (3.0, 12.0):
        assert spread["observer", noise] == pytest.approx(expected(a, sigma[noise]), rel=0.25)
    # Four times the noise: four times the observer's spread, at most ~√4 times the adaptive's
    # (less: its innovation variance also holds its own estimation error).
    assert spread["adaptive", 12.0] / spread["adaptive", 3.0] < 2.2
    assert spread["adaptive", 12.0] < 0.5 * spread["observer", 12.0]


def two_frequencies(t):
    """`wrench_at` plus 6 N at 1.0 Hz along x."""
    return wrench_at(t) + np.array([6.0 * np.sin(2 * np.pi * 1.0 * t + 0.2), 0.0, 0.0, 0.0, 0.0, 0.0])


def test_adaptive_fits_a_second_sinusoid_where_two_act(body):
    second = {}
    for mode, config in (("adaptive", RegressorConfig()), ("single", RegressorConfig(adaptive_terms=1)),
                         ("periodic", RegressorConfig())):
        regressor = DisturbanceRegressor(config, "periodic" if mode == "periodic" else "adaptive", body, DT, H)
        context, _ = drive(regressor, body, 12.0, wrench=two_frequencies)
        second[mode] = regressor.get_second_term_output_port().Eval(context).reshape(6, 4)
        if mode == "adaptive":
            first = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)
            prediction = regressor.get_disturbance_output_port().Eval(context).reshape(H, 6)
            now = context.get_time()
    # The 15 N at 0.33 Hz in the first term, the 6 N at 1.0 Hz in the second, nothing on the other axes.
    assert first[0, 1] == pytest.approx(15.0, rel=0.1) and first[0, 2] == pytest.approx(0.33, rel=0.02)
    assert second["adaptive"][0, 1] == pytest.approx(6.0, rel=0.1)
    assert second["adaptive"][0, 2] == pytest.approx(1.0, rel=0.02)
    np.testing.assert_array_equal(second["adaptive"][1:], 0.0)
    np.testing.assert_array_equal(second["single"], 0.0)
    np.testing.assert_array_equal(second["periodic"], 0.0)
    # Both in the forecast (over the preview; later steps hold its last value).
    preview = int(round(RegressorConfig().adaptive_preview / DT))
    times = now + (np.minimum(np.arange(H), preview - 1) + 0.5) * DT
    np.testing.assert_allclose(prediction[:, 0], [two_frequencies(t)[0] for t in times], atol=1.0)


def switched_off(t):
    """15 N at 0.4 Hz along x until t = 11 s, nothing after."""
    return np.array([15.0 * np.sin(2 * np.pi * 0.4 * t) if t < 11.0 else 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_a_change_starts_the_window_over(body):
    config = RegressorConfig()
    windows, amplitudes = {}, {}
    for name, cfg in (("detecting", config), ("not", RegressorConfig(change_ratio=0.0))):
        regressor = DisturbanceRegressor(cfg, "adaptive", body, DT, H)
        trace = []
        context, _ = drive(regressor, body, 13.0, wrench=switched_off, force_noise=1.0, trace=trace)
        windows[name] = regressor.window_samples(context)[0]
        amplitudes[name] = [p[0, 1] for p in trace]
    # Without detection the window spans its 10 s; with it, it started over after the switch-off
    # (within change_keep + change_recent of it) and the sinusoid is gone from the fit within 1.5 s.
    assert windows["not"][-1] - windows["not"][0] > 9.9
    assert windows["detecting"][0] > 11.0 - config.change_keep
    assert windows["detecting"][0] < 11.0 + config.change_recent
    after = int(round(12.5 / DT))
    assert max(amplitudes["detecting"][after:]) == 0.0 and min(amplitudes["not"][after:]) > 5.0
    # Before the switch-off, with the same noise (2 N on fx, about the trot's), nothing was taken for a change.
    assert min(amplitudes["detecting"][int(round(4.0 / DT)):int(round(11.0 / DT))]) > 10.0


def fast_then_stepped(t):
    """12 N at 1.5 Hz along x, and 8 N along y from t = 6 s."""
    return np.array([12.0 * np.sin(2 * np.pi * 1.5 * t), 8.0 if t >= 6.0 else 0.0, 0.0, 0.0, 0.0, 0.0])


def test_adaptive_fits_sooner_than_the_periodic_mode(body):
    # 1.1 s in: past adaptive_min_fit_duration (0.75 s), not min_fit_duration (1.5 s).
    fits = {}
    for mode in ("periodic", "adaptive"):
        regressor = DisturbanceRegressor(RegressorConfig(), mode, body, DT, H)
        context, _ = drive(regressor, body, 1.1, wrench=fast_then_stepped)
        fits[mode] = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)[0]
    assert fits["periodic"][1] == 0.0
    assert fits["adaptive"][1] == pytest.approx(12.0, rel=0.05) and fits["adaptive"][2] == pytest.approx(1.5, abs=0.05)


def test_adaptive_withholds_its_filter_while_a_fast_sinusoid_is_kept(body):
    # The 1.5 Hz sinusoid along x (12 N) is kept, so the filter's term is withheld from every force
    # axis: 0.3 s after the 8 N step along y the estimate of fy is the window mean's
    # (8 N × 0.3 s / 6.3 s), against the whole step with the filter fed. (The change detection
    # off: it would start the window over at the step.)
    offsets = {}
    for name, limit in (("withheld", RegressorConfig().adaptive_filter_max_frequency), ("fed", 100.0)):
        config = RegressorConfig(change_ratio=0.0, adaptive_filter_max_frequency=limit)
        regressor = DisturbanceRegressor(config, "adaptive", body, DT, H)
        context, _ = drive(regressor, body, 6.3, wrench=fast_then_stepped)
        parameters = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)
        assert parameters[0, 1] == pytest.approx(12.0, rel=0.05), name
        offsets[name] = parameters[1, 0]
    assert offsets["withheld"] == pytest.approx(8.0 * 0.3 / 6.3, abs=0.3)
    assert offsets["fed"] == pytest.approx(8.0, abs=0.5)


def test_a_small_fast_sinusoid_withholds_the_filter_on_its_own_axis_only(body):
    # 2 N at 1.5 Hz along y (below adaptive_filter_min_amplitude, 2.5 N; the size of the trot's own
    # sway) and the 8 N step along x at 6 s: the filter still follows the step along x, while along
    # y the offset is the fit's alone.
    def small_fast(t):
        return np.array([8.0 if t >= 6.0 else 0.0, 2.0 * np.sin(2 * np.pi * 1.5 * t), 0.0, 0.0, 0.0, 0.0])
    config = RegressorConfig(change_ratio=0.0)
    regressor = DisturbanceRegressor(config, "adaptive", body, DT, H)
    context, _ = drive(regressor, body, 6.3, wrench=small_fast)
    parameters = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)
    assert 0.0 < parameters[1, 1] < config.adaptive_filter_min_amplitude and parameters[1, 2] >= 0.8
    assert parameters[0, 0] == pytest.approx(8.0, abs=0.5)
    fit = DisturbanceRegressor(config, "periodic", body, DT, H)
    fit_context, _ = drive(fit, body, 6.3, wrench=small_fast)
    assert parameters[1, 0] == pytest.approx(fit.get_parameters_output_port().Eval(fit_context).reshape(6, 4)[1, 0],
                                             abs=1e-9)


def chirp(t):
    """15 N along x, its frequency 0.3 Hz at t = 0 rising by 0.03 Hz/s."""
    return np.array([15.0 * np.sin(2 * np.pi * (0.3 * t + 0.5 * 0.03 * t * t)), 0.0, 0.0, 0.0, 0.0, 0.0])


def test_a_drifting_frequency_is_fitted_from_the_recent_half(body):
    frequencies = {}
    for name, cfg in (("adaptive", RegressorConfig()), ("whole window", RegressorConfig(drift_ratio=0.0))):
        regressor = DisturbanceRegressor(cfg, "adaptive", body, DT, H)
        context, _ = drive(regressor, body, 12.0, wrench=chirp, force_noise=3.0)
        frequencies[name] = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)[0, 2]
    # The instantaneous frequency averaged over the window's recent half (7 – 12 s) is 0.585 Hz, over
    # the whole window (2 – 12 s) 0.51 Hz.
    print(f"\nfitted frequencies {frequencies}")
    assert frequencies["adaptive"] == pytest.approx(0.585, abs=0.03)
    assert frequencies["whole window"] < 0.55


def rolling(t):
    """`wrench_at` plus 2 N·m at 0.4 Hz about x."""
    return wrench_at(t) + np.array([0.0, 0.0, 0.0, 2.0 * np.sin(2 * np.pi * 0.4 * t), 0.0, 0.0])


def test_adaptive_feeds_a_torque_where_its_sinusoid_is_kept(body):
    predictions = {}
    for name, config in (("default", RegressorConfig()), ("off", RegressorConfig(adaptive_torque=False))):
        regressor = DisturbanceRegressor(config, "adaptive", body, DT, H)
        context, _ = drive(regressor, body, 12.0, wrench=rolling)
        predictions[name] = regressor.get_disturbance_output_port().Eval(context).reshape(H, 6)
        now = context.get_time()
    preview = int(round(RegressorConfig().adaptive_preview / DT))
    times = now + (np.minimum(np.arange(H), preview - 1) + 0.5) * DT
    # The roll torque's sinusoid is kept and forecast; the constant 0.5 N·m about y (no sinusoid)
    # and the zero about z are not fed; with adaptive_torque off no torque is.
    np.testing.assert_allclose(predictions["default"][:, 3], [rolling(t)[3] for t in times], atol=0.1)
    np.testing.assert_array_equal(predictions["default"][:, 4:], 0.0)
    np.testing.assert_array_equal(predictions["off"][:, 3:], 0.0)


STRIDE_TICKS = 18  # the trot's 0.468 s cycle in MPC ticks


def stride_locked(t):
    """A 1.5 N square wave along y locked to the stride (as the trot's own sway, one stance pair
    against the other), and a 4 N push along y from t = 10 s."""
    tick = int(np.floor(t / DT + 1e-6))
    sway = 1.5 if tick % STRIDE_TICKS < STRIDE_TICKS // 2 else -1.5
    return np.array([0.0, sway + (4.0 if t >= 10.0 else 0.0), 0.0, 0.0, 0.0, 0.0])


def test_the_stride_profile_keeps_the_filter_off_the_stride_locked_sway(body):
    # The filter's fy term (the fy offset: no sinusoid is fitted, so that the filter alone is seen)
    # swings with the sway when it is fed all of it; with the stride profile learned (gain 0.2 a
    # stride, ~2.3 s) it holds still, and the push that is not locked to the stride still reaches
    # it within 0.5 s.
    config = RegressorConfig(change_ratio=0.0, min_f_statistic=1e12, adaptive_stride_profile=[0.0, 0.2, 0.0])
    spread, after = {}, {}
    for name, stride in (("profile", STRIDE_TICKS * DT), ("none", None)):
        regressor = DisturbanceRegressor(config, "adaptive", body, DT, H, stride_period=stride)
        trace = []
        drive(regressor, body, 10.5, wrench=stride_locked, force_noise=0.2, trace=trace)
        fy = np.array([p[1] for p in trace])
        assert np.all(fy[:, 1] == 0.0), name
        spread[name] = np.std(fy[int(round(7.0 / DT)):int(round(10.0 / DT)), 0])
        after[name] = fy[-1, 0]
    print(f"\nfy offset spread over [7, 10] s {spread}, at 10.5 s {after}")
    assert spread["profile"] < 0.4 * spread["none"]
    # Half a second after the push: the push is in the estimate (were it taken for the stride's
    # pattern, the offset would be its window mean, 0.2 N), the sway's ±1.5 N is not (fed it, 5.5).
    assert after["profile"] == pytest.approx(4.0, abs=1.0)
    assert after["none"] > 5.0
    # Without the stride the config's gains do nothing.
    plain = DisturbanceRegressor(config, "adaptive", body, DT, H)
    default = DisturbanceRegressor(RegressorConfig(change_ratio=0.0, adaptive_stride_profile=[0.0, 0.0, 0.0]),
                                   "adaptive", body, DT, H, stride_period=STRIDE_TICKS * DT)
    ends = [drive(r, body, 3.0, wrench=stride_locked, force_noise=1.0)[0] for r in (plain, default)]
    np.testing.assert_array_equal(plain.get_parameters_output_port().Eval(ends[0]),
                                  default.get_parameters_output_port().Eval(ends[1]))


def test_the_stride_must_be_whole_mpc_periods(body):
    with pytest.raises(ValueError, match="stride_period"):
        DisturbanceRegressor(RegressorConfig(), "adaptive", body, DT, H, stride_period=0.47)
