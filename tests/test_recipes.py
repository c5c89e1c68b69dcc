"""Client recipes (``des_robot.experiments.recipes``): figures the recipes derive from the model."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from des_robot.experiments.recipes import _open_order, collision_avoidance, goal_directed, navigator
from des_robot.experiments.scenario import load_scenario, prepare

ROOT = Path(__file__).resolve().parent.parent


def _model():
    sc = load_scenario(ROOT / "sim" / "experiment2.py")
    return prepare(sc, world="lab", seed=0).model, sc


def test_open_order_lists_each_turns_transducers_outward_from_the_way_ahead():
    model, _ = _model()
    order = _open_order(model, "table1", {"FORWARD": "d_frwd", "BACKWARD": "d_bkwd"})
    # transducer i at 7.5 + 15 i degrees: a left turn brings 3 (52.5 deg) ahead first
    assert order["FORWARD"] == ((3, 4, 5, 6, 7, 8), (20, 19, 18, 17, 16, 15))
    # backing up, a left (counter-clockwise) turn swings the rear towards the right side
    assert order["BACKWARD"] == ((15, 16, 17, 18, 19, 20), (8, 7, 6, 5, 4, 3))


def test_goal_directed_step_bounds_each_turn():
    _, sc = _model()
    sc = replace(sc, clients=[collision_avoidance(), goal_directed(step=25.0),
                              navigator(period=0.7)])
    prep = prepare(sc, world="hallway", seed=0)
    prep.sim.run(120.0)
    turns = [r["arg"] for r in prep.sim.trace.records
             if r["kind"] == "command" and r["client"] == "goal-directed"
             and r["command"].startswith("TURN")]
    assert turns
    assert max(turns) <= 25.0
