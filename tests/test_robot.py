"""The robot declaration (des_robot.core.robot) and the model's wiring: validated where written,
read by every consumer, bad declarations refused with one line; and a robot written from the
docs alone, run from another folder."""

from __future__ import annotations

import dataclasses
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import assert_one_line_error

from des_robot import Body, Bumpers, DeclarationError, Drive, Feed, Robot, SonarRing
from des_robot.cli import main
from des_robot.core.loader import load_model
from des_robot.trace.records import read_trace

ROOT = Path(__file__).resolve().parent.parent
LABMATE = ROOT / "models" / "labmate.py"
DOCS = ROOT / "docs" / "robots.md"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# -- declarations ----------------------------------------------------------------------------


def test_unknown_field_is_an_error_with_a_suggestion():
    with pytest.raises(DeclarationError, match=r"unknown field 'mount_radus' \(did you mean "
                                               r"'mount_radius'\?\)"):
        SonarRing(n=8, mount_radus=0.2)
    with pytest.raises(DeclarationError) as info:  # the former names of the ring's fields
        SonarRing(count=8, range_max=4.0)
    assert info.value.problems == ["unknown field 'count' (did you mean 'n'?)",
                                   "unknown field 'range_max' (did you mean 'y_max'?)"]
    with pytest.raises(DeclarationError, match="unknown field 'wheels'"):
        Drive("synchro", speed=0.3, turn_rate=1.0, wheels=4)


def test_every_bad_field_is_named_at_once():
    with pytest.raises(DeclarationError) as info:
        SonarRing(n=10, mount_radius=-1.0, theta=math.radians(95),
                  y_min=5.0, y_max=2.0, firing_groups=4, speed_of_sound=0)
    text = info.value.one_line()
    for field in ("mount_radius", "theta", "y_min must be < y_max",
                  "firing_groups 4 does not divide n=10", "speed_of_sound"):
        assert field in text
    assert len(info.value.problems) == 5


def test_body_must_be_convex_round_the_centre():
    assert Body.rectangle(0.762, 0.762).polygon[1] == (0.381, 0.381)
    assert Body.regular(0.2, 16).radius == pytest.approx(0.2)
    with pytest.raises(DeclarationError, match="convex and counter-clockwise"):
        Body(((0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)))  # a bow tie
    with pytest.raises(DeclarationError, match="contain the robot's centre"):
        Body(((1.0, 1.0), (2.0, 1.0), (2.0, 2.0), (1.0, 2.0)))
    with pytest.raises(DeclarationError, match=r"Body.polygon\[1\] must be an \(x, y\) pair"):
        Body(((0.2, 0.0), (math.nan, 0.1), (-0.1, -0.1)))


def test_differential_drive_needs_a_track_and_a_feasible_turn_rate():
    with pytest.raises(DeclarationError, match=r"Drive\.track .* is required"):
        Drive("differential", speed=0.2, turn_rate=1.0)
    with pytest.raises(DeclarationError, match=r"exceeds what the wheels allow, 2 speed / "
                                               r"track = 1\.333"):
        Drive("differential", speed=0.2, turn_rate=2.0, track=0.3)
    with pytest.raises(DeclarationError, match=r"Drive\.kind 'tracked' must be one of"):
        Drive("tracked", speed=0.2, turn_rate=1.0)


def test_ring_angles_or_spacing():
    even = SonarRing(n=4, first_angle=0.1)
    assert even.even
    assert even.axes[1] == pytest.approx(0.1 + math.pi / 2)
    fan = SonarRing(n=3, angles=(-0.5, 0.0, 0.5))
    assert not fan.even
    assert fan.axes == (-0.5, 0.0, 0.5)
    with pytest.raises(DeclarationError, match="has 2 angles for n=3"):
        SonarRing(n=3, angles=(0.0, 1.0))
    with pytest.raises(DeclarationError, match="either angles or first_angle/spacing"):
        SonarRing(n=2, angles=(0.0, 1.0), spacing=0.5)


def test_robot_requires_body_and_drive_and_known_actions():
    with pytest.raises(DeclarationError) as info:
        Robot("r", bindings={"GO": "fly"})
    text = info.value.one_line()
    assert "Robot.body is missing" in text
    assert "Robot.drive is missing" in text
    assert "Robot.bindings['GO']: action 'fly' must be one of" in text
    with pytest.raises(DeclarationError, match=r"Bumpers\.sides must be among"):
        Bumpers(sides=("top",))  # left and right are sides too now; top is not


# -- the LABMATE: one source of robot figures ------------------------------------------------


def test_labmate_figures_come_from_its_robot():
    from des_robot.analysis.tolerance import SonarParams
    from des_robot.geometry.robot import body_for, ring_for
    from des_robot.runtime.params import Timing

    m = load_model(LABMATE)
    robot = m.robot
    ring = ring_for(m)
    assert (ring.n, ring.mount_radius) == (24, 0.38)
    assert math.degrees(ring.first_angle) == pytest.approx(7.5)
    assert math.degrees(ring.theta) == pytest.approx(11.0)
    assert body_for(m) is robot.body  # the declared body itself, not a copy
    assert robot.body.polygon == ((0.381, -0.381), (0.381, 0.381), (-0.381, 0.381),
                                  (-0.381, -0.381))
    t = Timing.for_robot(robot)
    assert (t.v_r, t.stop_time, t.n_groups, t.v_s) == (0.3, 0.3, 4, 343.0)
    assert t.w_r == pytest.approx(math.radians(45))
    p = SonarParams.for_robot(robot)
    assert (p.r, p.v_r, p.v_s, p.y_min, p.y_max) == (0.38, 0.3, 343.0, 0.15, 10.7)
    assert p.w_r == pytest.approx(math.radians(45))
    assert m.parameters["n_sensors"] == 24  # derived from the ring, for older readers
    assert m.inputs_of("table1") == {"d_right": "LS-RIGHT", "d_left": "LS-LEFT",
                                     "d_frwd": "LS-FRWD", "d_bkwd": "LS-BKWD"}


def test_tolerance_defaults_to_the_labmate_model(capsys):
    code, out, _ = run(capsys, "tolerance", "ring", "2", "--json")
    assert code == 0
    by_default = json.loads(out)["d_o_m"]
    code, out, _ = run(capsys, "tolerance", "ring", "2", "--json", "--model", LABMATE)
    assert json.loads(out)["d_o_m"] == by_default
    code, out, _ = run(capsys, "tolerance", "ring", "2", "--json", "--radius", "0.38")
    assert json.loads(out)["d_o_m"] == by_default


# -- bad declarations from the command line: exit 2, one line, the file and the field --------

MODEL = '''
import math
from des_robot import (Automaton, Bands, Body, CommandSet, CommandSpec, DecisionTable, Drive,
                       Event, Feed, LogicalSensor, Model, Robot, SonarRing)
CMDS = CommandSet([CommandSpec("GO"), CommandSpec("HALT")])
aut = Automaton("bot", states={"REST": {"initial": True, "marked": True}, "MOVING": {}},
                events=[*CMDS.events(), Event("DONE", controllable=False),
                        Event("BUMP", controllable=False)],
                transitions=[("REST", "GO", "MOVING"), ("MOVING", "HALT", "REST"),
                             ("MOVING", "DONE", "REST"), ("MOVING", "BUMP", "REST"),
                             ("REST", "HALT", "REST"), ("MOVING", "GO", "MOVING")])
table = DecisionTable("t", inputs={"state": ("MOVING",), "front": ("n", "f")},
                      commands=CMDS, rows=[(("MOVING", "n"), "HALT"), (("MOVING", "f"), "-")])
SENSORS = {"ahead": LogicalSensor("ahead", (0,))}
BANDS = Bands("nf", [("n", 0.1, 0.5), ("f", 0.5, 4.0)], range=(0.1, 4.0))
ROBOT = Robot("bot", body=BODY,
              drive=Drive("synchro", speed=0.2, turn_rate=1.0),
              sonar=SonarRing(n=4, mount_radius=0.2, y_min=0.1, y_max=4.0),
              bindings=BINDINGS)
model = Model("bot", automaton=aut, commands=CMDS, tables={"t": table},
              interpretations={"nf": BANDS}, sensors=SENSORS, robot=ROBOT,
              wiring={"t": WIRING}, reactions={"collision-avoidance": "t"})
'''
GOOD = {"BODY": "Body.rectangle(0.4, 0.4)",
        "BINDINGS": '{"GO": "forward", "HALT": "stop"}',
        "WIRING": '{"front": Feed("ahead")}'}


def bot(tmp_path, **changes):
    text = MODEL
    for key, value in {**GOOD, **changes}.items():
        text = text.replace(key, value)
    path = tmp_path / "bot.py"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_good_bot_checks(tmp_path, capsys):
    code, _, err = run(capsys, "check", bot(tmp_path))
    assert code == 0, err


@pytest.mark.parametrize(
    ("changes", "pattern"),
    [
        ({"BODY": "None"}, r"Robot\.body is missing"),
        ({"BODY": "Body.rectangle(0.4, 0.4), colour='red'"},
         r"unknown field 'colour'"),
        ({"BINDINGS": '{"GO": "forward", "JUMP": "stop"}'},
         r"robot\.bindings\['JUMP'\] names no command of the model"),
        ({"WIRING": "{}"}, r"wiring\['t'\]: table input 'front' is bound to no sensor"),
        ({"WIRING": '{"front": Feed("radar")}'},
         r"wiring\['t'\]\['front'\]: logical sensor 'radar' is not declared"),
        ({"WIRING": '{"front": Feed("ahead", "other")}'},
         r"wiring\['t'\]\['front'\]: no interpretation 'other'"),
    ],
)
def test_bad_declarations_give_one_error_line(tmp_path, capsys, changes, pattern):
    path = bot(tmp_path, **changes)
    for command in ("check", "render"):
        code, _, err = run(capsys, command, path, *(("--out", tmp_path / "o")
                                                   if command == "render" else ()))
        assert code == 2
        assert_one_line_error(err, re.escape(str(path)) + r":\d+: .*" + pattern)


def test_a_reaction_table_not_shaped_for_the_client_stops_the_run(tmp_path, capsys):
    # a table with no 'state' input would never react: refused before the run starts
    text = bot(tmp_path).read_text(encoding="utf-8").replace(
        'inputs={"state": ("MOVING",), "front": ("n", "f")}', 'inputs={"front": ("n", "f")}'
    ).replace('(("MOVING", "n"), "HALT"), (("MOVING", "f"), "-")',
              '(("n",), "HALT"), (("f",), "-")')
    (tmp_path / "bot.py").write_text(text, encoding="utf-8")
    (tmp_path / "go.py").write_text(
        "from des_robot import Scenario, collision_avoidance, navigator\n"
        "scenario = Scenario(name='go', model='bot.py', world='lab', start=(2.0, 4.0, 0),\n"
        "                    clients=[collision_avoidance(), navigator()], until=10.0)\n",
        encoding="utf-8")
    code, _, err = run(capsys, "run", tmp_path / "go.py", "--out", tmp_path / "out")
    assert code == 2
    assert_one_line_error(err, r"client 'collision-avoidance', table 't': no 'state' input")
    assert not (tmp_path / "out" / "summary.json").exists()


def test_the_client_context_starts_in_the_automatons_initial_state():
    from des_robot.experiments.build import prepare
    from des_robot.experiments.scenario import load_scenario

    prep = prepare(load_scenario(ROOT / "sim" / "scout.py"))
    assert {ctx.state for ctx in prep.sim.contexts.values()} == {"REST"}
    assert {ctx.rest for ctx in prep.sim.contexts.values()} == {"REST"}


def test_feed_shorthand_and_one_interpretation_per_sensor():
    m = load_model(LABMATE)
    assert isinstance(m.wiring["table1"]["d_left"], Feed)
    interpretations = {**m.interpretations, "other": m.interpretations["close-far"]}
    wiring = {"table1": {**m.wiring["table1"], "d_left": Feed("LS-FRWD", "other")}}
    with pytest.raises(DeclarationError, match="read through two interpretations"):
        dataclasses.replace(m, interpretations=interpretations, wiring=wiring)


# -- a robot written from the docs alone, used from another folder ---------------------------


def docs_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOCS.read_text(encoding="utf-8"), re.S)


def test_the_docs_robot_runs_from_another_folder(tmp_path, capsys, monkeypatch):
    model, scenario = docs_blocks()
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "rover.py").write_text(model, encoding="utf-8")
    (tmp_path / "wander.py").write_text(scenario, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "check", "models/")
    assert code == 0, err
    assert "4 of 4 checks passed" in out
    code, out, err = run(capsys, "render", "models/", "--out", "drawn", "--format", "dot,md")
    assert code == 0, err
    assert (tmp_path / "drawn" / "rover" / "react.md").is_file()
    code, out, err = run(capsys, "run", "wander.py", "--world", "hallway", "--out", "run")
    assert code == 0, err
    summary = json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))
    assert summary["world"] == "hallway"
    assert summary["distance"] > 1.0
    code, out, err = run(capsys, "tolerance", "region", "2.0", "--model", "models/rover.py",
                         "--json")
    assert code == 0, err
    assert json.loads(out)["width_m"] == pytest.approx(2 * 2.0 * math.tan(math.radians(20)))
    result = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                             "models/"], cwd=tmp_path, capture_output=True, text=True,
                            check=False)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "4 passed" in result.stdout


def test_the_goal_directed_client_refuses_a_robot_without_its_commands(tmp_path, capsys):
    bot(tmp_path)  # binds GO to forward and HALT to stop, nothing to turn or to ask with
    (tmp_path / "go.py").write_text(
        "from des_robot import Scenario, goal_directed, navigator\n"
        "scenario = Scenario(name='go', model='bot.py', world='lab', start=(2.0, 4.0, 0),\n"
        "                    goal='goal', clients=[goal_directed(priority=5), navigator()],\n"
        "                    until=10.0)\n",
        encoding="utf-8")
    code, _, err = run(capsys, "run", tmp_path / "go.py", "--out", tmp_path / "out")
    assert code == 2
    assert_one_line_error(err, r"client 'goal-directed': the robot binds no command to "
                               r"\['get-position', 'turn-left', 'turn-right'\]")


def test_the_goal_directed_client_sends_the_scouts_own_commands(tmp_path, capsys):
    # the Scout binds every action the client needs, under its own names (WHERE, SPIN-...)
    (tmp_path / "go.py").write_text(
        "from des_robot import Scenario, collision_avoidance, goal_directed, navigator\n"
        f"scenario = Scenario(name='go', model={str(ROOT / 'models' / 'scout.py')!r},\n"
        "                    world='lab', goal='goal',\n"
        "                    clients=[collision_avoidance(mirror=False),\n"
        "                             goal_directed(priority=5), navigator()], until=30.0)\n",
        encoding="utf-8")
    code, _, err = run(capsys, "run", tmp_path / "go.py", "--out", tmp_path / "out")
    assert code == 0, err
    sent = {r["command"] for r in read_trace(tmp_path / "out" / "trace.jsonl")
            if r["kind"] == "command" and r["client"] == "goal-directed"}
    assert "WHERE" in sent
