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
