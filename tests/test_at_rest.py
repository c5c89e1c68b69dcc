"""Collision avoidance at rest (issue 23): ``collision_avoidance(at_rest=STATE)``.

With a supervisor that refuses the forward command while the front reads close
(``sim/hold_stop.py``'s hold-stop), a LABMATE at rest facing a wall waits for ever: Table 1
has no rows for IDLE and the navigator sends only GO-FRWD. With ``at_rest="FORWARD"`` the
table's FORWARD rows answer at rest while the front reads close, and the robot turns away.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from des_robot import collision_avoidance
from des_robot.errors import ModelLoadError
from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario
from des_robot.runtime.avoidance import AvoidanceConfig
from des_robot.trace.summary import travelled

ROOT = Path(__file__).resolve().parent.parent
HOLD_STOP = load_scenario(ROOT / "sim" / "hold_stop.py")
FACING_THE_WALL = (0.8, 5.0, 180.0)  # the lab's west wall 0.42 m ahead of the front sonars


def _run(at_rest, *, seed=0, until=30.0):
    sc = dataclasses.replace(HOLD_STOP, until=until, start=FACING_THE_WALL, clients=[
        c.with_args(at_rest=at_rest) if c.factory is collision_avoidance else c
        for c in HOLD_STOP.clients])
    sim = prepare(sc, seed=seed).sim
    sim.run(until)
    return sim.trace.records


@pytest.mark.parametrize("seed", [0, 5])
def test_without_at_rest_a_robot_facing_a_wall_waits_for_ever(seed):
    recs = _run(None, seed=seed)
    assert travelled(recs) == 0.0
    assert not [r for r in recs if r["kind"] == "select"]
    assert len([r for r in recs if r["kind"] == "disabled"]) >= 50  # GO-FRWD every 0.5 s


@pytest.mark.parametrize("seed", [0, 5])
def test_with_at_rest_it_turns_away_from_rest_and_travels(seed):
    recs = _run("FORWARD", seed=seed)
    first = next(r for r in recs if r["kind"] == "select")
    state_then = [r["to"] for r in recs if r["kind"] == "state" and r["t"] <= first["t"]]
    assert first["client"] == "collision-avoidance"
    assert first["command"] in ("TURN-LEFT", "TURN-RIGHT")
    assert (state_then[-1] if state_then else "IDLE") == "IDLE"  # answered at rest
    assert not [r for r in recs if r["kind"] == "collision"]
    assert travelled(recs) > 2.0
    # the supervisor still holds: no forward command is stepped while the front is close
    front = "f"
    for r in recs:
        if r["kind"] == "sensor" and r["sensor"] == "LS-FRWD":
            front = r["band"]
        elif r["kind"] == "state" and r["cause"] == "GO-FRWD":
            assert front == "f", r


def test_at_rest_is_checked_against_the_table_and_the_model():
    with pytest.raises(ModelLoadError, match="at_rest='IDLE' is not a state table 'table1' "
                                             "reacts in"):
        prepare(dataclasses.replace(HOLD_STOP, until=1.0, clients=[
            collision_avoidance(at_rest="IDLE")]), seed=0)
    no_look = collision_avoidance(at_rest="FORWARD", ahead={"BACKWARD": "d_bkwd"})
    with pytest.raises(ModelLoadError, match="needs the input that looks ahead in it"):
        prepare(dataclasses.replace(HOLD_STOP, until=1.0, clients=[no_look]), seed=0)
    sim = prepare(dataclasses.replace(HOLD_STOP, until=1.0), seed=0).sim
    t1 = sim.model.tables["table1"]
    with pytest.raises(ValueError, match="at_rest must be"):
        AvoidanceConfig(t1, sim.model.inputs_of("table1"), at_rest=("IDLE", "d_frwd"))
    with pytest.raises(ValueError, match="at_rest must be"):
        AvoidanceConfig(t1, sim.model.inputs_of("table1"), at_rest=("FORWARD", "nose"))
    ok = AvoidanceConfig(t1, sim.model.inputs_of("table1"), at_rest=("FORWARD", "d_frwd"))
    assert ok.at_rest == ("FORWARD", "d_frwd")
