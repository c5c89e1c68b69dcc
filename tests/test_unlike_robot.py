"""A LABMATE under other names: the stock clients ask the robot, so it runs the same.

The model file ``models/labmate.py`` is copied with every command, state and event renamed
("GO-FRWD" is "AHEAD", "STOP" is "HALT", "TURN-LEFT" is "SPIN-L", "IDLE" is "REST",
"FORWARD" is "MOVING", "FAULT" is "ESTOP", ...). The experiments' clients (collision
avoidance, the navigator, the goal-directed client, the monitor and the map builder, the
logical-sensor requests) then drive it exactly as they drive the LABMATE: the same trace,
record for record, once the names are mapped back. A client that named a LABMATE command or
state would refuse the renamed robot, or drive it differently.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from des_robot.core.loader import load_model
from des_robot.experiments.build import build_simulation, prepare
from des_robot.experiments.resolve import Overrides, resolve
from des_robot.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
RENAMED = {
    "GO-FRWD": "AHEAD", "GO-BKWD": "REVERSE", "TURN-LEFT": "SPIN-L", "TURN-RIGHT": "SPIN-R",
    "STOP": "HALT", "RESET": "REARM", "READ-SONAR": "PING", "GET-POSITION": "WHERE",
    "IDLE": "REST", "FORWARD": "MOVING", "BACKWARD": "BACKING", "LEFT": "SPINNING-L",
    "RIGHT": "SPINNING-R", "FAULT": "ESTOP", "BUMP": "KNOCK", "DONE": "FINISHED",
}
"""Each LABMATE name and the renamed robot's."""
BACK = {new: old for old, new in RENAMED.items()}


def _swap(names: dict[str, str]) -> re.Pattern[str]:
    # whole names only: not the LEFT of LS-LEFT, nor the BUMP of BUMPED
    alternatives = "|".join(re.escape(n) for n in sorted(names, key=len, reverse=True))
    return re.compile(rf"(?<![\w-])({alternatives})(?![\w-])")


TO_NEW, TO_OLD = _swap(RENAMED), _swap(BACK)


def _mapped(value: object) -> object:
    """A trace record's value with the renamed robot's names turned back into the LABMATE's."""
    if isinstance(value, str):
        return TO_OLD.sub(lambda m: BACK[m.group(1)], value)
    if isinstance(value, list):
        return [_mapped(v) for v in value]
    if isinstance(value, dict):
        return {k: _mapped(v) for k, v in value.items()}
    return value


@pytest.fixture(scope="module")
def unlike(tmp_path_factory):
    text = (ROOT / "models" / "labmate.py").read_text(encoding="utf-8")
    path = tmp_path_factory.mktemp("unlike") / "unlike.py"
    path.write_text(TO_NEW.sub(lambda m: RENAMED[m.group(1)], text), encoding="utf-8")
    model = load_model(path)
    names = {*model.commands, *model.automaton.states, *model.automaton.events}
    assert not names & set(RENAMED), "the renamed robot still has LABMATE names"
    assert {"AHEAD", "HALT", "SPIN-L", "REST", "MOVING", "ESTOP"} <= names
    return model


@pytest.mark.parametrize(("experiment", "until"), [("experiment1", 60.0),
                                                    ("experiment2", 120.0),
                                                    ("experiment3", 60.0),
                                                    ("experiment4", 60.0)])
def test_the_experiments_clients_drive_a_robot_named_unlike_the_labmate(unlike, experiment,
                                                                         until):
    sc = load_scenario(ROOT / "sim" / f"{experiment}.py")
    prep = prepare(sc)  # the LABMATE's run, and where it starts and goes
    sim = build_simulation(resolve(sc, Overrides(model=unlike)))
    prep.sim.run(until)
    sim.run(until)
    records = sim.trace.records
    sent = {r["command"] for r in records if r["kind"] == "command"}
    assert sent, "no client sent a command"
    assert not sent & set(RENAMED), f"a client sent a LABMATE command: {sent & set(RENAMED)}"
    assert not [r for r in records if r["kind"] == "collision"]
    lab = [json.loads(json.dumps(r)) for r in prep.sim.trace.records]
    assert [_mapped(json.loads(json.dumps(r))) for r in records] == lab
    if experiment == "experiment2":  # the goal-directed client took it to the goal
        assert sim.goal_time is not None
        assert {"WHERE", "AHEAD"} <= sent
        assert sent & {"SPIN-L", "SPIN-R"}
