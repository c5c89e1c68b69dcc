"""The simulator and a live run compose the same parts: the same faults give the same records.

The same short scenario runs in the simulator (``des-robot run``) and live over the local
transport (``des-robot live --transport local``), through the fault cases where the two
used to differ (a bump, a touch where the robot has no bumper, a client that raises, stale
commands): each case must give the same kinds of record and the same sequence of states.
Times differ (live runs on the wall clock), so they are not compared. Live runs are slow
(processes start and run in wall-clock time): the slow mark.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from des_robot.experiments.run import run_scenario
from des_robot.trace import read_trace

ROOT = Path(__file__).resolve().parent.parent
LABMATE = ROOT / "models" / "labmate.py"

ROOM = {"name": "box", "units": "m", "boundary": [[0, 0], [2.6, 0], [2.6, 2], [0, 2]],
        "obstacles": [], "poses": {"start": [0.7, 1.0, 0]}}
"""A small room: the robot, started facing the east wall 1.5 m away, drives into it."""

NO_BUMPERS = f'''
import dataclasses

from des_robot import Bumpers
from des_robot.core.loader import load_model


def _without_bumpers():
    labmate = load_model({str(LABMATE)!r})
    return dataclasses.replace(labmate, name="labmate-no-bumpers",
                               robot=dataclasses.replace(labmate.robot, bumpers=Bumpers(sides=())))


model = _without_bumpers()
'''
"""The LABMATE with no bumpers: a touch stops the drive and steps nothing (no exit, no DONE)."""

SCENARIO = '''
from des_robot import Scenario, custom, navigator
from des_robot.runtime.faults import FaultOptions


def resetter(ctx):
    """Once a fault state is broadcast, wait a little and send the robot's reset command."""
    reset = ctx.bound("reset")
    while True:
        b = yield ctx.next_broadcast()
        if b.state in ctx.fault_states:
            yield ctx.env.timeout(0.5)
            ctx.send(reset)


def crasher(ctx):
    yield ctx.env.timeout(1.0)
    raise RuntimeError("a client that raises")


scenario = Scenario(
    "parity", model={model!r}, world="box.json", start="start", until={until},
    clients=[navigator(period=0.5), custom("resetter", resetter, priority=3){extra}],
    faults=FaultOptions(on_client_error="isolate"{faults}), timing={timing},
)
'''

CASES = {
    # the front bumper fires: emergency, FAULT, RESET, again and again against the wall
    "bump": {"model": "labmate", "extra": "", "faults": "", "timing": {}, "until": 12.0,
             "states": 4},
    # no bumper and no touch event: the touch steps nothing (never DONE: the state stays
    # FORWARD), and the navigator's next GO-FRWD starts the robot again
    "touch without a bumper": {"model": "nobumpers", "extra": "", "faults": "", "timing": {},
                               "until": 10.0, "states": 1},
    # a client that raises is isolated, in both, with a client_failed record
    "client raises": {"model": "labmate",
                      "extra": ', custom("crasher", crasher, priority=8)', "faults": "",
                      "timing": {}, "until": 12.0, "states": 4},
    # every command is older than max_age when its window closes: all are stale
    "stale commands": {"model": "labmate", "extra": "", "faults": ", max_age=0.01",
                       "timing": {"server_window": 0.05}, "until": 4.0, "states": 0},
}


def _scenario(tmp_path: Path, case: dict) -> Path:
    (tmp_path / "box.json").write_text(json.dumps(ROOM), encoding="utf-8")
    model = LABMATE
    if case["model"] == "nobumpers":
        model = tmp_path / "nobumpers.py"
        model.write_text(NO_BUMPERS, encoding="utf-8")
    path = tmp_path / "parity.py"
    path.write_text(SCENARIO.format(model=str(model), extra=case["extra"],
                                    faults=case["faults"], timing=case["timing"],
                                    until=case["until"]), encoding="utf-8")
    return path


def _states(records: list[dict]) -> list[tuple[str, str, str]]:
    return [(r["from"], r["to"], r["cause"]) for r in records if r["kind"] == "state"]


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_the_simulator_and_a_live_run_give_the_same_records(tmp_path: Path, name: str) -> None:
    case = CASES[name]
    path = _scenario(tmp_path, case)
    run_scenario(path, tmp_path / "sim", plots=False)
    sim = list(read_trace(tmp_path / "sim" / "trace.jsonl"))
    done = subprocess.run([sys.executable, "-m", "des_robot.cli", "live", str(path),
                           "--transport", "local", "--out", str(tmp_path / "live")],
                          capture_output=True, text=True, timeout=240, check=False)
    assert done.returncode == 0, done.stderr
    live = list(read_trace(tmp_path / "live" / "trace.jsonl"))
    kinds_sim = {r["kind"] for r in sim}
    kinds_live = {r["kind"] for r in live}
    assert kinds_sim == kinds_live, (f"only simulated: {sorted(kinds_sim - kinds_live)}; "
                                     f"only live: {sorted(kinds_live - kinds_sim)}")
    n = case["states"]
    assert len(_states(sim)) >= n
    assert _states(live)[:n] == _states(sim)[:n]
    if name == "client raises":
        (failed,) = [r for r in live if r["kind"] == "client_failed"]
        assert failed["client"] == "crasher"
        assert "parity.py:" in failed["message"], "live names the user's file:line too"
    if name == "touch without a bumper":
        assert not [r for r in sim + live if r["kind"] == "emergency"]
        for recs in (sim, live):
            hits = [r for r in recs if r["kind"] == "collision"]
            assert len(hits) >= 2
            assert all(h["bumper"] is None for h in hits)
            assert _states(recs) == [("IDLE", "FORWARD", "GO-FRWD")]
            assert not [r for r in recs if r["kind"] == "broadcast" and r["command"] == "DONE"]
    if name == "stale commands":
        assert not _states(sim)
        assert not _states(live)
