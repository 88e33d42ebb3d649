"""What docs/method.md ("Sensing") reads in the generated reports of the controllers on the state
estimate: `drake-a1 table1 --state-estimator kalman --report docs/results` (table1_kalman.md) beside
the ground-truth Table 1 (table1.md), `drake-a1 cases sensing --report docs/results` and
`drake-a1 estimate --report docs/results` (sensing_estimate.json)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results"
CONTROLLERS = ("static", "periodic", "baseline", "oracle", "observer", "adaptive")


def _table1(name: str) -> dict[tuple[float, float, float], dict[str, float]]:
    lines = [line for line in (RESULTS / name).read_text().splitlines() if line.startswith("|")]
    assert (RESULTS / name).read_text().splitlines()[2].startswith("drake-a1 ")  # stamped
    header = [cell.strip() for cell in lines[0].strip("|").split("|")]
    column = {}
    for i, cell in enumerate(header):
        column.setdefault(cell, i)  # the measured columns come first, the paper's after them
    rows = {}
    for line in lines[2:]:
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        key = tuple(float(cells[column[name]]) for name in ("f (Hz)", "d_s (N)", "A (N)"))
        rows[key] = {name: float(cells[column[name]]) for name in CONTROLLERS}
        rows[key]["paper_ratio"] = float(cells[-1])
        rows[key]["ratio"] = float(cells[column["baseline/periodic"]])
    return rows


@pytest.fixture(scope="module")
def tables():
    return _table1("table1_kalman.md"), _table1("table1.md")


def test_table1_on_the_estimate_is_stamped_with_its_command(tables):
    assert "--state-estimator kalman" in (RESULTS / "table1_kalman.md").read_text().splitlines()[2]
    kalman, truth = tables
    assert set(kalman) == set(truth) and len(kalman) == 6


def test_on_the_estimate_the_adaptive_estimator_keeps_half_the_baseline_and_its_own_figure(tables):
    kalman, truth = tables
    for row, value in kalman.items():
        if row[2] >= 10.0:
            assert value["adaptive"] <= 0.5 * value["baseline"], row
            assert value["adaptive"] <= 1.5 * truth[row]["adaptive"], row


def test_on_the_estimate_every_ordering_of_table1_holds(tables):
    kalman, _ = tables
    for row, value in kalman.items():
        measured = {name: value[name] for name in CONTROLLERS}
        if row[2] > 0:
            assert value["periodic"] < 0.5 * value["baseline"], row
            assert value["ratio"] > value["paper_ratio"], row
        else:  # the paper's: its three controllers alike under a constant push, and no estimator worse
            paper = [value[name] for name in ("static", "periodic", "baseline")]
            assert max(paper) < 1.2 * min(paper), row
            assert max(measured.values()) < 1.2 * min(paper), row


def test_the_sensing_suite_runs_every_controller_on_every_case_and_none_falls():
    records = json.loads((RESULTS / "cases_sensing.json").read_text())["records"]
    cases = {record["case"] for record in records}
    assert len(cases) == 4 and sum("kalman" in case for case in cases) == 3
    assert {(record["case"], record["controller"]) for record in records} == {
        (case, controller) for case in cases for controller in CONTROLLERS}
    assert not any(record["fell"] for record in records)


def test_on_the_estimate_the_adaptive_estimators_planar_error_is_within_twice_the_oracles():
    records = json.loads((RESULTS / "cases_sensing.json").read_text())["records"]
    planar = {(r["case"], r["controller"]): r["mse_planar_x1000"] for r in records}
    for case in {r["case"] for r in records if "kalman" in r["case"]}:
        assert planar[(case, "adaptive")] <= 2.0 * planar[(case, "oracle")], case


def test_on_the_30_s_protocol_every_controllers_estimate_is_within_the_bounds():
    # `drake-a1 estimate --report docs/results`: the protocol pushed and undisturbed, every controller.
    records = json.loads((RESULTS / "sensing_estimate.json").read_text())["records"]
    assert {(r["case"], r["controller"]) for r in records} == {
        (case, controller) for case in {r["case"] for r in records} for controller in CONTROLLERS}
    assert len(records) == 2 * len(CONTROLLERS)
    for record in records:
        assert not record["fell"], record
        assert record["horizontal_velocity"] <= 0.03, record
        assert record["height"] <= 0.01, record
        assert record["roll_deg"] <= 0.5 and record["pitch_deg"] <= 0.5, record
