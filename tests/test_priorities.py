"""Dynamic priorities (issue 23, item 6): a goal-directed client that raises its priority
near the goal (``sim/priorities.py``), through :meth:`ClientContext.set_priority`.

Experiment 2 and the priorities scenario are the same run, record for record, until the goal
client first sends from within 1.5 m of the goal; in the lab on seed 1 that command is a turn
that collision avoidance's running reaction held off at priority 5 and that wins its window
at priority 1.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from des_robot import goal_directed
from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario
from des_robot.trace.records import Trace
from des_robot.trace.summary import server_log

ROOT = Path(__file__).resolve().parent.parent
GOAL = "goal-directed"


def _records(name: str, seed: int, until: float = 70.0) -> list[dict]:
    sc = load_scenario(ROOT / "sim" / f"{name}.py")
    trace = Trace()
    prepare(sc, world="lab", seed=seed, trace=trace).sim.run(until)
    return trace.records


@pytest.fixture(scope="module")
def runs():
    return _records("experiment2", 1), _records("priorities", 1)


def test_the_server_log_shows_both_priorities_of_the_goal_client(runs):
    _, raised = runs
    log = server_log(raised)  # "time  selected  sender  prio  losers" lines
    prios = set(re.findall(rf"{GOAL} +(\d+)  ", log))
    assert prios == {"5", "1"}
    assert re.search(rf"TURN-RIGHT 77.11 +{GOAL} +1  ", log)  # the raised turn, selected
    sent = {r["priority"] for r in raised if r["kind"] == "command" and r["client"] == GOAL}
    assert sent == {5, 1}


def test_the_raised_priority_wins_the_window_it_lost_before(runs):
    plain, raised = runs
    i = next(k for k, (a, b) in enumerate(zip(plain, raised, strict=False)) if a != b)
    first, then = plain[i], raised[i]
    # the runs part at the goal client's first command near the goal: the same turn ...
    assert first["kind"] == then["kind"] == "command"
    assert first["client"] == then["client"] == GOAL
    assert (first["command"], first["arg"]) == (then["command"], then["arg"])
    assert (first["priority"], then["priority"]) == (5, 1)
    # ... held off by collision avoidance's running reaction at 5, selected at 1
    held = next(r for r in plain[i + 1:] if r["kind"] in ("held", "select"))
    assert held["kind"] == "held"
    assert held["client"] == "collision-avoidance"
    assert [lo["client"] for lo in held["losers"]] == [GOAL]
    won = next(r for r in raised[i + 1:] if r["kind"] in ("held", "select"))
    assert (won["kind"], won["client"], won["command"]) == ("select", GOAL, then["command"])
    # and no command at the raised priority is ever held off
    assert not any(lo["client"] == GOAL and lo["priority"] == 1
                   for r in raised if r["kind"] == "held" for lo in r["losers"])


def test_far_from_the_goal_the_client_keeps_its_own_priority():
    plain = _records("experiment2", 0, until=30.0)
    raised = _records("priorities", 0, until=30.0)
    assert plain == raised  # seed 0 starts farther than 1.5 m from the goal


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"near": 1.0}, "give near and near_priority together"),
    ({"near": -1.0, "near_priority": 1}, "near must be a positive number"),
    ({"near": 1.0, "near_priority": 11}, "outside 1..10"),
])
def test_bad_near_arguments_are_refused_with_one_line(kwargs, match):
    with pytest.raises(ValueError, match=match):
        goal_directed(**kwargs)


def test_the_report_entry_shows_the_raised_command_and_a_row_per_case(tmp_path):
    from des_robot.paper.priorities import priority_entries

    (entry,) = priority_entries(tmp_path, seeds=(1,), workers=1, until=70.0)
    assert (tmp_path / entry.images[0]).is_file()
    table = [ln for ln in entry.markdown.splitlines() if ln.startswith("| ")]
    assert len(table) == 1 + 4  # header and two scenarios in two worlds
    assert re.search(rf"TURN-RIGHT 77.11 +{GOAL} +1  ", entry.markdown)
    assert "60.732 s" in entry.text
    lab = [ln for ln in table if "| lab |" in ln]
    held = [int(ln.rstrip(" |").rsplit("| ", 1)[1]) for ln in lab]
    assert held[0] > held[1]  # held off at 5 in experiment 2, not once raised
