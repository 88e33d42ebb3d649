from drake_a1.config import Scenario
from diagrams.experiments import PAPER_TABLE1, run_table1


def test_table1_runs_a_changed_base_scenario_in_worker_processes():
    # The base goes to the workers (pydrake's config objects in it do not pickle).
    base = Scenario(duration=1.0)
    base.mpc.horizon = 10
    table = run_table1(workers=1, base=base, rows=PAPER_TABLE1[:1], controllers=("baseline",),
                       progress=lambda line: None)
    (run,) = table.runs
    assert run.controller == "baseline" and not run.fell
    assert abs(run.times[-1] - 1.0) < 0.05  # the base's duration, not the protocol's 30 s
