"""Running a Scenario: build, simulate, log, summarise, and optionally record to Meshcat HTML."""

from __future__ import annotations

import importlib
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from threadpoolctl import ThreadpoolController

from drake_a1._compile_notice import compile_seconds
from drake_a1._kernels import compile_kernels
from drake_a1.config import Scenario
from drake_a1.validation import validate_scenario
from drake_a1.metrics import RunSummary, failure_time, heading_velocity, summarize
from drake_a1.leg_kinematics import LegChains, body_states_batch
from drake_a1.model import robot_of
from drake_a1.terrain import TerrainLayout, above_ground, terrain_layout
from drake_a1.diagrams.outputs import replacing, write_atomically
from drake_a1.diagrams.quadruped import QuadrupedHandles, build_quadruped_diagram, set_standing_state

_log = logging.getLogger(__name__)
# numba's compiled linear algebra (Cholesky, lstsq, inverses) calls scipy's LAPACK, which would be
# loaded at the first call of such a kernel: inside the first run's limit on BLAS threads, which
# covers only the libraries already loaded, so that the first second of the first run in a process
# ran with several BLAS threads and other rounding than every later run. Loaded here, up front.
importlib.import_module("scipy.linalg.cython_lapack")


@dataclass
class RunResult:
    """Logs of one run, each (dim, n) sampled at the leg-control rate, and its summary."""

    scenario: Scenario
    times: np.ndarray
    command: np.ndarray  # [vx, vy, yaw_rate]
    trunk_state: np.ndarray  # [rpy, p, w, v] of the trunk origin, W
    body_state: np.ndarray  # [rpy, p_com, w, v_com], W
    # The rest as logged at `times`, before the updates due then. NaN where the diagram's blocks do
    # not offer the signal.
    forces: np.ndarray  # (12, n) MPC ground-reaction forces, W (at an MPC tick: the plan of the tick before)
    # Joint torques in actuator order as the plant applied them, one sample per plant step, at
    # `actuation_times` (a zero-order hold through them, replayed open loop, reproduces the run).
    actuation: np.ndarray
    actuation_times: np.ndarray
    contact: np.ndarray  # gait flags
    disturbance: np.ndarray  # applied [f, tau], W (the source's `wrench`)
    # The regressor's and the estimator's outputs, at their (MPC) ticks; empty where the diagram
    # has no block that offers them (a run without an estimator logs no parameters).
    regressor_times: np.ndarray  # the MPC ticks at which the next two were logged
    parameters: np.ndarray  # (24, m): per axis offset, amplitude, frequency, phase (the estimator)
    residual: np.ndarray  # (6, m): the latest finite w* sample (DisturbanceRegressor)
    plant_states: np.ndarray  # the robot's plant state [q, v]
    summary: RunSummary
    # Wall time of each update of the MPC, the regressor and estimator (together) and the leg
    # controller, s (diagnostics; empty for a block that does not offer them).
    mpc_update_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    regressor_update_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    leg_controller_update_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    # Under a state estimator: the estimated plant state the controllers read, at `times` (empty
    # under ground truth), and the wall time of each of the estimator's samples, s.
    estimated_plant_states: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    state_estimator_update_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    # (24, m) the adaptive estimator's second sinusoid per axis at the same ticks, laid out as
    # `parameters` with offset 0; empty when the estimator offers none.
    # The estimate is the sum of both (`estimates_at_ticks`).
    second_term: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    # The self-contained Meshcat recording of the run (HTML), when `run_scenario` was asked to
    # keep it (`record=True`); empty otherwise.
    recording: str = ""

    def save_npz(self, filename: str | Path) -> Path:
        """Writes the logs to `filename` (".npz" appended when it lacks it), whole (a temporary file
        renamed over it), and returns the path written; `velocity_heading` is the trunk's [vx, vy] in
        its heading frame, the command's."""
        path = Path(filename)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        with replacing(path) as temporary, temporary.open("wb") as file:
            self._savez(file)
        return path

    def _savez(self, file) -> None:
        np.savez_compressed(file, times=self.times, command=self.command, trunk_state=self.trunk_state,
                            body_state=self.body_state, forces=self.forces, actuation=self.actuation,
                            actuation_times=self.actuation_times, contact=self.contact,
                            disturbance=self.disturbance, regressor_times=self.regressor_times,
                            parameters=self.parameters, second_term=self.second_term, residual=self.residual,
                            plant_states=self.plant_states, velocity_heading=heading_velocity(self.trunk_state),
                            estimated_plant_states=self.estimated_plant_states)


def segment_bounds(scenario: Scenario) -> list[tuple[float, float]]:
    """(start, end) of each command segment, s."""
    ends = np.cumsum([s.duration for s in scenario.command.segments])
    starts = np.concatenate([[0.0], ends[:-1]])
    return list(zip(starts.tolist(), ends.tolist()))


def run_scenario(scenario: Scenario, html: str | Path | None = None, meshcat: Meshcat | None = None,
                 stop_on_fall: bool = True, progress_interval: float = 5.0,
                 between_seconds: Callable[[], None] | None = None, record: bool = False, **blocks) -> RunResult:
    """Simulates `scenario` from the standing pose and returns its logs and summary.

    Args:
        blocks: the block factories of `build_quadruped_diagram` (``mpc``, ``leg_controller``,
            ``estimator``, ``disturbance_source``, ``prebuild``), to run a diagram with blocks of
            your own. Figures a block does not offer (its solve times, say) are reported as n/a.
        html: write a self-contained Meshcat recording of the run to this file (whole: a
            temporary file renamed over it).
        record: keep that recording in `RunResult.recording`, for the caller to write.
        meshcat: show the run live in this Meshcat (one is created for `html` if not given).
        stop_on_fall: stop (within a simulated second) once the robot has fallen; the result then
            says when (`summary.fell_at`) and its tracking figures are marked invalid.
        progress_interval: log progress every this many simulated seconds (logging.INFO).
        between_seconds: called after every simulated second, its wall time left out of the run's
            (the benchmark times the plant alone in the gaps, so that both see the same machine).
    """
    validate_scenario(scenario)  # bad input: an error now, not after compiling or building
    _check_run_options(html, progress_interval, between_seconds)
    record = record or html is not None
    if record and meshcat is None:
        meshcat = Meshcat()
    compile_kernels([scenario.controller])  # ahead of the run (on both cores) when numba's cache lacks them
    simulator, handles = _start(scenario, meshcat, record=record, **blocks)
    chains = LegChains.from_plant(handles.plant, handles.model_instance).arrays()
    wall_time, diverged = _advance(simulator, scenario, handles, chains, stop_on_fall, progress_interval,
                                   between_seconds)
    recording = ""
    if handles.visualizer is not None and record:
        handles.visualizer.StopRecording()
        handles.visualizer.PublishRecording()
        recording = meshcat.StaticHtml()
    if html is not None and handles.visualizer is not None:
        write_atomically(html, recording)
        _log.info("wrote %s", html)
    result = _collect(scenario, handles, simulator.get_context(), wall_time, chains)
    result.recording = recording
    if diverged is not None:
        result.summary.diverged_at, result.summary.diverged_because = diverged
    return result


def _check_run_options(html, progress_interval, between_seconds) -> None:
    """ValueError for an option of `run_scenario` that would fail only during or after the run."""
    if html is not None:
        path = Path(html)
        if path.is_dir() or (path.exists() and not path.is_file()):
            raise ValueError(f"html = {str(html)!r}: is not a regular file (a directory or a device)")
        if not path.absolute().parent.is_dir():
            raise ValueError(f"html = {str(html)!r}: directory {path.absolute().parent} does not exist")
    if isinstance(progress_interval, bool) or not (isinstance(progress_interval, (int, float, np.integer, np.floating))
                                                  and math.isfinite(progress_interval) and progress_interval >= 0):
        raise ValueError(f"progress_interval = {progress_interval!r}: must be a finite number ≥ 0, s (0: no progress lines)")
    if between_seconds is not None and not callable(between_seconds):
        raise ValueError(f"between_seconds = {between_seconds!r}: must be a function of no arguments")


def _start(scenario: Scenario, meshcat: Meshcat | None, record: bool, **blocks) -> tuple[Simulator, QuadrupedHandles]:
    """The scenario's diagram in a Simulator, initialized from the standing pose at t = 0."""
    diagram, handles = build_quadruped_diagram(scenario, meshcat=meshcat, **blocks)
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    context.SetTime(0.0)
    set_standing_state(diagram, handles, context)
    if meshcat is not None:
        # Side view of the start, looking along the direction of travel.
        meshcat.SetCameraPose(camera_in_world=[-0.3, -1.6, 0.7], target_in_world=[0.5, 0.0, 0.25])
    if handles.visualizer is not None and record:
        handles.visualizer.StartRecording(False)
    simulator.Initialize()
    return simulator, handles


def _advance(simulator: Simulator, scenario: Scenario, handles: QuadrupedHandles, chains: tuple, stop_on_fall: bool,
             progress_interval: float, between_seconds: Callable[[], None] | None) -> tuple[float, tuple | None]:
    """Simulates to the scenario's end a second at a time (or to a fall, or until the simulation
    diverges); returns the wall time, s (without the time spent in `between_seconds`), and
    (time, why) if the simulation diverged."""
    context = simulator.get_context()
    compiled_before = compile_seconds()
    wall_start = time.perf_counter()
    outside = 0.0  # wall time spent in between_seconds
    diverged = None
    layout = ground_layout(scenario)
    # The controllers' matrices are small: BLAS threads only add overhead and, with parallel runs,
    # oversubscribe the cores. The libraries are found once (a search of the loaded libraries, ~2 ms)
    # and limited for each simulated second.
    blas = ThreadpoolController()
    t, chunk = 0.0, min(1.0, scenario.duration)
    while t < scenario.duration - 1e-9:
        t = min(scenario.duration, t + chunk)
        try:
            with blas.limit(limits=1, user_api="blas"):
                simulator.AdvanceTo(t)
        except RuntimeError as error:  # Drake's solver gave up (a NaN Hessian, say): a result, not a crash
            diverged = (float(context.get_time()), " ".join(str(error).split())[:300])
        if diverged is None and not np.all(np.isfinite(handles.state_logger.FindLog(context).data()[:, -50:])):
            diverged = (float(context.get_time()), "the state is no longer finite")
        if diverged is not None:
            _log.warning("the simulation diverged at t = %.3f s (%s); stopping", *diverged)
            break
        if progress_interval and (round(t / chunk) % max(1, round(progress_interval / chunk)) == 0):
            _log.info("t = %.1f / %.1f s (%.1f s wall)", t, scenario.duration, time.perf_counter() - wall_start)
        if stop_on_fall:
            kind = _fallen(handles, context, chains, scenario.mpc.body_height, layout)
            if kind:
                _log.warning("the robot %s before t = %.2f s; stopping", kind, t)
                break
        if between_seconds is not None:
            start = time.perf_counter()
            between_seconds()
            outside += time.perf_counter() - start
    wall_time = time.perf_counter() - wall_start - outside
    if compile_seconds() > compiled_before:
        _log.warning("... the kernels compiled in %.1f s of this run's %.1f s (cached now)",
                     compile_seconds() - compiled_before, wall_time)
    return wall_time, diverged


def ground_layout(scenario: Scenario) -> TerrainLayout | None:
    """The layout of the scenario's ground for the metrics (None: flat, heights are z)."""
    return None if scenario.terrain.flat else terrain_layout(scenario.terrain, scenario.random_seed)


def _fallen(handles: QuadrupedHandles, context, chains: tuple, commanded_height: float,
            layout: TerrainLayout | None = None) -> str:
    """Whether the last logged samples show a fall (height, trunk contact or tilt) or the robot
    having left the ground: "fell", "left the ground", or "" (heights above the ground of `layout`,
    None: flat)."""
    log = handles.state_logger.FindLog(context)
    body, trunk, feet = above_ground(layout, *body_states_batch(log.data()[:, -250:], *chains))
    return failure_time(log.sample_times()[-250:], trunk, body, commanded_height, feet,
                        robot_of(handles.plant, handles.model_instance))[1]


def diagnostic(block, name: str, *args):
    """A block's optional diagnostic method (`solve_times`, `failure_count`, ...), or None when the
    block does not offer it (a block of your own need not)."""
    method = getattr(block, name, None)
    return None if method is None else method(*args)


def _logged(handles: QuadrupedHandles, context, name: str, size: int, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """(times, data) of the logger of signal `name`; without one, NaN data of `size` rows."""
    logger = handles.loggers.get(name)
    if logger is None:
        return np.zeros(0), np.full((size, samples), np.nan)
    log = logger.FindLog(context)
    return log.sample_times(), log.data()


def _collect(scenario: Scenario, handles: QuadrupedHandles, context, wall_time: float, chains: tuple) -> RunResult:
    times, states = _logged(handles, context, "state", 0, 0)
    n = len(times)
    body, trunk, feet = body_states_batch(states, *chains)
    command = handles.command.value_at(times).T
    actuation_times, actuation = _logged(handles, context, "actuation", handles.plant.num_actuators(), n)
    if len(actuation_times) == 0:
        actuation_times = times
    contact = handles.gait.contact_at([handles.gait.tick(t)[0] for t in times]).T.astype(float)
    regressor_times, residual = _logged(handles, context, "residual", 0, 0)
    parameter_times, parameters = _logged(handles, context, "parameters", 0, 0)
    if len(regressor_times) == 0:
        regressor_times = parameter_times
    mpc = handles.mpc
    solve_times = diagnostic(mpc, "solve_times")
    estimator_times = _summed(diagnostic(handles.regressor, "update_times"),
                              diagnostic(handles.estimator, "update_times"))
    body_above, trunk_above, feet_above = above_ground(ground_layout(scenario), body, trunk, feet)
    summary = summarize(times, command, trunk_above, body_above, segment_bounds(scenario), wall_time,
                        np.zeros(0) if solve_times is None else solve_times,
                        np.zeros(0) if estimator_times is None else estimator_times, scenario.mpc.body_height,
                        feet=feet_above, robot=scenario.robot)
    mpc_context = mpc.GetMyContextFromRoot(context)
    summary.mpc_failures = diagnostic(mpc, "failure_count", mpc_context)
    summary.mpc_dropped = diagnostic(mpc, "dropped_count", mpc_context)
    return RunResult(scenario=scenario, times=times, command=command, trunk_state=trunk, body_state=body,
                     forces=_logged(handles, context, "forces", 12, n)[1],
                     actuation=actuation, actuation_times=actuation_times,
                     contact=contact, disturbance=_disturbance(handles, context, times),
                     regressor_times=regressor_times, parameters=parameters,
                     second_term=_logged(handles, context, "second_term", 0, 0)[1],
                     residual=residual, plant_states=states, summary=summary,
                     mpc_update_times=_or_empty(solve_times), regressor_update_times=_or_empty(estimator_times),
                     leg_controller_update_times=_or_empty(diagnostic(handles.leg_controller, "update_times")),
                     estimated_plant_states=_logged(handles, context, "estimated_state", 0, 0)[1],
                     state_estimator_update_times=_or_empty(diagnostic(
                         getattr(handles.station.sensing, "estimator", None), "update_times")))


def _disturbance(handles: QuadrupedHandles, context, times: np.ndarray) -> np.ndarray:
    """(6, n) the applied wrench at `times`: its log where the diagram logs it, else the source's
    `wrench_at` (the builder logs the wrench only of a source without one), else NaN."""
    source = handles.disturbance_source
    if "wrench" not in handles.loggers and hasattr(source, "wrench_at"):
        return source.wrench_at(times).T
    return _logged(handles, context, "wrench", 6, len(times))[1]


def _summed(*update_times) -> np.ndarray | None:
    """Per MPC tick, the update times of the blocks that offer them (the regressor and the
    estimator) added up; the first's alone where their counts differ; None when none offers them."""
    offered = [np.asarray(times) for times in update_times if times is not None]
    if not offered:
        return None
    if any(len(times) != len(offered[0]) for times in offered):
        return offered[0]
    return np.sum(offered, axis=0)


def _or_empty(values) -> np.ndarray:
    return np.zeros(0) if values is None else np.asarray(values)
