"""The stock recipes on any robot: collision avoidance answers with the table as written.

``collision_avoidance()`` mirrors nothing and replaces no angle unless the model's
``Reaction`` says so (the LABMATE's ``mirror=True``) or the scenario asks (the tuned figures
of ``sim/tuned.py``); every stock recipe finds its commands through the robot's bindings, and
one the robot cannot serve is refused before the run in one line naming what is missing.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import shapely

from des_robot import Scenario, collision_avoidance, goal_directed, navigator
from des_robot.cli import main
from des_robot.core.loader import load_file, load_model
from des_robot.core.reaction import Reaction
from des_robot.core.table import ANY, DecisionTable
from des_robot.errors import DeclarationError
from des_robot.experiments.build import frame_of, prepare
from des_robot.geometry import World
from des_robot.studies.mapping.recipes import map_recipe, monitor_recipe

ROOT = Path(__file__).resolve().parent.parent
SCOUT = ROOT / "models" / "scout.py"
LABMATE = ROOT / "models" / "labmate.py"
TUNED = load_file(ROOT / "sim" / "tuned.py").TUNED
LABMATE_NAMES = {"GO-FRWD", "GO-BKWD", "TURN-LEFT", "TURN-RIGHT", "STOP", "RESET",
                 "READ-SONAR", "GET-POSITION", "IDLE", "FORWARD", "BACKWARD", "LEFT", "RIGHT",
                 "FAULT", "BUMP", "DONE"}


def _wall_on_the_right(model: Path, y: float, clients: list, *, until: float = 3.0):
    """``model`` heading east along a long room, its right side ``y`` m from the south wall."""
    room = World("room", shapely.box(0.0, 0.0, 14.0, 4.0))
    sc = Scenario(name="wall", model=str(model), world=room, start=(3.0, y, 0.0),
                  clients=clients, until=until, seed=0)
    prep = prepare(sc)
    prep.sim.run(until)
    return prep.sim.trace.records


def _first_reaction(records: list[dict]) -> tuple[str, float | None]:
    sent = [r for r in records if r["kind"] == "command"
            and r["client"] == "collision-avoidance"]
    assert sent, "collision avoidance sent nothing"
    return sent[0]["command"], sent[0]["arg"]


def test_the_default_recipe_sends_the_tables_own_turn_and_angle():
    # the scout's table: right flank near, front clear -> SPIN-LEFT 30 (away from the wall).
    # The old defaults (mirror, a 20-degree balancing turn) sent SPIN-RIGHT 20: towards it.
    records = _wall_on_the_right(SCOUT, 0.52, [collision_avoidance(), navigator()])
    assert _first_reaction(records) == ("SPIN-LEFT", 30.0)
    assert not [r for r in records if r["kind"] == "collision"]


def test_the_recipes_arguments_still_read_the_table_otherwise():
    records = _wall_on_the_right(SCOUT, 0.52, [collision_avoidance(mirror=True, angle=20.0),
                                               navigator()])
    assert _first_reaction(records) == ("SPIN-RIGHT", 20.0)


def test_the_labmates_reaction_declares_the_mirror_and_the_recipe_can_override_it():
    model = load_model(LABMATE)
    assert model.reactions.of("collision-avoidance").mirror is True
    # Table 1 moving forward with the right side close says TURN-RIGHT 45 (towards it); the
    # model's mirror reading turns away, by the table's own 45 degrees
    records = _wall_on_the_right(LABMATE, 0.75, [collision_avoidance(), navigator()])
    assert _first_reaction(records) == ("TURN-LEFT", 45.0)
    printed = _wall_on_the_right(LABMATE, 0.75, [collision_avoidance(mirror=False), navigator()])
    assert _first_reaction(printed) == ("TURN-RIGHT", 45.0)
    tuned = _wall_on_the_right(LABMATE, 0.75, [collision_avoidance(**TUNED), navigator()])
    assert _first_reaction(tuned) == ("TURN-LEFT", 20.0)


def test_a_reaction_without_mirror_reads_the_table_as_written():
    model = load_model(LABMATE)
    sc = Scenario(name="x", model=str(LABMATE), world="lab", clients=[collision_avoidance()])
    prep = prepare(sc)
    declared = model.reactions.of("collision-avoidance")
    plain = dataclasses.replace(model, reactions={
        "collision-avoidance": dataclasses.replace(declared, mirror=False)})
    frame = frame_of(prep.sim)
    assert collision_avoidance().make(frame).keywords["config"].mirror is True
    frame = dataclasses.replace(frame, model=plain)
    config = collision_avoidance().make(frame).keywords["config"]
    assert config.mirror is False
    # every other option is off too: the table as written
    assert (config.angle, config.ahead_angle, config.straight, config.ahead,
            config.open_side, config.open_free) == (None, None, None, None, None, None)
    assert collision_avoidance(mirror=True).make(frame).keywords["config"].mirror is True


def test_reaction_mirror_must_be_a_bool():
    with pytest.raises(DeclarationError, match="mirror must be True or False, got 'yes'"):
        Reaction("table1", mirror="yes")


def _scout_without(tmp_path: Path, binding: str) -> Path:
    text = SCOUT.read_text(encoding="utf-8")
    assert binding in text
    path = tmp_path / "scout_lacking.py"
    path.write_text(text.replace(binding, ""), encoding="utf-8")
    return path


@pytest.mark.parametrize(("binding", "recipe", "words"), [
    ('"WHERE": "get-position"', goal_directed, "binds no command to ['get-position']"),
    ('"DRIVE": "forward", ', navigator, "binds no command to 'forward'"),
])
def test_a_recipe_the_robot_cannot_serve_is_refused_in_one_line(tmp_path, capsys, binding,
                                                                recipe, words):
    model = _scout_without(tmp_path, binding)
    scenario = tmp_path / "lacking.py"
    scenario.write_text(
        "from des_robot import Scenario, goal_directed, navigator\n"
        f"scenario = Scenario(name='lacking', model={str(model)!r}, world='lab',\n"
        f"    goal='goal', clients=[{recipe.__name__}(priority=5)], until=5.0)\n",
        encoding="utf-8")
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert words in err
    assert "Traceback" not in err


def test_mirror_on_a_robot_with_one_turn_is_refused(tmp_path):
    # a table that turns only left, on a robot that binds no right turn: nothing to swap to
    model = load_model(SCOUT)
    robot = model.robot
    bindings = {c: a for c, a in robot.bindings.items() if a != "turn-right"}
    lefty = dataclasses.replace(model, robot=dataclasses.replace(robot, bindings=bindings))
    only_left = DecisionTable("avoid", commands=model.commands, inputs={
        "state": ("AHEAD", "BACK"), "front": ("near", "clear"), "left": ("near", "clear"),
        "right": ("near", "clear"), "rear": ("near", "clear")},
        rows=[(("AHEAD", "near", ANY, ANY, ANY), "SPIN-LEFT 90"),
              ((ANY, ANY, ANY, ANY, ANY), "-")], first_match=True)
    lefty = dataclasses.replace(lefty, tables={"avoid": only_left})
    sc = Scenario(name="x", model=str(SCOUT), world="lab", clients=[collision_avoidance()])
    frame = dataclasses.replace(frame_of(prepare(sc).sim), model=lefty)
    assert collision_avoidance().make(frame).keywords["config"].mirror is False
    with pytest.raises(ValueError, match=r"binds no command to \['turn-right'\]"):
        collision_avoidance(mirror=True).make(frame)


def test_every_stock_recipe_runs_on_a_robot_with_none_of_the_labmates_names():
    model = load_model(SCOUT)
    names = {*model.commands, *model.automaton.states, *model.automaton.events}
    assert not names & LABMATE_NAMES
    sc = Scenario(name="scout-all", model=str(SCOUT), world="lab", start="start", goal="goal",
                  clients=[collision_avoidance(), goal_directed(priority=5), navigator(),
                           monitor_recipe(), map_recipe()], until=60.0, seed=0)
    prep = prepare(sc)
    prep.sim.run(60.0)
    records = prep.sim.trace.records
    assert not [r for r in records if r["kind"] == "client_failed"]
    sent = {r["client"]: r["command"] for r in records if r["kind"] == "command"}
    assert {"collision-avoidance", "goal-directed", "navigator"} <= set(sent)
    used = {r["command"] for r in records if r["kind"] == "command"}
    assert used <= set(model.commands)
    assert "WHERE" in used
    assert "DRIVE" in used
