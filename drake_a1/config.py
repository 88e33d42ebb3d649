"""Configuration dataclasses: one per system, grouped in a `Scenario`.

Every field carries its unit. A `Scenario` loads from YAML with pydrake's `yaml_load_typed`, which
rejects unknown keys; `load_scenario` also applies a text override such as
``"{mpc: {horizon: 10}}"``.
"""


import copy
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from drake_a1.mpc_cost import FORCE_REFERENCES  # noqa: F401  (checked in validation, defined with the cost)

# The allowed values of the string fields below (checked in `drake_a1.validation`).
GAIT_KINDS = ("trot", "stand")
SOLVERS = ("daqp", "osqp")
TERM_KINDS = ("force", "torque")
CONTROLLERS = ("baseline", "static", "periodic", "oracle", "observer", "adaptive")

# The MPC's named weight sets (`MpcConfig.preset`): state weights (roll pitch yaw x y z wx wy wz
# vx vy vz) and the weight on the change of the stance forces from one tick to the next.
@dataclass(frozen=True)
class WeightPreset:
    state_weights: tuple[float, ...]
    force_rate_weight: float  # 1/N²
    force_reference: str  # what the force weight pulls the forces towards (`MpcConfig.force_reference`)


WEIGHT_PRESETS = {
    # For pushes and commands in every direction; the default. x and y weighed alike, roll and pitch
    # 1.0, a force-rate weight that damps the stand's roll mode, the forces pulled towards
    # equilibrium (docs/method.md, "The MPC's weights").
    "all_directions": WeightPreset((1.0, 1.0, 10.0, 20.0, 20.0, 50.0, 0.0, 0.0, 0.3, 2.0, 2.0, 0.1), 1e-5, "equilibrium"),
    # The paper code's reference set, tuned for pushes and commands along x; Table 1's.
    "paper": WeightPreset((0.25, 0.25, 10.0, 10.0, 2.0, 50.0, 0.0, 0.0, 0.3, 0.2, 0.2, 0.1), 0.0, "zero"),
}


@dataclass
class GaitConfig:
    """The contact schedule. Every switch falls on an MPC tick (see `GaitScheduler`)."""

    # "trot" (diagonal pairs) or "stand" (all four feet down).
    kind: str = "trot"
    # Gait cycle, s. Must be a whole number of MPC periods (0.468 s = 18 × 0.026 s).
    period: float = 0.468
    # Fraction of the cycle each foot is on the ground, in (0, 1).
    duty: float = 0.5
    # Each leg's touchdown (start of stance) as a fraction of the cycle, in `LEGS` order
    # (FR FL RR RL); the default pairs FR+RL against FL+RR.
    phase_offsets: list[float] = field(default_factory=lambda: [0.0, 0.5, 0.5, 0.0])
    # Time standing on four feet before the gait starts, s (rounded to whole MPC periods).
    start_time: float = 0.26


@dataclass
class CommandSegment:
    """One piece of the piecewise-constant velocity command, in the robot's heading (yaw) frame."""

    # Length of the segment, s.
    duration: float = 10.0
    # Forward velocity, m/s.
    vx: float = 0.0
    # Lateral velocity (positive to the left), m/s.
    vy: float = 0.0
    # Yaw rate, rad/s.
    yaw_rate: float = 0.0


@dataclass
class CommandConfig:
    """The velocity command: segments joined by a rate limiter."""

    # Segments played one after another; the last one holds after its end.
    segments: list[CommandSegment] = field(default_factory=lambda: [CommandSegment()])
    # Rate limit on vx and vy, m/s².
    max_acceleration: float = 1.0
    # Rate limit on the yaw rate, rad/s².
    max_yaw_acceleration: float = 2.0


@dataclass
class MpcConfig:
    """The convex single-rigid-body MPC (paper eqs. 5–8, 11)."""

    # Number of prediction steps.
    horizon: int = 16
    # Prediction step and re-solve period, s. A whole number of leg-control periods.
    period: float = 0.026
    # Commanded height of the whole-robot centre of mass above the ground, m.
    body_height: float = 0.28
    # The named weight set (`WEIGHT_PRESETS`): "all_directions" or "paper" (`drake-a1 table1`
    # uses it); it supplies the weights below that are left empty or None.
    preset: str = "all_directions"
    # Weights on the state error, in the order roll pitch yaw x y z wx wy wz vx vy vz
    # (units 1/rad², 1/m², 1/(rad/s)², 1/(m/s)²). Empty: the preset's (`resolved_state_weights`).
    state_weights: list[float] = field(default_factory=list)
    # Weight on every ground-reaction force component, 1/N². Reference: 4e-5.
    force_weight: float = 4e-5
    # What the force weight pulls each stance force towards: "zero" (|u|², the paper code's),
    # "weight" (each stance foot's share of m g less the forecast fz) or "equilibrium" (its share of
    # −(m g + f), horizontal forecast included). None: the preset's (docs/method.md).
    force_reference: str | None = None
    # Weight on the change of each force component of a foot that pushed at the previous tick
    # (first step of the horizon against the force then), 1/N². None: the preset's.
    force_rate_weight: float | None = None
    # Friction coefficient of the pyramid in the QP (lower than the ground's 0.8 on purpose).
    friction: float = 0.4
    # Bounds on the normal force of a stance foot, N.
    fz_min: float = 0.0
    fz_max: float = 120.0
    # Largest distance the integrated desired position may lead the robot, m (per axis).
    max_position_error: float = 0.1
    # Largest lead of the integrated desired yaw over the measured yaw, rad.
    max_yaw_error: float = 0.2
    # Lever arms of each horizon step from the planned CoM and planned footholds (the paper's
    # time-varying linearisation); False takes every step's lever arms from the feet now.
    time_varying_lever_arms: bool = True
    # QP solver: "daqp" (dense active set) or "osqp" (persistent, warm-started workspace).
    solver: str = "daqp"
    # Solver tolerance (DAQP primal; OSQP absolute and relative) and iteration cap.
    solver_tolerance: float = 1e-6
    solver_max_iterations: int = 4000
    # Fault: probability in [0, 1) that an MPC tick is skipped (no solve; the previous plan,
    # shifted one step, is used, as after a failed solve). Drawn from the scenario's random_seed
    # and the tick index. 0 = off.
    drop_probability: float = 0.0

    def resolved_state_weights(self) -> list[float]:
        """`state_weights` if given, else those of `preset`."""
        if self.state_weights:
            return list(self.state_weights)
        return list(WEIGHT_PRESETS[self.preset].state_weights)  # the preset is checked by validation.check_mpc

    def resolved_force_reference(self) -> str:
        """`force_reference` if given, else that of `preset`."""
        if self.force_reference is not None:
            return self.force_reference
        return WEIGHT_PRESETS[self.preset].force_reference

    def resolved_force_rate_weight(self) -> float:
        """`force_rate_weight` if given, else that of `preset`."""
        if self.force_rate_weight is not None:
            return float(self.force_rate_weight)
        return WEIGHT_PRESETS[self.preset].force_rate_weight


@dataclass
class LegControlConfig:
    """Stance torques from the MPC forces; swing feet on a Bézier curve to a Raibert foothold."""

    # Control period, s (500 Hz). Torques are held between ticks.
    period: float = 0.002
    # Swing apex above the lift-off height, m.
    swing_height: float = 0.09
    # Swing-foot Cartesian PD, in the trunk frame (x y z): N/m and N·s/m.
    swing_kp: list[float] = field(default_factory=lambda: [900.0, 900.0, 900.0])
    swing_kd: list[float] = field(default_factory=lambda: [15.0, 15.0, 15.0])
    # Damping of a stance foot's velocity relative to the trunk, N·s/m (0 = pure force control).
    stance_kd: float = 10.0
    # Add each leg's own gravity torques (stance and swing): the MPC plans the whole robot's
    # weight, so without this the legs' weight is carried twice and the trunk rises.
    gravity_compensation: bool = True
    # Raibert feedback gain on the velocity error, s (foothold shift per m/s of error).
    raibert_gain: float = 0.03


@dataclass
class RegressorConfig:
    """The disturbance regressor (paper eqs. 9–10) and its static / periodic separation."""

    # Length of the window of residual samples, s.
    window: float = 10.0
    # Diagonal of S, the weight of each state row in the residual least squares, in the order
    # roll pitch yaw x y z wx wy wz vx vy vz. The default uses the rows that the wrench drives
    # directly (w and v), as the paper's Q_d does.
    residual_weights: list[float] = field(
        default_factory=lambda: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    # Samples (in s of window) needed before a sinusoid is fitted; before that the window mean.
    min_fit_duration: float = 1.5
    # Band searched for the frequency, Hz.
    min_frequency: float = 0.1
    max_frequency: float = 2.0
    # F statistic a sinusoid must reach to be kept (noise alone stays below ~10).
    min_f_statistic: float = 25.0
    # Feed the estimated torques to the MPC too (False: forces only, torques still estimated).
    compensate_torque: bool = False
    # Controller "adaptive": fit the torques too, and feed a torque axis's estimate to the MPC
    # where its sinusoid is kept (significant), whatever compensate_torque says. Measured with the
    # paper's |u|² force cost on `lagged` at 1 ms (`drake-a1 cases beyond`, 1000 x MSE): roll_torque
    # 64.8 against 212.2 without (roll rate; baseline 121.0), yaw_torque 0.602 against 9.262 (yaw
    # rate), the same to 3 decimals undisturbed, at x 0.5 Hz and on the y push; compensate_torque
    # (every torque, always) gives 68.5 and 0.707 but an undisturbed planar error of 1.207 against
    # 1.074.
    adaptive_torque: bool = True
    # Controller "adaptive": the F statistic a torque axis's sinusoid must reach to be kept (and so
    # fed to the MPC), in place of min_f_statistic. The trot's own rocking makes the torque
    # residuals noisy, so a 2 N·m roll torque reached 25 only 8 s into a run (noise alone stays
    # below ~10). Measured on `lagged` at 1 ms (`drake-a1 cases beyond`): roll_torque 66.5 (1000 x
    # MSE of the roll rate; 91.0 at 25, baseline 144.3), the sinusoid kept from 4.7 s; every other
    # case of beyond, frequency, noise, lateral and none the same to 3 decimals but the y push's
    # planar error (1.971 against 1.967) and the 45° push's (1.770 against 1.768). 10 gives 57.4,
    # but x 2 Hz 0.933 against 0.913 (planar 2.662 against 2.459).
    adaptive_torque_f_statistic: float = 15.0
    # Controller "observer": time constant of the first-order low-pass of the residual samples, s
    # (its estimate is held constant over the horizon). Chosen by measurement on the planar error
    # (vx and vy) among 0.005, 0.013, 0.026, 0.05 and 0.1 s over seven cases of `drake-a1 cases`
    # (README): one MPC period, 0.026 s, has the least worst-case excess over the best time
    # constant of each case (1.51 ×, with sensor noise). On vx alone 0.005 s wins, at the price of
    # the lateral error: 2.6 × the best with sensor noise.
    observer_time_constant: float = 0.026
    # Controller "adaptive" (the periodic fit plus a Kalman filter on what it does not explain;
    # see `DisturbanceRegressor`): the rate at which the unexplained wrench is assumed to wander,
    # N/√s (per axis; N·m/√s for the torques), and the time constant of the running average of the
    # filter's innovation variance, from which its gain is set, s. The drift was chosen among 5, 10,
    # 20 and 40 N/√s over the twelve cases of `drake-a1 cases` (with the weights one step before
    # all_directions, pitch 0.25): 10 is the one within 1.05 × the better of the observer and the
    # periodic fit on every case (5 is not undisturbed, 20 not at 2 Hz nor on the y push, 40 fell
    # with sensor noise); with the all_directions weights it holds that bar on all twelve (README).
    adaptive_drift: float = 10.0
    adaptive_noise_time_constant: float = 2.0
    # Controller "adaptive": how far ahead the fit's sinusoid is forecast, s; the horizon's later
    # steps hold the forecast's last value (0: the estimate now held over the whole horizon; the
    # MPC's horizon or more: all of it forecast, as the periodic controller does). A forecast over
    # the whole 0.416 s costs vx: the MPC, its position weighed 10 × its velocity (the paper's
    # weights: 50 ×), gives up velocity now for position later. Chosen among 0.104, 0.156, 0.208 s
    # and the whole horizon over the twelve cases of `drake-a1 cases` and Table 1's six rows:
    # 0.156 s (6 steps) is the shortest whose planar error stays within 1 % of the whole
    # forecast's on all eighteen (0.104 s: 8 % above at 1.2 Hz); its vx is at or below the whole
    # forecast's on sixteen (1.450 against 1.783 on Table 1's 0.5 Hz row), 0.2 % above undisturbed
    # and 6 % above on the y push, where its planar error is 19 % lower.
    adaptive_preview: float = 0.156
    # Controller "adaptive": the filter's estimate reaches the MPC shrunk towards 0 by this many
    # times its spread under noise alone (sign(e) max(0, |e| − k σ_e)), so that a residual that is
    # only the trot's own mismatch is not fed back. 0 (the default): unshrunk. A trade-off: with
    # the paper's |u|² force cost and without the sooner fit and the withheld filter below, 1.0
    # took the 60-scenario sweep from 65 % to 93 % of its scenarios within 1.05 × the better of the
    # observer and the periodic fit on the planar error, and cost vx where the trot's own mismatch
    # is most of the error (undisturbed 0.617 against 0.554; x at 0.2 Hz 0.665 against 0.616).
    # With those, the default itself is at 95 % (README, the sweep).
    adaptive_threshold: float = 0.0
    # Controller "adaptive": samples (in s of window) needed before a sinusoid is fitted, in place of
    # min_fit_duration. Its band starts at the frequency of which half a period fits in the window
    # (and the F test still guards), so a short window risks no slow spurious fit; until the fit
    # starts, its filter alone follows the force, which against a fast one lags (the observer's
    # weakness; in a 15 s run of the sweep the first 2 s were most of the error at 1.5 Hz and up).
    # Chosen among 0.5, 0.75 and 1.0 s (README "The sweep share"): 57, 56 and 54 of the
    # sweep's 60 scenarios within 1.05 x the better of the observer and the periodic fit (filter
    # withheld from all three forces at >= 0.8 Hz), 56 and 55 with the final rule at 0.5 and 0.75 s;
    # but at 0.5 s two_freq of `beyond` 0.771 against 0.687 (1000 x MSE of vx: an early fit to
    # 0.5 s of data) and roll_torque 68.8 against 66.5.
    adaptive_min_fit_duration: float = 0.75
    # Controller "adaptive": the filter's term is withheld from a force axis whose fit keeps a
    # sinusoid of adaptive_filter_max_frequency (Hz) or above, and from all three where that
    # sinusoid's amplitude is adaptive_filter_min_amplitude (N) or more (`DisturbanceRegressor`).
    # A max frequency above max_frequency: never withheld. Chosen by measurement (README "The
    # sweep share"): 0.8 Hz against 0.5 and 1.2 Hz: the same sweep share (56 of 60 with
    # the term withheld from all three forces); with 1.2 Hz the case x 1.2 Hz 0.828 against 0.777
    # (1000 x MSE of vx) and scenario 2 lost; 0.5 Hz better at 0.5 and 0.8 Hz (0.694 against
    # 0.715, 0.752 against 0.786) but worse on `beyond` (chirp 0.838 against 0.707, two_freq 0.732
    # against 0.687, freq_step after the step 1.262 against 1.129). The amplitude: withheld from
    # its own axis alone (no amplitude), 53 of 60; from all three whatever the amplitude, 56 of 60,
    # but after the switch-off of `beyond` 0.860 against the bar of 0.824 (the trot's own
    # sideways sway, 1.8 N, fitted at the band's edge on the window started over after the change,
    # withheld the x filter); 2.5 N: 55 of 60 and 0.809 (lost: scenario 2, a 2 N push at 0.92 Hz).
    adaptive_filter_max_frequency: float = 0.8
    adaptive_filter_min_amplitude: float = 2.5
    # Controller "adaptive": the trot's own stride-locked mismatch, per force axis (fx, fy, fz), an
    # option (default off). In an undisturbed trot the stance pair and the tick within the stance
    # explain 91 / 92 / 100 % of the variance of the residual's fx / fy / fz, and the fast filter
    # chases that pattern a tick late. With a gain g on an axis, the mean of the filter's input at
    # each MPC tick of the stride is learned (once a stride, p += g (u - p); 0.1 is a time constant
    # of 10 strides, 4.7 s) and taken out of its input, less its mean over the stride, so that a
    # static mismatch or a push still reaches the filter; it is not fed forward. Needs the stride
    # (`DisturbanceRegressor`'s `stride_period`). A trade, as measured on `lagged` at 1 ms (1000 x
    # MSE, 30 s; README "The method"): 0.1 on fy takes the undisturbed protocol's vy from 0.553 to
    # 0.422 and its planar error from 1.107 to 0.996, x at 0.2 Hz planar from 2.566 to 2.336, but
    # vx from 0.554 to 0.574 and from 0.611 to 0.636: the sway fed back helps the forward speed.
    # Undisturbed vx 0.574 is over the bar of 1.02 x the observer's 0.551, so it is not the default.
    adaptive_stride_profile: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Controller "adaptive": how many sinusoids per axis (1 or 2). The second is fitted to what the
    # first leaves, only where the first is kept, and kept only where its own F statistic (its three
    # parameters against the one-sinusoid fit: a nested F test) reaches min_f_statistic. Measured:
    # the two-frequency case of `drake-a1 cases beyond` 1.459 against 1.804 with one (1000 x MSE of
    # vx); Table 1 and the suites frequency, noise, lateral and none the same to 3 decimals.
    adaptive_terms: int = 2
    # Controller "adaptive": an abrupt change (a push starting, stopping, changing frequency) is
    # declared on an axis of force when the mean square of the window fit's residual over the last
    # `change_recent` s exceeds `change_ratio` times that over the rest of the window (floored at
    # `change_floor`², N², so that a quiet axis's small transients are not taken for one). The
    # window then keeps only its last `change_keep` s, so the fit starts over from the samples after
    # the change instead of waiting for the window to flush; no second change is declared within
    # `change_hold` s. 0 for change_ratio: off. Chosen by measurement (README, "Beyond the paper").
    change_ratio: float = 6.0
    change_recent: float = 0.5
    change_floor: float = 2.0
    change_keep: float = 1.0
    change_hold: float = 1.0
    # Controller "adaptive": a drifting frequency. Where the window's fit is kept on a force axis, a
    # fit of the window's recent half alone is made too, and used for that axis when the whole
    # window's fit leaves more than `drift_ratio` times its residual (sum of squares over that
    # half, and above `change_floor`² per sample): a sinusoid whose frequency has moved within the
    # window. 0: off. Measured: the chirp of `drake-a1 cases beyond` 0.720 with 1.3 against 1.817
    # without (1000 x MSE of vx).
    drift_ratio: float = 1.3


@dataclass
class ForceTerm:
    """One term of an external disturbance:
    ``envelope(t) (offset + amplitude sin(2 pi (frequency t + frequency_rate t² / 2) + phase))``,
    the envelope 0 before `start_time`, 1 from it (reached over `ramp_time`) until `end_time`, and
    back to 0 over `ramp_time` from then (see `drake_a1.systems.periodic_force_source.term_value`)."""

    # "force" (at the disturbance point on the trunk) or "torque" (about the trunk).
    kind: str = "force"
    # Static part d_s, N (N·m for a torque).
    offset: float = 0.0
    # Amplitude A of the periodic part, N (N·m).
    amplitude: float = 0.0
    # Frequency f, Hz.
    frequency: float = 0.0
    # Phase phi at t = 0, rad.
    phase: float = 0.0
    # Direction in the world frame (normalised; must not be zero).
    direction: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0])
    # When the term starts acting, s.
    start_time: float = 0.0
    # When it stops acting, s (after start_time); None: never.
    end_time: float | None = None
    # Time over which it rises at start_time and falls at end_time (a half cosine), s; 0: a step.
    ramp_time: float = 0.0
    # Rate of change of the frequency (a linear chirp), Hz/s: the instantaneous frequency is
    # frequency + frequency_rate t.
    frequency_rate: float = 0.0

    @property
    def timed(self) -> bool:
        """Whether the term is anything but a sinusoid acting from t = 0 on."""
        return (self.start_time != 0.0 or self.end_time is not None or self.ramp_time != 0.0
                or self.frequency_rate != 0.0)


@dataclass
class DisturbanceConfig:
    """The external disturbance: a sum of terms (each may start, stop and chirp)."""

    # The terms, summed (`ForceTerm`); none: no disturbance.
    terms: list[ForceTerm] = field(default_factory=list)
    # Point of application of the forces on the trunk, in the trunk frame, m.
    point: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class PayloadConfig:
    """A load carried on the trunk: a point mass welded to it in the MultibodyPlant, so that its
    weight, inertia and offset moment are physics, not an applied force. The MPC's model does not
    know it (its mass and inertia are the robot's alone); the estimators must find it."""

    # Mass, kg; 0: no payload.
    mass: float = 0.0
    # Where it sits, in the trunk frame, m.
    position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class SensorNoiseConfig:
    """Fault: zero-mean Gaussian noise on the measured trunk state that the MPC and the regressor
    see, a fresh sample at every MPC tick (see `SensorNoise`). All zero = off (no noise system)."""

    # Standard deviation on each component of the CoM velocity in W, m/s.
    velocity_std: float = 0.0
    # Standard deviation on each component of the trunk angular velocity in W, rad/s.
    angular_velocity_std: float = 0.0
    # Standard deviation on each of roll, pitch and yaw, rad.
    rpy_std: float = 0.0

    @property
    def enabled(self) -> bool:
        """Whether any standard deviation is non-zero."""
        return any(std != 0.0 for std in (self.velocity_std, self.angular_velocity_std, self.rpy_std))


@dataclass
class Scenario:
    """Everything one simulation run needs."""

    # Simulated time, s.
    duration: float = 10.0
    # Seed for every random source of the run (the fault options' draws), a whole number in [0, 2³²).
    random_seed: int = 0
    # Coulomb friction of the ground (feet carry the same value, so the pair's is this), unitless.
    ground_friction: float = 0.8
    gait: GaitConfig = field(default_factory=GaitConfig)
    command: CommandConfig = field(default_factory=CommandConfig)
    mpc: MpcConfig = field(default_factory=MpcConfig)
    leg_control: LegControlConfig = field(default_factory=LegControlConfig)
    disturbance: DisturbanceConfig = field(default_factory=DisturbanceConfig)
    # A load welded to the trunk (none by default).
    payload: PayloadConfig = field(default_factory=PayloadConfig)
    # What the MPC's disturbance input gets: "baseline" (nothing), "static" (the regressor's window
    # mean), "periodic" (the regressor's offset + sinusoid fit), "oracle" (the true applied wrench),
    # "observer" (the regressor's residual through a first-order low-pass, held over the horizon),
    # "adaptive" (the periodic fit plus a noise-aware observer of what it does not explain).
    controller: str = "baseline"
    regressor: RegressorConfig = field(default_factory=RegressorConfig)
    # Noise on the measured body state (off by default).
    sensor_noise: SensorNoiseConfig = field(default_factory=SensorNoiseConfig)
    # Drake's plant settings: discrete at 2 ms, point contact, SAP with its near-rigid threshold at
    # 0.1; every approximation of Drake's is selectable (docs/method.md, "The plant"; `drake-a1 contact`).
    plant_config: MultibodyPlantConfig = field(
        default_factory=lambda: MultibodyPlantConfig(
            time_step=0.002,
            contact_model="point",
            discrete_contact_approximation="sap",
            sap_near_rigid_threshold=0.1,
        )
    )
    # Drake's simulator settings: no real-time pacing, no publish at every step.
    simulator_config: SimulatorConfig = field(
        default_factory=lambda: SimulatorConfig(target_realtime_rate=0.0, publish_every_time_step=False)
    )


def load_scenario(filename: "str | Path | None" = None, scenario_text: "str | None" = None,
                  defaults: "Scenario | None" = None) -> Scenario:
    """Loads a Scenario from a YAML file and/or a YAML text override (applied last), on top of
    `defaults` (default: `Scenario()`; not modified).

    YAML syntax errors and a key given twice raise a one-line ValueError with the line; unknown
    keys raise a ValueError naming them, values of the wrong type one naming the value
    (pydrake's parser does not say which key held it); the values themselves
    are checked by `drake_a1.validation.validate_scenario` when a diagram is built.
    """
    scenario = Scenario() if defaults is None else copy.deepcopy(defaults)
    if filename is not None:
        _check_yaml(Path(filename).read_text(), str(filename))
    if scenario_text:
        _check_yaml(scenario_text, "scenario text")
    try:
        if filename is not None:
            scenario = yaml_load_typed(schema=Scenario, filename=str(filename), defaults=scenario)
        if scenario_text:
            scenario = yaml_load_typed(schema=Scenario, data=scenario_text, defaults=scenario)
    except (RuntimeError, ValueError, TypeError) as error:  # unknown keys (named), wrong types
        where = f"{filename}" if filename is not None else "scenario text"
        if scenario_text and filename is not None:
            where += " + scenario text"
        raise ValueError(f"{where}: {error}") from error
    return scenario


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing a key given twice in one mapping (YAML keeps the last)."""


def _unique_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise ValueError(f"key {key!r} given twice (line {key_node.start_mark.line + 1})")
        seen.add(key)
    return loader.construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


def _check_yaml(text: str, where: str) -> None:
    """A ValueError of one line for a YAML syntax error or a key given twice in `text`."""
    try:
        yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ValueError(f"{where}: YAML syntax: {getattr(error, 'problem', None) or error}{at}") from None
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from None


def protocol_segments(speeds=(0.0, 0.3, 0.7), duration: float = 10.0) -> "list[CommandSegment]":
    """The experiment protocol's command: one forward-velocity segment per speed."""
    return [CommandSegment(duration=duration, vx=speed) for speed in speeds]
