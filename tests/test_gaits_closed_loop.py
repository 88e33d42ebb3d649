"""Closed loop, every named gait and the switches between them: held without a fall, 10 s each
(the suite "gaits" holds them 20 s), run two at a time."""

import pytest

from drake_a1.config import Scenario
from drake_a1.diagrams._pool import local_pool
from drake_a1.diagrams.cases import GaitCase, gait_scenario

# (duration s, vx m/s, yaw rate rad/s, the segment's gait or None) per segment.
CASES = (
    GaitCase("trot 0.5 / 1.0 m/s", "trot", ((3.0, 0.5, 0.0, None), (7.0, 1.0, 0.0, None))),
    GaitCase("trot turning", "trot", ((10.0, 0.5, 0.5, None),)),
    GaitCase("walk", "walk", ((10.0, 0.3, 0.0, None),)),
    GaitCase("pace", "pace", ((10.0, 0.5, 0.0, None),)),
    GaitCase("bound", "bound", ((10.0, 0.5, 0.0, None),)),
    GaitCase("pronk in place", "pronk", ((10.0, 0.0, 0.0, None),)),
    GaitCase("pronk", "pronk", ((10.0, 0.3, 0.0, None),)),
    GaitCase("flying trot", "flying_trot", ((10.0, 1.5, 0.0, None),)),
    GaitCase("trot → walk → bound → trot", "trot",
             ((2.5, 0.3, 0.0, None), (2.5, 0.3, 0.0, "walk"), (2.5, 0.3, 0.0, "bound"), (2.5, 0.3, 0.0, "trot"))),
    # Every gait in turn, 1.25 s each; the stand commanded to stay (a stand cannot follow a velocity).
    GaitCase("every gait in turn", "trot", tuple((1.25, 0.0 if gait == "stand" else 0.3, 0.0, gait) for gait in (
        None, "pronk", "flying_trot", "stand", "walk", "pace", "bound", "trot"))),
)
NAMES = [case.name for case in CASES]
# "Tracks the command": an RMS error of 0.1 m/s in vx (0.1 rad/s in the yaw rate of the turn).
MAX_MSE_X1000 = 10.0
# The CoM height, m: within 2 cm of the command on average, hops and flights included.
MAX_HEIGHT_ERROR = 0.02


def _run(case: GaitCase) -> dict:
    from drake_a1.diagrams.simulation import run_scenario

    result = run_scenario(gait_scenario(case, Scenario()), progress_interval=0)
    summary = result.summary
    return {"fell": summary.fell, "fell_at": summary.fell_at, "duration": summary.duration,
            "failures": summary.mpc_failures, "vx": summary.mse_vx_x1000, "yaw_rate": summary.mse_yaw_rate_x1000,
            "height": summary.mean_com_height, "commanded_height": result.scenario.mpc.body_height,
            "distance": float(result.body_state[3, -1] - result.body_state[3, 0])}


@pytest.fixture(scope="module")
def runs():
    with local_pool(2, len(CASES)) as pool:
        figures = dict(zip(NAMES, pool.map(_run, CASES)))
    for name, figure in figures.items():
        print(f"\n[{name}] " + ", ".join(f"{key} {value:.4g}" if isinstance(value, float) else f"{key} {value}"
                                          for key, value in figure.items()))
    return figures


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_each_gait_is_held_and_tracks_the_command(runs, name):
    figure = runs[name]
    assert not figure["fell"], f"fell at {figure['fell_at']} s"
    assert figure["duration"] == pytest.approx(10.0, abs=0.01)
    assert figure["failures"] == 0
    assert figure["vx"] <= MAX_MSE_X1000
    assert abs(figure["height"] - figure["commanded_height"]) <= MAX_HEIGHT_ERROR
    if name == "trot turning":
        assert figure["yaw_rate"] <= MAX_MSE_X1000


@pytest.mark.slow
def test_the_gaits_go_where_they_are_commanded(runs):
    # Along x (W), from the command's integral less the 1 m/s² ramps: a pronk in place stays, the
    # flying trot covers most of 15 m. The turn goes round a circle (not checked here).
    assert abs(runs["pronk in place"]["distance"]) < 0.2
    assert runs["flying trot"]["distance"] == pytest.approx(1.5 * 10.0 - 1.5 ** 2 / 2 - 1.5 * 0.26, rel=0.1)
    assert runs["walk"]["distance"] == pytest.approx(0.3 * 10.0, rel=0.15)
    for name in ("pace", "bound"):
        assert runs[name]["distance"] == pytest.approx(0.5 * 10.0, rel=0.15)
    assert runs["trot → walk → bound → trot"]["distance"] == pytest.approx(0.3 * 10.0, rel=0.15)
