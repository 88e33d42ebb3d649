import pytest

from drake_a1.config import Scenario
from drake_a1.diagrams.experiments import PAPER_TABLE1, protocol_scenario, run_table1
from drake_a1.diagrams.simulation import run_scenario

ROW = next(r for r in PAPER_TABLE1 if (r.frequency, r.offset, r.amplitude) == (0.33, -10.0, 15.0))


def test_table1_runs_a_changed_base_scenario_in_worker_processes():
    # The base goes to the workers (pydrake's config objects in it do not pickle) and is the one
    # they run: the worker's figure is the figure of the same scenario run here, and not that of
    # the default horizon.
    base = Scenario(duration=1.5)
    base.mpc.horizon = 10
    table = run_table1(workers=1, base=base, rows=PAPER_TABLE1[:1], controllers=("baseline",),
                       progress=lambda line: None)
    (run,) = table.runs
    assert run.controller == "baseline" and not run.fell
    assert abs(run.times[-1] - 1.5) < 0.05  # the base's duration, not the protocol's 30 s
    here = run_scenario(protocol_scenario(PAPER_TABLE1[0], "baseline", base), progress_interval=0).summary
    assert run.mse == pytest.approx(here.mse_vx_x1000, rel=1e-9)
    base.mpc.horizon = 16
    default = run_scenario(protocol_scenario(PAPER_TABLE1[0], "baseline", base), progress_interval=0).summary
    assert run.mse != pytest.approx(default.mse_vx_x1000, rel=1e-6)


@pytest.mark.slow
def test_a_row_of_table1_with_its_four_controllers():
    # Row (0.33 Hz, −10 N, 15 N), the protocol, 30 s each (docs/results/table1.md has its figures);
    # the paper's ordering on this row: periodic < static < baseline.
    table = run_table1(workers=2, rows=[ROW], progress=lambda line: None)
    mse = {run.controller: run.mse for run in table.runs}
    print(f"\nrow {ROW.label}: {mse}")
    assert not any(run.fell for run in table.runs)
    assert mse["periodic"] < mse["static"] < mse["baseline"]
    assert mse["oracle"] < mse["static"]
    assert mse["baseline"] / mse["periodic"] >= ROW.ratio
    assert mse["periodic"] <= 1.1 * mse["oracle"]


def test_every_run_of_table1_is_checked_before_the_first():
    import time

    from drake_a1.diagrams.experiments import run_table1, table1_base, table1_base_from_text
    from drake_a1.estimator_config import AdaptiveEstimator

    # Valid for every column but adaptive, whose estimator config it is.
    base = table1_base()
    base.controller, base.estimator = "adaptive", AdaptiveEstimator(window=1e9)
    start = time.perf_counter()
    with pytest.raises(ValueError, match="Table 1, row f=0.33Hz ds=0N A=15N, adaptive: .*window"):
        run_table1(base=base, workers=1)
    assert time.perf_counter() - start < 5.0
    with pytest.raises(ValueError, match="--scenario_text sets duration: Table 1 sets duration, command"):
        table1_base_from_text("{duration: 5}")
    assert table1_base_from_text("{mpc: {horizon: 12}}").mpc.horizon == 12


def test_table1_on_another_robot_runs_its_profile_and_names_it():
    from drake_a1.config import robot_scenario
    from drake_a1.diagrams.experiments import table1_base, table1_base_from_text

    base = table1_base("go2")
    assert base.robot == "go2" and base.mpc.preset == "paper" and base.duration == 30.0
    assert base.mpc.body_height == robot_scenario("go2").mpc.body_height != Scenario().mpc.body_height
    assert table1_base_from_text("{mpc: {horizon: 12}}", "go1").robot == "go1"
    short = table1_base("go1")
    short.duration = 1.5
    table = run_table1(workers=1, base=short, rows=PAPER_TABLE1[:1], controllers=("baseline",),
                       progress=lambda line: None)
    assert table.robot == "go1" and not table.runs[0].fell
    assert table.markdown().splitlines()[-1].startswith("On the Go1: 1000 × MSE")
