"""A sweep's rows: read from its store (`drake_a1.diagrams.sweep_store`) or from an export (CSV or Parquet),
exported, and summarised.

See `drake_a1.diagrams.sweep` for what the rows hold. `read_sweep` reads a store or an export back;
`export_sweep` writes a store's rows to CSV or Parquet; `summarize_sweep` turns rows into
per-controller counts and per-scenario ratios to the baseline, with a markdown rendering.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_a1.config import CONTROLLERS
from drake_a1.diagrams.outputs import replacing
from drake_a1.diagrams.sweep_store import STORE_SUFFIXES, SweepStore

EXPORT_FORMATS = (".csv", ".parquet")

# The figure the summary compares controllers by: the sweep's forces point in random horizontal
# directions, so the planar error (vx − vx*)² + (vy − vy*)², not vx alone.
SWEEP_METRIC = "mse_planar_x1000"
# Columns of a sweep file and the type of each: "optional" is a float that may be missing.
COLUMNS = {
    "index": "int", "controller": "str", "seed": "int", "amplitude": "float", "frequency": "float",
    "offset": "float", "phase": "float", "direction_deg": "float", "speed": "float", "duration": "float",
    "mse_vx_x1000": "float", "mse_vy_x1000": "float", "mse_yaw_rate_x1000": "float", "mse_planar_x1000": "float",
    "fell": "bool",
    "fell_at": "optional", "nan": "bool", "mpc_failures": "int", "wall_time": "float",
    "realtime_factor": "float", "error": "str",
}



# Stores and exports ----------------------------------------------------------------------------

def _export_format(path: Path) -> str:
    if path.suffix not in EXPORT_FORMATS:
        raise ValueError(f"'{path}': a sweep export must end in {' or '.join(EXPORT_FORMATS)} "
                         f"(a store in {' or '.join(STORE_SUFFIXES)})")
    return path.suffix


def _parse(kind: str, text: str):
    if kind == "int":
        return int(text)
    if kind == "float":
        return float(text)
    if kind == "optional":
        return None if text == "" else float(text)
    if kind == "bool":
        if text not in ("True", "False"):
            raise ValueError(f"not a boolean: {text!r}")
        return text == "True"
    return text


def _pyarrow():
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError as error:
        raise ImportError("a .parquet sweep export needs pyarrow: pip install 'drake-a1[parquet]'") from error
    return pyarrow


def _arrow_schema():
    pa = _pyarrow()
    types = {"int": pa.int64(), "float": pa.float64(), "optional": pa.float64(), "bool": pa.bool_(),
             "str": pa.string()}
    return pa.schema([(name, types[kind]) for name, kind in COLUMNS.items()])


def read_sweep(path: str | Path) -> list[dict]:
    """The rows of a sweep store (``.sqlite``, ``.db``) or export (``.csv``, ``.parquet``), typed as
    `COLUMNS` says, in (index, controller) order for a store, file order for an export."""
    path = Path(path)
    if path.suffix in STORE_SUFFIXES:
        with SweepStore(path, COLUMNS) as store:
            return store.rows()
    if _export_format(path) == ".parquet":
        table = _pyarrow().parquet.read_table(path)
        if table.column_names != list(COLUMNS):
            raise ValueError(f"{path}: not a sweep export (columns {table.column_names})")
        return table.to_pylist()
    lines = list(csv.reader(path.read_text(encoding="utf-8").splitlines()))
    if not lines or lines[0] != list(COLUMNS):
        raise ValueError(f"{path}: not a sweep export (header {','.join(lines[0]) if lines else 'missing'})")
    rows = []
    for number, fields in enumerate(lines[1:], 2):
        try:
            if len(fields) != len(COLUMNS):
                raise ValueError(f"{len(fields)} fields for {len(COLUMNS)} columns")
            rows.append({name: _parse(kind, value) for (name, kind), value in zip(COLUMNS.items(), fields)})
        except ValueError as error:
            raise ValueError(f"{path}, line {number}: {error}") from error
    return rows


def check_export_target(path: str | Path) -> Path:
    """`path` as an export target: its extension known, and if it exists, a sweep export (which the
    export replaces); a ValueError otherwise, so that no other file is overwritten."""
    path = Path(path)
    if _export_format(path) == ".parquet":
        _pyarrow()  # missing: said now, not after the runs
    if path.exists():
        try:
            read_sweep(path)
        except (ValueError, OSError, UnicodeDecodeError) as error:
            raise ValueError(f"'{path}' exists and is not a sweep export; refusing to overwrite it") from error
        except Exception as error:  # noqa: BLE001 (pyarrow's own errors for a file that is not Parquet)
            raise ValueError(f"'{path}' exists and is not a sweep export; refusing to overwrite it") from error
    return path


def export_sweep(rows: Sequence[dict] | str | Path, path: str | Path) -> Path:
    """Writes the rows (or a store's rows) to a CSV or Parquet file, whole: to a temporary file first,
    then renamed over `path`. Returns `path`."""
    rows = read_sweep(rows) if isinstance(rows, (str, Path)) else list(rows)
    path = check_export_target(path)
    with replacing(path) as temporary:
        if path.suffix == ".parquet":
            pa = _pyarrow()
            pa.parquet.write_table(pa.Table.from_pylist([{n: r[n] for n in COLUMNS} for r in rows],
                                                        schema=_arrow_schema()), str(temporary))
        else:
            with temporary.open("w", newline="", encoding="utf-8") as file:
                writer = csv.writer(file, lineterminator="\n")
                writer.writerow(list(COLUMNS))
                writer.writerows(["" if row[name] is None else row[name] for name in COLUMNS] for row in rows)
    return path


# The summary ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ControllerCounts:
    """Runs of one controller in a sweep file."""

    controller: str
    runs: int
    falls: int
    nans: int  # runs with a non-finite logged state
    errors: int  # runs that raised
    median_mse_x1000: float  # of SWEEP_METRIC, over the valid runs (no fall, NaN or error)


@dataclass(frozen=True)
class RatioStats:
    """Distribution over scenarios of a controller's 1000 × MSE (SWEEP_METRIC) divided by the
    baseline's, over the scenarios where both runs are valid."""

    controller: str
    scenarios: int
    minimum: float
    median: float
    p90: float
    maximum: float


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep file says about the controllers against the baseline.

    A run is valid when it did not fall, kept its state finite and did not raise. Scenario by
    scenario, periodic is *better* than baseline when both are valid and its MSE is lower, or only
    it is valid; *worse* by more than the tolerance when both are valid and its ratio exceeds the
    tolerance, or only the baseline is valid. Scenarios where neither is valid are not compared.
    """

    counts: list[ControllerCounts]
    ratios: list[RatioStats]  # one per controller other than baseline that has comparable scenarios
    strong_amplitude: float  # N: the threshold of A for `strong_scenarios`
    strong_scenarios: int  # compared scenarios with A ≥ strong_amplitude
    periodic_better_strong: int  # of those, the ones where periodic is better
    tolerance: float  # the allowed periodic / baseline ratio
    compared_scenarios: int  # scenarios where periodic and baseline could be compared
    periodic_worse: list[int]  # indices of the scenarios where periodic is worse than tolerance allows
    largest_ratio: float  # periodic / baseline over valid pairs (NaN if none)
    largest_ratio_index: int | None
    # The project's estimator against the better of the two simple ones, per scenario: compared
    # where it ran and observer or periodic is valid; within where it is valid and its MSE is at
    # most `tolerance` × the lower of theirs.
    adaptive_compared: int = 0
    adaptive_within: int = 0

    @property
    def periodic_better_fraction(self) -> float:
        """Of the compared scenarios with A ≥ strong_amplitude, the fraction where periodic is better."""
        return self.periodic_better_strong / self.strong_scenarios if self.strong_scenarios else math.nan

    @property
    def periodic_within_tolerance(self) -> bool:
        """Periodic ≤ tolerance × baseline in every compared scenario (False if none compared)."""
        return self.compared_scenarios > 0 and not self.periodic_worse

    def markdown(self) -> str:
        lines = ["| controller | runs | falls | NaN | errors | median 1000 × MSE planar |",
                 "| --- | --- | --- | --- | --- | --- |"]
        lines += [f"| {c.controller} | {c.runs} | {c.falls} | {c.nans} | {c.errors} | "
                  + (f"{c.median_mse_x1000:.3f} |" if math.isfinite(c.median_mse_x1000) else "— |")
                  for c in self.counts]
        if self.ratios:
            lines += ["", "| per scenario | scenarios | min | median | p90 | max |",
                      "| --- | --- | --- | --- | --- | --- |"]
            lines += [f"| {r.controller} / baseline | {r.scenarios} | {r.minimum:.3f} | {r.median:.3f} "
                      f"| {r.p90:.3f} | {r.maximum:.3f} |" for r in self.ratios]
        lines.append("")
        if self.strong_scenarios:
            lines.append(f"Periodic below baseline in {self.periodic_better_strong} of {self.strong_scenarios} "
                         f"scenarios with A ≥ {self.strong_amplitude:g} N ({100 * self.periodic_better_fraction:.0f} %).")
        if self.compared_scenarios:
            verdict = "yes" if self.periodic_within_tolerance else (
                "no, not in scenario(s) " + ", ".join(str(i) for i in self.periodic_worse))
            worst = ("" if self.largest_ratio_index is None else
                     f"; largest ratio {self.largest_ratio:.3f} (scenario {self.largest_ratio_index})")
            lines.append(f"Periodic ≤ {self.tolerance:g} × baseline in every compared scenario "
                         f"({self.compared_scenarios}): {verdict}{worst}.")
        if self.adaptive_compared:
            lines.append(f"Adaptive ≤ {self.tolerance:g} × min(observer, periodic) in {self.adaptive_within} of "
                         f"{self.adaptive_compared} scenarios ({100 * self.adaptive_within / self.adaptive_compared:.0f} %).")
        return "\n".join(lines)


def _valid(row: dict) -> bool:
    return not (row["fell"] or row["nan"] or row["error"]) and math.isfinite(row[SWEEP_METRIC])


def summarize_sweep(source: str | Path | Sequence[dict], strong_amplitude: float = 5.0,
                    tolerance: float = 1.05) -> SweepSummary:
    """The summary of a sweep store or export (or of rows as `read_sweep` returns them)."""
    rows = read_sweep(source) if isinstance(source, (str, Path)) else list(source)
    by_run = {(row["index"], row["controller"]): row for row in rows}
    controllers = [c for c in CONTROLLERS if any(row["controller"] == c for row in rows)]
    controllers += sorted({row["controller"] for row in rows} - set(controllers))
    counts = []
    for controller in controllers:
        mine = [row for row in rows if row["controller"] == controller]
        valid = [row[SWEEP_METRIC] for row in mine if _valid(row)]
        counts.append(ControllerCounts(controller=controller, runs=len(mine), falls=sum(r["fell"] for r in mine),
                                       nans=sum(r["nan"] for r in mine), errors=sum(bool(r["error"]) for r in mine),
                                       median_mse_x1000=float(np.median(valid)) if valid else math.nan))
    indices = sorted({row["index"] for row in rows})
    ratios = []
    for controller in controllers:
        values = list(_ratios_to_baseline(by_run, indices, controller).values()) if controller != "baseline" else []
        if values:
            ratios.append(RatioStats(controller=controller, scenarios=len(values), minimum=float(np.min(values)),
                                     median=float(np.median(values)), p90=float(np.percentile(values, 90)),
                                     maximum=float(np.max(values))))
    periodic_ratios = _ratios_to_baseline(by_run, indices, "periodic")
    strong, better, compared, worse = _periodic_against_baseline(by_run, indices, periodic_ratios, strong_amplitude,
                                                                 tolerance)
    largest = max(periodic_ratios, key=periodic_ratios.get) if periodic_ratios else None
    adaptive_compared, adaptive_within = _against_best(by_run, indices, "adaptive", ("observer", "periodic"), tolerance)
    return SweepSummary(counts=counts, ratios=ratios, strong_amplitude=strong_amplitude, strong_scenarios=strong,
                        periodic_better_strong=better, tolerance=tolerance, compared_scenarios=compared,
                        periodic_worse=worse, largest_ratio=periodic_ratios[largest] if largest is not None else math.nan,
                        largest_ratio_index=largest, adaptive_compared=adaptive_compared,
                        adaptive_within=adaptive_within)


def _against_best(by_run: dict, indices: list[int], controller: str, others: tuple[str, ...],
                  tolerance: float) -> tuple[int, int]:
    """(scenarios where `controller` ran and one of `others` is valid, of those the ones where it is
    valid and ≤ `tolerance` × the lowest valid MSE of `others`)."""
    compared = within = 0
    for index in indices:
        mine = by_run.get((index, controller))
        best = [by_run[index, o][SWEEP_METRIC] for o in others if (index, o) in by_run and _valid(by_run[index, o])]
        if mine is None or not best:
            continue
        compared += 1
        within += _valid(mine) and mine[SWEEP_METRIC] <= tolerance * min(best)
    return compared, within


def _ratios_to_baseline(by_run: dict, indices: list[int], controller: str) -> dict[int, float]:
    """Per scenario where both runs are valid: the controller's MSE over the baseline's."""
    pairs = [(by_run.get((i, "baseline")), by_run.get((i, controller))) for i in indices]
    return {base["index"]: other[SWEEP_METRIC] / base[SWEEP_METRIC] for base, other in pairs
            if base and other and _valid(base) and _valid(other) and base[SWEEP_METRIC] > 0}


def _periodic_against_baseline(by_run: dict, indices: list[int], periodic_ratios: dict[int, float],
                               strong_amplitude: float, tolerance: float) -> tuple[int, int, int, list[int]]:
    """(scenarios with A ≥ strong_amplitude, of those where periodic beats the baseline, scenarios
    compared, those where periodic is worse than `tolerance` × the baseline)."""
    strong = better = compared = 0
    worse = []
    for index in indices:
        base, periodic = by_run.get((index, "baseline")), by_run.get((index, "periodic"))
        if not (base and periodic) or not (_valid(base) or _valid(periodic)):
            continue
        compared += 1
        ratio = periodic_ratios.get(index)
        if ratio is None:  # exactly one of the two is valid (or the baseline's MSE is zero)
            is_better, is_worse = _valid(periodic) and not _valid(base), _valid(base) and not _valid(periodic)
        else:
            is_better, is_worse = ratio < 1.0, ratio > tolerance
        if is_worse:
            worse.append(index)
        if base["amplitude"] >= strong_amplitude:
            strong += 1
            better += is_better
    return strong, better, compared, worse
