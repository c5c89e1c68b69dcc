"""Mover scripts (issue 23, item 1: movers "moved by a scenario hook"): ``Scenario(scripts=[...])``.

``sim/deadlock.py``'s crate ahead (``helper``) is scripted by its world to be pushed north at
30 s. A script that sends it on at 10 s instead replaces that path from then on: the mover's
records say so, and the robot the supervisor held goes on 20 s earlier.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from des_robot.errors import DeclarationError, ModelLoadError
from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
DEADLOCK = load_scenario(ROOT / "sim" / "deadlock.py", {"until": 30.0})


def push_early(env, movers):
    """At 10 s push the crate ahead 1.9 m north at 0.3 m/s (the world's own push, 20 s early)."""
    yield env.timeout(10.0)
    helper = movers["helper"]
    x, y = helper.position(env.now)
    helper.go([(x, y + 1.9)], 0.3)


def _first_forward(recs):
    return next((r["t"] for r in recs if r["kind"] == "state" and r["cause"] == "GO-FRWD"),
                None)


@pytest.mark.parametrize("seed", [0, 4])
def test_a_script_moves_the_mover_and_the_held_robot_goes_on_sooner(seed):
    scripted = dataclasses.replace(DEADLOCK, scripts=[push_early])
    plain, pushed = (prepare(sc, seed=seed).sim for sc in (DEADLOCK, scripted))
    for sim in (plain, pushed):
        sim.run(30.0)
    moves = [r for r in pushed.trace.records if r["kind"] == "mover" and r["t"] > 0]
    assert moves[0]["t"] == pytest.approx(10.0)
    assert moves[0]["v"] == pytest.approx(0.3)
    assert moves[0]["mover"] == "helper"
    assert _first_forward(plain.trace.records) is None  # held until the world's push at 30 s
    first = _first_forward(pushed.trace.records)
    assert first is not None
    assert 10.0 < first < 20.0
    assert not [r for r in pushed.trace.records if r["kind"] == "collision"]


def test_scripts_are_checked():
    with pytest.raises(DeclarationError, match=r"scripts\[1\] is 42, not a function"):
        dataclasses.replace(DEADLOCK, scripts=[push_early, 42])
    with pytest.raises(DeclarationError, match="scripts must be a list"):
        dataclasses.replace(DEADLOCK, scripts=push_early)
    no_movers = dataclasses.replace(DEADLOCK, world="lab", start="start", scripts=[push_early])
    with pytest.raises(ModelLoadError, match=r"mover script.* world 'lab' has no movers"):
        prepare(no_movers, seed=0)


def test_a_mover_sent_faster_than_declared_still_touches_the_robot(tmp_path):
    """The fleet watches pairs within a distance made of each entity's top speed; a script that
    sends a mover faster than its world declares must widen it, or the mover passes through."""
    import json

    world = {"name": "runway", "units": "m", "boundary": [[0, 0], [20, 0], [20, 4], [0, 4]],
             "obstacles": [], "poses": {"start": [2.0, 2.0, 0]},
             "movers": [{"name": "cart", "box": [0.6, 0.6], "path": [[15.0, 2.0], [16.0, 2.0]],
                         "speed": 0.1, "start": 100.0}]}
    path = tmp_path / "runway.json"
    path.write_text(json.dumps(world))

    def rush(env, movers):
        yield env.timeout(1.0)
        movers["cart"].go([(1.0, 2.0)], 8.0)  # 12 m in 1.5 s, through the robot's place

    sc = dataclasses.replace(DEADLOCK, world=str(path), start="start", supervisors=[],
                             clients=[], scripts=[rush], until=5.0)
    sim = prepare(sc, seed=0).sim
    sim.run(5.0)
    hits = [r for r in sim.trace.records if r["kind"] == "collision"]
    assert [h.get("other") for h in hits] == ["cart"]
    assert 1.0 < hits[0]["t"] < 2.6
    stops = [r for r in sim.trace.records if r["kind"] == "mover" and r["v"] == 0.0
             and r["t"] > 1.0]
    assert stops  # on_contact "stop": it stopped where it touched
    assert stops[0]["x"] > 2.0  # in front of the robot, not through it
