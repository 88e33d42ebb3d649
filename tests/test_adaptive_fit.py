"""The adaptive estimator as a system: the periodic fit plus a Kalman filter of what it leaves, fed
the regressor's samples of synthetic single-rigid-body motion."""

import numpy as np
import pytest

from drake_a1.estimator_config import AdaptiveEstimator, ObserverEstimator, PeriodicEstimator
from drake_a1.systems.adaptive_fit import AdaptiveFit
from drake_a1.systems.disturbance_estimators import LowPassObserver, PeriodicFit
from srb_drive import DT, H, drive, wrench_at


@pytest.mark.parametrize("changes, match", [({"window": 0.0}, "estimator.window"),
                                            ({"min_frequency": 3.0}, "estimator.max_frequency"),
                                            ({"terms": 3}, "estimator.terms"),
                                            ({"change_recent": 10.0}, "estimator.change_recent"),
                                            ({"change_floor": 0.0}, "estimator.change_floor"),
                                            ({"drift_ratio": -1.0}, "estimator.drift_ratio"),
                                            ({"drift": 0.0}, "estimator.drift"),
                                            ({"torque_f_statistic": -1.0}, "estimator.torque_f_statistic"),
                                            ({"min_fit_duration": -0.5}, "estimator.min_fit_duration"),
                                            ({"filter_max_frequency": float("inf")}, "estimator.filter_max_frequency"),
                                            ({"filter_min_amplitude": -1.0}, "estimator.filter_min_amplitude"),
                                            ({"stride_profile": [0.0, 1.5, 0.0]}, r"estimator.stride_profile\[1\]"),
                                            ({"stride_profile": [0.0, 0.1]}, "estimator.stride_profile")])
def test_bad_config_is_rejected(changes, match):
    with pytest.raises(ValueError, match=match):
        AdaptiveFit(AdaptiveEstimator(**changes), DT, H)


def test_adaptive_is_the_periodic_fit_when_the_fit_explains_the_residual(body):
    fit = PeriodicFit(PeriodicEstimator(), DT, H)
    adaptive = AdaptiveFit(AdaptiveEstimator(), DT, H)
    (fit_context, _), (context, _) = drive(fit, body, 12.0), drive(adaptive, body, 12.0)
    parameters = adaptive.get_parameters_output_port().Eval(context).reshape(6, 4)
    np.testing.assert_allclose(parameters[:, 1:], fit.get_parameters_output_port().Eval(fit_context).reshape(6, 4)[:, 1:])
    # Nothing left unexplained on this exact model: the filter's part of the offset is ~0.
    np.testing.assert_allclose(parameters[:, 0], fit.get_parameters_output_port().Eval(fit_context).reshape(6, 4)[:, 0],
                               atol=0.05)
    # Forecast over the preview, then held at its last value.
    prediction = adaptive.get_disturbance_output_port().Eval(context).reshape(H, 6)
    preview = int(round(AdaptiveEstimator().preview / DT))
    assert 1 < preview < H
    times = context.get_time() + (np.minimum(np.arange(H), preview - 1) + 0.5) * DT
    np.testing.assert_allclose(prediction[:, 0], [wrench_at(t)[0] for t in times], atol=0.3)
    assert np.ptp(prediction[preview - 1:, 0]) == 0.0 and np.ptp(prediction[:preview, 0]) > 0.5
    whole = AdaptiveFit(AdaptiveEstimator(preview=H * DT), DT, H)
    whole_context, _ = drive(whole, body, 12.0)
    np.testing.assert_allclose(whole.get_disturbance_output_port().Eval(whole_context).reshape(H, 6)[:, 0],
                               [wrench_at(t)[0] for t in context.get_time() + (np.arange(H) + 0.5) * DT], atol=0.3)


def stepped(t):
    """`wrench_at` with 8 N more along y from t = 11 s: a change the 10 s window has not caught."""
    return wrench_at(t) + (np.array([0.0, 8.0, 0.0, 0.0, 0.0, 0.0]) if t >= 11.0 else 0.0)


def test_adaptive_follows_what_the_fit_misses_within_a_few_ticks(body):
    for mode, expected, estimator in (("periodic", 4.0 + 8.0 * 0.3 / 10.0, PeriodicFit(PeriodicEstimator(), DT, H)),
                                      ("adaptive", 12.0, AdaptiveFit(AdaptiveEstimator(), DT, H))):
        context, _ = drive(estimator, body, 11.3, wrench=stepped)
        fy = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)[1, 0]
        # 0.3 s after the step: the window mean has moved by 3 % of it, the adaptive estimate all of it.
        assert fy == pytest.approx(expected, abs=0.5), mode


def test_adaptive_torques_are_the_fit_alone(body):
    # With the torques compensated, their estimate is the periodic fit's, bit for bit (the filter
    # adds only to the forces), while the force the window has not caught up with is followed.
    def stepped_torque(t):
        return stepped(t) + (np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.5]) if t >= 11.0 else 0.0)
    # (The change detection off: it would start the adaptive window over at the step, and the
    # periodic one would not.)
    estimators = {"periodic": PeriodicFit(PeriodicEstimator(compensate_torque=True), DT, H),
                  "adaptive": AdaptiveFit(AdaptiveEstimator(compensate_torque=True, change_ratio=0.0), DT, H)}
    offsets = {}
    for mode, estimator in estimators.items():
        context, _ = drive(estimator, body, 11.3, wrench=stepped_torque)
        offsets[mode] = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)[:, 0]
    np.testing.assert_array_equal(offsets["adaptive"][3:], offsets["periodic"][3:])
    assert offsets["adaptive"][1] - offsets["periodic"][1] > 6.0


def test_the_threshold_keeps_a_large_change_and_drops_what_is_within_the_noise(body):
    # A noisy residual (3 N on each force told): unshrunk, the filter's part of the offset wanders
    # with the noise; with a threshold of 2 spreads most of that is cut to 0, while the 8 N step
    # along y, far above the spread, still comes through (less the threshold).
    def unexplained(config, duration, wrench=wrench_at):
        adaptive = AdaptiveFit(config, DT, H)
        fit = PeriodicFit(PeriodicEstimator(), DT, H)
        (context, _), (fit_context, _) = (drive(r, body, duration, wrench=wrench, force_noise=3.0)
                                          for r in (adaptive, fit))
        offsets = [r.get_parameters_output_port().Eval(c).reshape(6, 4)[:, 0] for r, c in
                   ((adaptive, context), (fit, fit_context))]
        return offsets[0] - offsets[1]
    quiet_free = unexplained(AdaptiveEstimator(), 10.0)
    quiet_cut = unexplained(AdaptiveEstimator(threshold=2.0), 10.0)
    print(f"\nunexplained offsets, free {np.round(quiet_free[:3], 3)}, cut {np.round(quiet_cut[:3], 3)}")
    assert np.sum(quiet_cut[:3] == 0.0) >= 2 and np.all(np.abs(quiet_cut[:3]) <= np.abs(quiet_free[:3]) + 1e-12)
    step = unexplained(AdaptiveEstimator(threshold=2.0), 11.3, wrench=stepped)
    print(f"8 N step along y, 0.3 s on: {step[1]:.3f} N")
    assert 4.0 < step[1] < 8.5


def test_adaptive_gain_falls_with_the_measured_noise(body):
    # White noise of σ on the residual: a filter of fixed gain a (the observer) passes a spread
    # σ √(a / (2 − a)) ∝ σ; the adaptive one sets its gain ≈ √(drift² dt) / σ from the measured
    # innovation variance, so its spread grows more slowly (∝ √σ).
    def expected(gain, sigma):
        return sigma * np.sqrt(gain / (2.0 - gain))

    spread = {}
    for mode in ("observer", "adaptive"):
        for noise in (3.0, 12.0):
            trace = []
            estimator = (LowPassObserver(ObserverEstimator(), DT, H) if mode == "observer"
                         else AdaptiveFit(AdaptiveEstimator(), DT, H))
            drive(estimator, body, 8.0, force_noise=noise, trace=trace)
            spread[mode, noise] = np.std([p[1, 0] for p in trace[-150:]])  # fy: a constant 4 N
    sigma = {noise: 2.0 * noise for noise in (3.0, 12.0)}  # fy's noise: the sum of 4 feet's
    a = DT / (ObserverEstimator().time_constant + DT)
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
    for mode, config in (("adaptive", AdaptiveEstimator()), ("single", AdaptiveEstimator(terms=1))):
        estimator = AdaptiveFit(config, DT, H)
        context, _ = drive(estimator, body, 12.0, wrench=two_frequencies)
        second[mode] = estimator.get_second_term_output_port().Eval(context).reshape(6, 4)
        if mode == "adaptive":
            first = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)
            prediction = estimator.get_disturbance_output_port().Eval(context).reshape(H, 6)
            now = context.get_time()
    # The 15 N at 0.33 Hz in the first term, the 6 N at 1.0 Hz in the second, nothing on the other axes.
    assert first[0, 1] == pytest.approx(15.0, rel=0.1) and first[0, 2] == pytest.approx(0.33, rel=0.02)
    assert second["adaptive"][0, 1] == pytest.approx(6.0, rel=0.1)
    assert second["adaptive"][0, 2] == pytest.approx(1.0, rel=0.02)
    np.testing.assert_array_equal(second["adaptive"][1:], 0.0)
    np.testing.assert_array_equal(second["single"], 0.0)
    # Both in the forecast (over the preview; later steps hold its last value).
    preview = int(round(AdaptiveEstimator().preview / DT))
    times = now + (np.minimum(np.arange(H), preview - 1) + 0.5) * DT
    np.testing.assert_allclose(prediction[:, 0], [two_frequencies(t)[0] for t in times], atol=1.0)


def switched_off(t):
    """15 N at 0.4 Hz along x until t = 11 s, nothing after."""
    return np.array([15.0 * np.sin(2 * np.pi * 0.4 * t) if t < 11.0 else 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_a_change_starts_the_window_over(body):
    config = AdaptiveEstimator()
    windows, amplitudes = {}, {}
    for name, cfg in (("detecting", config), ("not", AdaptiveEstimator(change_ratio=0.0))):
        estimator = AdaptiveFit(cfg, DT, H)
        trace = []
        context, _ = drive(estimator, body, 13.0, wrench=switched_off, force_noise=1.0, trace=trace)
        windows[name] = estimator.window_samples(context)[0]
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


def test_adaptive_fits_sooner_than_the_periodic_fit(body):
    # 1.1 s in: past the adaptive default min_fit_duration (0.75 s), not the periodic one (1.5 s).
    fits = {}
    for mode, estimator in (("periodic", PeriodicFit(PeriodicEstimator(), DT, H)),
                            ("adaptive", AdaptiveFit(AdaptiveEstimator(), DT, H))):
        context, _ = drive(estimator, body, 1.1, wrench=fast_then_stepped)
        fits[mode] = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)[0]
    assert fits["periodic"][1] == 0.0
    assert fits["adaptive"][1] == pytest.approx(12.0, rel=0.05) and fits["adaptive"][2] == pytest.approx(1.5, abs=0.05)


def test_adaptive_withholds_its_filter_while_a_fast_sinusoid_is_kept(body):
    # The 1.5 Hz sinusoid along x (12 N) is kept, so the filter's term is withheld from every force
    # axis: 0.3 s after the 8 N step along y the estimate of fy is the window mean's
    # (8 N × 0.3 s / 6.3 s), against the whole step with the filter fed. (The change detection
    # off: it would start the window over at the step.)
    offsets = {}
    for name, limit in (("withheld", AdaptiveEstimator().filter_max_frequency), ("fed", 100.0)):
        estimator = AdaptiveFit(AdaptiveEstimator(change_ratio=0.0, filter_max_frequency=limit), DT, H)
        context, _ = drive(estimator, body, 6.3, wrench=fast_then_stepped)
        parameters = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)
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
    config = AdaptiveEstimator(change_ratio=0.0)
    estimator = AdaptiveFit(config, DT, H)
    context, _ = drive(estimator, body, 6.3, wrench=small_fast)
    parameters = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)
    assert 0.0 < parameters[1, 1] < config.filter_min_amplitude and parameters[1, 2] >= 0.8
    assert parameters[0, 0] == pytest.approx(8.0, abs=0.5)
    fit = PeriodicFit(PeriodicEstimator(), DT, H)
    fit_context, _ = drive(fit, body, 6.3, wrench=small_fast)
    assert parameters[1, 0] == pytest.approx(fit.get_parameters_output_port().Eval(fit_context).reshape(6, 4)[1, 0],
                                             abs=1e-9)


def chirp(t):
    """15 N along x, its frequency 0.3 Hz at t = 0 rising by 0.03 Hz/s."""
    return np.array([15.0 * np.sin(2 * np.pi * (0.3 * t + 0.5 * 0.03 * t * t)), 0.0, 0.0, 0.0, 0.0, 0.0])


def test_a_drifting_frequency_is_fitted_from_the_recent_half(body):
    frequencies = {}
    for name, cfg in (("adaptive", AdaptiveEstimator()), ("whole window", AdaptiveEstimator(drift_ratio=0.0))):
        estimator = AdaptiveFit(cfg, DT, H)
        context, _ = drive(estimator, body, 12.0, wrench=chirp, force_noise=3.0)
        frequencies[name] = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)[0, 2]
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
    for name, config in (("default", AdaptiveEstimator()), ("off", AdaptiveEstimator(fit_torque=False))):
        estimator = AdaptiveFit(config, DT, H)
        context, _ = drive(estimator, body, 12.0, wrench=rolling)
        predictions[name] = estimator.get_disturbance_output_port().Eval(context).reshape(H, 6)
        now = context.get_time()
    preview = int(round(AdaptiveEstimator().preview / DT))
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
    config = AdaptiveEstimator(change_ratio=0.0, min_f_statistic=1e12, stride_profile=[0.0, 0.2, 0.0],
                               stride_notch=False)
    spread, after = {}, {}
    for name, stride in (("profile", STRIDE_TICKS * DT), ("none", None)):
        estimator = AdaptiveFit(config, DT, H, stride_period=stride)
        trace = []
        drive(estimator, body, 10.5, wrench=stride_locked, force_noise=0.2, trace=trace)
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
    plain = AdaptiveFit(config, DT, H)
    default = AdaptiveFit(AdaptiveEstimator(change_ratio=0.0, stride_profile=[0.0, 0.0, 0.0], stride_notch=False),
                          DT, H, stride_period=STRIDE_TICKS * DT)
    ends = [drive(r, body, 3.0, wrench=stride_locked, force_noise=1.0)[0] for r in (plain, default)]
    np.testing.assert_array_equal(plain.get_parameters_output_port().Eval(ends[0]),
                                  default.get_parameters_output_port().Eval(ends[1]))


def test_the_stride_notch_feeds_the_push_and_not_the_stride_locked_sway(body):
    # The fy offset fed (no sinusoid fitted, so that the filter alone is seen): fed the filter's
    # estimate as it is, it swings with the ±1.5 N sway; averaged over the stride it holds still,
    # and the 4 N push from 10 s, not locked to the stride, is in it whole a stride later.
    config = AdaptiveEstimator(change_ratio=0.0, min_f_statistic=1e12)
    fed = {}
    for name, notch in (("notch", True), ("none", False)):
        config.stride_notch = notch
        estimator = AdaptiveFit(config, DT, H, stride_period=STRIDE_TICKS * DT)
        trace = []
        drive(estimator, body, 11.0, wrench=stride_locked, force_noise=0.2, trace=trace)
        fed[name] = np.array([p[1, 0] for p in trace])
    quiet = slice(int(round(7.0 / DT)), int(round(10.0 / DT)))
    spread = {name: float(np.std(offset[quiet])) for name, offset in fed.items()}
    stride_after = int(round(10.0 / DT)) + STRIDE_TICKS + 2
    print(f"\nfy fed, spread over [7, 10] s {spread}, a stride after the push "
          f"{ {name: round(float(offset[stride_after]), 2) for name, offset in fed.items()} }")
    assert spread["notch"] < 0.2 * spread["none"]
    assert fed["notch"][stride_after] == pytest.approx(4.0, abs=0.5)
    # Before the push the fed term is the sway's mean, 0, within the filter's noise.
    assert abs(np.mean(fed["notch"][quiet])) < 0.3
    # Without the stride (standing) there is no notch.
    plain, given = (AdaptiveFit(AdaptiveEstimator(change_ratio=0.0, min_f_statistic=1e12, stride_notch=notch), DT, H)
                    for notch in (False, True))
    ends = [drive(r, body, 3.0, wrench=stride_locked, force_noise=1.0)[0] for r in (plain, given)]
    np.testing.assert_array_equal(plain.get_parameters_output_port().Eval(ends[0]),
                                  given.get_parameters_output_port().Eval(ends[1]))


def test_the_stride_must_be_whole_mpc_periods(body):
    with pytest.raises(ValueError, match="stride_period"):
        AdaptiveFit(AdaptiveEstimator(), DT, H, stride_period=0.47)
