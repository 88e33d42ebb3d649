"""The disturbance estimation's configs: the residual (paper eq. 10) and one dataclass per estimator.

A `Scenario` carries a `ResidualConfig` in ``residual`` and, in ``estimator``, the config of the
estimator its controller selects, chosen in YAML by its tag (``estimator: !AdaptiveEstimator
{drift: 5}``); None means that controller's defaults. `estimator_config` returns the config in
force, `with_controller` sets the controller of a scenario and keeps only an estimator config of its
kind. Every field carries its unit and range (checked in `drake_a1.validation`).
"""

import copy
from dataclasses import dataclass, field
from typing import Optional, Union


# Where the regressor's ground forces come from (`ResidualConfig.ground_forces`).
GROUND_FORCES = ("commanded", "legs")


@dataclass
class ResidualConfig:
    """The residual of the MPC's model, w* (paper eq. 10; `DisturbanceRegressor`)."""

    # Diagonal of S, the weight of each state row in the residual least squares (roll pitch yaw x y
    # z wx wy wz vx vy vz; unitless, ≥ 0, one at least > 0). The default: the rows the wrench drives
    # directly (w and v), as the paper's Q_d.
    weights: list[float] = field(
        default_factory=lambda: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    # The model's ground forces: "legs", those the feet exerted, from the legs' dynamics and the
    # torques applied (`drake_a1.leg_dynamics`), or "commanded", the MPC's (the paper's eq. 10);
    # see docs/method.md, "The residual".
    ground_forces: str = "legs"


@dataclass
class StaticEstimator:
    """Controller "static": the mean of the window of residual samples (`WindowMean`)."""

    # Length of the window of residual samples, s (> 0).
    window: float = 10.0
    # Feed the mean torques to the MPC too (False: forces only).
    compensate_torque: bool = False


@dataclass
class PeriodicEstimator:
    """Controller "periodic": an offset-plus-sinusoid fit of the window per axis (`PeriodicFit`)."""

    # Length of the window of residual samples, s (> 0).
    window: float = 10.0
    # Samples needed before a sinusoid is fitted, s of window (≥ 0); before that the window mean.
    min_fit_duration: float = 1.5
    # Band searched for the frequency, Hz (0 ≤ min < max, max below the MPC's Nyquist rate).
    min_frequency: float = 0.1
    max_frequency: float = 2.0
    # F statistic a sinusoid must reach to be kept (≥ 0; noise alone stays below ~10).
    min_f_statistic: float = 25.0
    # Fit the torques too and feed them to the MPC (False: forces only).
    compensate_torque: bool = False


@dataclass
class ObserverEstimator:
    """Controller "observer": each residual sample through a first-order low-pass, held over the
    horizon (`LowPassObserver`)."""

    # Time constant of the low-pass, s (> 0).
    time_constant: float = 0.026
    # Feed the low-passed torques to the MPC too (False: forces only).
    compensate_torque: bool = False


@dataclass
class AdaptiveEstimator:
    """Controller "adaptive": the periodic fit (up to two sinusoids, restarted after an abrupt change)
    plus a noise-aware Kalman filter of what it does not explain (`AdaptiveFit`)."""

    # Length of the window of residual samples, s (> 0).
    window: float = 10.0
    # Samples needed before a sinusoid is fitted, s of window (≥ 0); before that the window mean.
    min_fit_duration: float = 0.75
    # Band searched for the frequency, Hz (0 ≤ min < max, max below the MPC's Nyquist rate); its
    # low end is raised to the frequency of which half a period fits in the window.
    min_frequency: float = 0.1
    max_frequency: float = 2.0
    # F statistic a force axis's sinusoid must reach to be kept (≥ 0; noise alone stays below ~10).
    min_f_statistic: float = 25.0
    # Feed every estimated torque to the MPC (False: only where fit_torque keeps a sinusoid).
    compensate_torque: bool = False
    # Fit the torques, and feed a torque axis to the MPC where its sinusoid is kept.
    fit_torque: bool = True
    # F statistic a torque axis's sinusoid must reach to be kept (≥ 0).
    torque_f_statistic: float = 15.0
    # Rate at which the unexplained wrench is assumed to wander, N/√s (N·m/√s for torques; > 0).
    drift: float = 10.0
    # Time constant of the running average of the filter's innovation variance, s (> 0).
    noise_time_constant: float = 2.0
    # How far ahead the fit's sinusoid is forecast, s (≥ 0; whole MPC steps, at least one); the
    # horizon's later steps hold the forecast's last value.
    preview: float = 0.156
    # The filter's term is shrunk towards 0 by this many times its spread under noise alone
    # (unitless, ≥ 0; 0: unshrunk).
    threshold: float = 0.0
    # The filter's term is withheld from a force axis whose sinusoid is of this frequency or above,
    # Hz (≥ 0), and from all three forces where that sinusoid is of filter_min_amplitude, N (≥ 0).
    filter_max_frequency: float = 0.8
    filter_min_amplitude: float = 2.5
    # Per force axis (fx fy fz), the gain per stride, in [0, 1], with which the filter's mean input
    # at each tick of the stride is learned and taken out of it (0: off; needs the trot's stride).
    stride_profile: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Feed the MPC the filter's term averaged over the last gait cycle (a notch at the stride
    # frequency and each of its harmonics, where the term holds the gait's own mismatch; needs the
    # gait's stride: none standing, none across a gait switch). docs/method.md: what it trades.
    stride_notch: bool = True
    # Test a sinusoid's significance on the window's means over blocks of a third of the shortest
    # period searched (in band), not on the samples, whose variance holds the noise far above it.
    in_band_significance: bool = True
    # Sinusoids per axis: 1 or 2 (the second fitted to what the first leaves, where it is kept).
    terms: int = 2
    # An abrupt change on a force axis: the mean square of the fit's residual over the last
    # change_recent s (> 0, below window) over change_ratio (≥ 0; 0: off) times that over the rest,
    # floored at change_floor², N (> 0); the window then keeps its last change_keep s (> 0).
    change_ratio: float = 6.0
    change_recent: float = 0.5
    change_floor: float = 2.0
    change_keep: float = 1.0
    # No second change is declared within this time of one, s (≥ 0).
    change_hold: float = 1.0
    # A force axis whose whole-window fit leaves this many times the residual of a fit of the
    # window's recent half takes the recent half's fit (unitless, ≥ 0; 0: off).
    drift_ratio: float = 1.3


EstimatorConfig = Union[StaticEstimator, PeriodicEstimator, ObserverEstimator, AdaptiveEstimator]
# The controllers that have an estimator, and the type of its config. (baseline and oracle have none.)
ESTIMATOR_CONFIGS = {"static": StaticEstimator, "periodic": PeriodicEstimator, "observer": ObserverEstimator,
                     "adaptive": AdaptiveEstimator}
# The controllers whose estimator fits sinusoids (`drake_a1.periodic_fit`).
FITTING_CONTROLLERS = ("periodic", "adaptive")


def controller_of(config) -> Optional[str]:
    """The controller whose estimator `config` configures (None for anything else)."""
    for name, kind in ESTIMATOR_CONFIGS.items():
        if type(config) is kind:
            return name
    return None


def estimator_config(scenario) -> Optional[EstimatorConfig]:
    """The estimator config in force in `scenario`: its ``estimator`` if of its controller's kind,
    else that controller's defaults; None for a controller without an estimator."""
    kind = ESTIMATOR_CONFIGS.get(scenario.controller)
    if kind is None:
        return None
    return scenario.estimator if type(scenario.estimator) is kind else kind()


def with_controller(scenario, controller: str):
    """A copy of `scenario` with `controller`, its estimator config dropped if of another kind."""
    changed = copy.deepcopy(scenario)
    changed.controller = controller
    if changed.estimator is not None and controller_of(changed.estimator) != controller:
        changed.estimator = None
    return changed
