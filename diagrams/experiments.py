"""The paper's experiment: the protocol under periodic disturbances, every controller, Table 1."""

from __future__ import annotations

import contextlib
import logging
import time
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from drake_a1.config import ForceTerm, Scenario, protocol_segments, robot_scenario
from drake_a1.robots import DEFAULT_ROBOT, DISPLAY_NAMES
from drake_a1.metrics import heading_velocity
from drake_a1.estimator_config import with_controller
from drake_a1.validation import validate_scenario
from drake_a1.systems.disturbance_estimators import estimates_at_ticks
from drake_a1._kernels import compile_kernels
from drake_a1.diagrams._pool import local_pool, pool_size
from drake_a1.diagrams.simulation import run_scenario

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class PaperRow:
    """One row of the paper's Table 1: the disturbance and its reported 1000 × MSE of vx."""

    frequency: float  # Hz
    offset: float  # d_s, N
    amplitude: float  # A, N
    static: float
    periodic: float
    baseline: float

    @property
    def label(self) -> str:
        return f"f={self.frequency:g}Hz ds={self.offset:g}N A={self.amplitude:g}N"

    @property
    def ratio(self) -> float:
        """The paper's baseline / periodic."""
        return self.baseline / self.periodic


PAPER_TABLE1 = (
    PaperRow(0.33, 0.0, 15.0, 5.663, 2.690, 6.471),
    PaperRow(0.33, 0.0, 10.0, 2.755, 1.895, 3.676),
    PaperRow(0.33, -10.0, 0.0, 1.261, 1.290, 1.222),
    PaperRow(0.33, -7.0, 10.0, 3.175, 1.819, 3.567),
    PaperRow(0.33, -10.0, 15.0, 6.035, 2.728, 6.694),
    PaperRow(0.5, -10.0, 15.0, 15.351, 4.264, 15.468),
)


# The columns of Table 1 (the default of `run_table1`): the paper's four, then the plain
# disturbance observer a practitioner would use and the project's own estimator.
TABLE1_CONTROLLERS = ("baseline", "static", "periodic", "oracle", "observer", "adaptive")
# The order of the measured columns in `Table1.markdown`.
_TABLE1_COLUMNS = ("static", "periodic", "baseline", "oracle", "observer", "adaptive")


def table1_base(robot: str = DEFAULT_ROBOT) -> Scenario:
    """The base of Table 1 on `robot` (its default Scenario, `drake_a1.config.robot_scenario`): the
    protocol's 30 s and command, and the paper's MPC weights (``mpc.preset: paper``), the set its
    figures were measured with."""
    scenario = robot_scenario(robot)
    scenario.duration = 30.0
    scenario.command.segments = protocol_segments()
    scenario.mpc.preset = "paper"
    return scenario


# What a base of Table 1 may not set: the protocol's duration and command, each row's disturbance,
# each column's controller.
TABLE1_KEYS = ("duration", "command", "disturbance", "controller")


def table1_base_from_text(scenario_text: str | None, robot: str = DEFAULT_ROBOT) -> Scenario:
    """`table1_base(robot)` with `scenario_text` applied; ValueError of one line if the text sets one
    of TABLE1_KEYS (`run_table1` checks every run of the base before the first)."""
    from drake_a1.config import load_scenario
    from drake_a1.diagrams.cases import refuse_keys

    if scenario_text:
        refuse_keys(scenario_text, TABLE1_KEYS, "Table 1")
    return load_scenario(scenario_text=scenario_text, defaults=table1_base(robot))


def check_table1(base: Scenario | None, rows=PAPER_TABLE1, controllers=TABLE1_CONTROLLERS) -> None:
    """Validates the scenario of every row × controller (ValueError naming the first bad one)."""
    for row in rows:
        for controller in controllers:
            try:
                validate_scenario(protocol_scenario(row, controller, base))
            except ValueError as error:
                raise ValueError(f"Table 1, row {row.label}, {controller}: {error}") from None


def protocol_scenario(row: PaperRow, controller: str, base: Scenario | None = None) -> Scenario:
    """The protocol (30 s at 0 / 0.3 / 0.7 m/s) under ``d_s + A sin(2 pi f t)`` along world x.

    `base` (default: `table1_base()`, with the paper's weights) supplies everything else.
    """
    scenario = with_controller(table1_base() if base is None else base, controller)
    scenario.disturbance.terms = [ForceTerm(kind="force", offset=row.offset, amplitude=row.amplitude,
                                            frequency=row.frequency, phase=0.0, direction=[1.0, 0.0, 0.0])]
    return scenario


@dataclass
class TableRun:
    """The figures and the downsampled traces of one run of the table."""

    row: PaperRow
    controller: str
    mse: float
    segment_mse: list[float]
    fell: bool
    fell_at: float | None
    wall_time: float
    times: np.ndarray  # downsampled, s
    vx: np.ndarray
    vx_command: np.ndarray
    applied_fx: np.ndarray
    estimate_times: np.ndarray
    parameters_fx: np.ndarray  # (4, m): offset, amplitude, frequency, phase of the fx estimate
    estimated_fx: np.ndarray  # (m,) the regressor's fx estimate now (offset + sinusoid(s) at t)


def _run_one(row: PaperRow, controller: str, base_yaml: str | None, npz_dir: str | None) -> TableRun:
    # The base travels as YAML: pydrake's config objects in a Scenario do not pickle.
    base = None if base_yaml is None else yaml_load_typed(schema=Scenario, data=base_yaml)
    result = run_scenario(protocol_scenario(row, controller, base), progress_interval=0)
    if npz_dir is not None:
        name = f"f{row.frequency:g}_ds{row.offset:g}_A{row.amplitude:g}_{controller}.npz"
        result.save_npz(Path(npz_dir) / name)
    step = max(1, int(round(0.02 / (result.times[1] - result.times[0])))) if len(result.times) > 1 else 1
    p = result.parameters[0:4]
    t_est = result.regressor_times
    estimated = estimates_at_ticks(result.parameters, t_est, result.second_term)[0]
    s = result.summary
    return TableRun(row=row, controller=controller, mse=s.mse_vx_x1000, segment_mse=s.segment_mse_vx_x1000,
                    fell=s.fell, fell_at=s.fell_at, wall_time=s.wall_time, times=result.times[::step],
                    vx=heading_velocity(result.trunk_state)[0, ::step], vx_command=result.command[0, ::step],
                    applied_fx=result.disturbance[0, ::step], estimate_times=t_est, parameters_fx=p,
                    estimated_fx=estimated)


@dataclass
class Table1:
    runs: list[TableRun] = field(default_factory=list)
    wall_time: float = 0.0
    workers: int = 1
    robot: str = DEFAULT_ROBOT

    def get(self, row: PaperRow, controller: str) -> TableRun | None:
        for run in self.runs:
            if run.row == row and run.controller == controller:
                return run
        return None

    def markdown(self) -> str:
        """The measured table beside the paper's, with the ratios baseline / periodic."""
        lines = [
            "| f (Hz) | d_s (N) | A (N) | " + " | ".join(_TABLE1_COLUMNS) + " | baseline/periodic "
            "| paper: static | periodic | baseline | baseline/periodic |",
            "| --- | --- | --- |" + " --- |" * (len(_TABLE1_COLUMNS) + 5),
        ]
        for row in PAPER_TABLE1:
            cells = []
            for controller in _TABLE1_COLUMNS:
                run = self.get(row, controller)
                cells.append("—" if run is None else (f"fell {run.fell_at:.1f}s" if run.fell else f"{run.mse:.3f}"))
            periodic, baseline = self.get(row, "periodic"), self.get(row, "baseline")
            ratio = (f"{baseline.mse / periodic.mse:.2f}" if periodic and baseline and periodic.mse > 0
                     else "—")
            lines.append(f"| {row.frequency:g} | {row.offset:g} | {row.amplitude:g} | " + " | ".join(cells)
                         + f" | {ratio} | {row.static:.3f} | {row.periodic:.3f} | {row.baseline:.3f} "
                         f"| {row.ratio:.2f} |")
        lines.append("")
        robot = "" if self.robot == DEFAULT_ROBOT else f"On the {DISPLAY_NAMES.get(self.robot, self.robot)}: "
        lines.append(f"{robot}1000 × MSE of the trunk's vx in its heading frame over [1, 30] s. {len(self.runs)} runs in "
                     f"{self.wall_time:.0f} s of wall time on {self.workers} worker process(es).")
        return "\n".join(lines)


def run_table1(workers: int | None = None, base: Scenario | None = None, rows=PAPER_TABLE1,
               controllers=TABLE1_CONTROLLERS, npz_dir: str | Path | None = None, executor: Executor | None = None,
               progress=None) -> Table1:
    """Runs every row × controller, in parallel (every run's scenario checked first);
    `progress(text)` is called as each run finishes."""
    check_table1(base, rows, controllers)
    jobs = [(row, controller) for row in rows for controller in controllers]
    workers = pool_size(workers, len(jobs))
    if npz_dir is not None:
        Path(npz_dir).mkdir(parents=True, exist_ok=True)
    table = Table1(workers=workers, robot=DEFAULT_ROBOT if base is None else base.robot)
    start = time.perf_counter()
    own = executor is None
    if own:
        compile_kernels(controllers)  # once, here, rather than in every worker
    base_yaml = None if base is None else yaml_dump_typed(base)
    with local_pool(workers) if own else contextlib.nullcontext(executor) as pool:
        futures = {pool.submit(_run_one, row, controller, base_yaml, None if npz_dir is None else str(npz_dir)):
                   (row, controller) for row, controller in jobs}
        for done, future in enumerate(as_completed(futures), 1):
            run = future.result()
            table.runs.append(run)
            status = f"fell at {run.fell_at:.1f} s" if run.fell else f"1000xMSE {run.mse:.3f}"
            text = (f"[{done:2d}/{len(jobs)}] {run.row.label:<28} {run.controller:<9} {status}  "
                    f"({run.wall_time:.0f} s, {time.perf_counter() - start:.0f} s elapsed)")
            (progress or _log.info)(text)
    table.wall_time = time.perf_counter() - start
    return table


_COLORS = {"baseline": "tab:blue", "static": "tab:orange", "periodic": "tab:green", "oracle": "tab:gray",
           "observer": "tab:purple", "adaptive": "tab:red"}


def plot_table1(table: Table1, directory: str | Path) -> list[Path]:
    """The paper's figure 4 (commanded vx dashed, each controller's vx) for each disturbed row, and
    the estimated vs the true disturbance along x. Returns the PNG files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    rows = [row for row in PAPER_TABLE1 if any(run.row == row for run in table.runs)]
    written = []
    for name, height, draw, ylabel in (("figure4_velocity.png", 2.6, _draw_velocity, "vx (m/s)"),
                                       ("disturbance_estimate.png", 2.4, _draw_estimate, "fx (N)")):
        fig, axes = plt.subplots(len(rows), 1, figsize=(11, height * len(rows)), sharex=True, squeeze=False)
        for ax, row in zip(axes[:, 0], rows):
            draw(ax, table, row)
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("t (s)")
        fig.tight_layout()
        path = directory / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def _draw_velocity(ax, table: Table1, row: PaperRow) -> None:
    """Each controller's vx and the command, on one row's axes."""
    reference = None
    for controller in TABLE1_CONTROLLERS:
        run = table.get(row, controller)
        if run is None:
            continue
        reference = run
        ax.plot(run.times, run.vx, color=_COLORS[controller], lw=0.8, label=f"{controller} ({run.mse:.2f})")
    if reference is not None:
        ax.plot(reference.times, reference.vx_command, "k--", lw=1.2, label="command")
    ax.set_title(row.label + "   (legend: 1000 × MSE)", fontsize=9)
    ax.legend(loc="upper left", fontsize=7, ncol=7)


def _draw_estimate(ax, table: Table1, row: PaperRow) -> None:
    """The applied fx and the estimates of it, on one row's axes."""
    truth = table.get(row, "oracle") or table.get(row, "baseline")
    if truth is not None:
        ax.plot(truth.times, truth.applied_fx, "k", lw=1.2, label="applied fx")
    for controller in ("static", "periodic", "observer", "adaptive"):
        run = table.get(row, controller)
        if run is not None:
            ax.plot(run.estimate_times, run.estimated_fx, color=_COLORS[controller], lw=1.0,
                    label=f"{controller} estimate")
    ax.set_title(row.label, fontsize=9)
    ax.legend(loc="upper left", fontsize=7, ncol=5)
