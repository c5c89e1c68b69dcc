"""Experiments 1 and 2 over seeds 0-9 (``des_robot.experiments.seeds``): what the runs must show.

The scenarios read the sonar with noise (1 % Gaussian, 1 % dropouts), so the seeds give
genuinely different runs. The free figures (close band, turn angles, open-side rule, periods,
the server's window) were tuned on seeds 100-139 under that noise (docs/simulation.md);
seeds 0-9 were not used for tuning.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario
from des_robot.experiments.seeds import Variant, ablation, run_seeds, spread
from des_robot.trace.summary import server_log

ROOT = Path(__file__).resolve().parent.parent
SEEDS = range(10)


@pytest.fixture(scope="module", params=["lab", "hallway"])
def experiment1(request):
    return request.param, run_seeds(ROOT / "sim" / "experiment1.py", request.param, SEEDS)


@pytest.fixture(scope="module", params=["lab", "hallway"])
def experiment2(request):
    return request.param, run_seeds(ROOT / "sim" / "experiment2.py", request.param, SEEDS)


def test_experiment1_travels_safely_and_the_server_arbitrates(experiment1):
    # one test per world, so that each world's ten runs are made once (by one xdist worker)
    world, rows = experiment1
    assert [r["collisions"] for r in rows] == [0] * 10
    # no 120 s window after the first minute in a box of 2 m diagonal
    assert [r["stuck"] for r in rows] == [0] * 10
    if world == "lab":
        assert min(r["cells_visited"] for r in rows) >= 80
    else:  # down the corridor and into its second leg, near the middle on straight runs
        assert min(r["y_max"] for r in rows) >= 8.0
        assert max(r["centre_offset"] for r in rows) <= 0.35
    # windows with two commands or more (a winner and notified losers in server.log) in
    # every run, and later lower-priority commands held off by a running motion
    counts = [r["contested"] for r in rows]
    assert min(counts) >= 3
    assert min(r["held_windows"] for r in rows) >= 3
    # with sonar noise the ten runs are ten samples, not one run repeated
    assert load_scenario(ROOT / "sim" / "experiment1.py").noise
    assert len({r["distance"] for r in rows}) == 10
    assert len({r["cells_visited"] for r in rows}) >= 4


def test_experiment2_reaches_the_goal_without_collision(experiment2):
    _, rows = experiment2
    assert [r["collisions"] for r in rows] == [0] * 10
    assert sum(r["goal_reached"] for r in rows) >= 9
    assert len({r["goal_time"] for r in rows}) >= 3  # different runs, not one repeated


def test_server_log_names_winners_and_notified_losers():
    prep = prepare(load_scenario(ROOT / "sim" / "experiment1.py"), world="lab", seed=0)
    prep.sim.run(600.0)
    log = server_log(prep.sim.trace.records)
    contested = [line for line in log.splitlines()[1:] if line.rstrip().endswith(")")
                 and "(running)" not in line]
    held = [line for line in log.splitlines() if "(running)" in line]
    assert contested
    assert held
    assert all("navigator, 9" in line for line in held)


def test_equal_priorities_are_a_variant_of_the_same_scenario():
    from des_robot import collision_avoidance, navigator

    rows = run_seeds(ROOT / "sim" / "experiment1.py", "lab", [0], until=60.0,
                     variant=Variant("equal", [collision_avoidance(priority=5),
                                               navigator(priority=5, period=0.9)]))
    assert rows[0]["held_windows"] == 0  # nothing outranks anything: nothing is held
    assert spread(rows, "distance") is not None
    assert spread([], "distance") is None


def test_ablations_vary_the_scenarios_own_recipes():
    from des_robot import custom

    clients = load_scenario(ROOT / "sim" / "experiment2.py").clients
    ca = clients[0]
    printed = ablation("printed-table", clients).clients
    assert printed[0].args == {**ca.args, "mirror": False}  # every other figure kept
    assert printed[1:] == list(clients[1:])
    assert [c.spec(_model()).priority for c in ablation("equal-priorities", clients).clients] \
        == [5, 5, 5]
    assert [c.name for c in ablation("no-avoidance", clients).clients] == [
        "goal-directed", "navigator"]
    assert ablation("reaction-hold", clients).hold == "reaction"
    with pytest.raises(ValueError, match="ablation 'lock' must be one of"):
        ablation("lock", clients)
    with pytest.raises(TypeError, match="custom recipe cannot be varied"):
        custom("probe", lambda ctx: iter(()), priority=5).with_args(priority=3)


def _model():
    return prepare(load_scenario(ROOT / "sim" / "experiment2.py"), world="lab", seed=0).model
