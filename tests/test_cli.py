import textwrap
from pathlib import Path

import pytest
from helpers import assert_one_line_error

from des_robot.cli import main

ROOT = Path(__file__).resolve().parent.parent
LABMATE = str(ROOT / "models" / "labmate.py")

HEADER = """
from des_robot import (ANY, Arg, Automaton, Bands, ClientKind, ClientSpec, CommandSet,
                       CommandSpec, DecisionTable, Model, checks)
CMDS = CommandSet([CommandSpec("STOP"), CommandSpec("GO-FRWD", Arg("d", "in", minimum=0)),
                   CommandSpec("TURN-LEFT", Arg("a", "deg", minimum=0, strict=True))])
"""

GOOD_AUT = """
aut = Automaton("m", states={"IDLE": {"initial": True, "marked": True}, "FORWARD": {}},
                events=CMDS.events(),
                transitions=[("IDLE", "GO-FRWD", "FORWARD"), ("FORWARD", "STOP", "IDLE")])
"""


def model_file(tmp_path, body, name="model.py"):
    path = tmp_path / name
    path.write_text(HEADER + textwrap.dedent(body))
    return str(path)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_check_labmate_passes_and_lists_checks(capsys):
    code, out, err = run(capsys, "check", LABMATE)
    assert code == 0, err
    assert "every direction change passes IDLE" in out
    assert "FAULT is left only by RESET" in out
    assert "16 of 16 checks passed" in out  # 8 model checks, 4 per supervisor


@pytest.mark.parametrize(("body", "message"), [
    ("x = (", "syntax error"),
    ("x = 1\n", "nothing to check"),
    ("aut = Automaton('m', states={'A': {'initial': True}}, events=['e'],\n"
     "                transitions=[('A', 'e', 'B')])\n", "undeclared states: ['B']"),
    ("aut = Automaton('m', states={'A': {'initial': True}}, events=['e'],\n"
     "                transitions=[('A', 'f', 'A')])\n", "missing from the alphabet: ['f']"),
    ("aut = Automaton('m', states={'A': {'initial': True}, 'B': {'initial': True}},\n"
     "                events=[], transitions=[])\n", "two or more initial states"),
    ("t = DecisionTable('t', inputs={'d': ('c', 'f')}, rows=[(('x',), '-')])\n",
     "d='x' is outside the domain"),
    ("t = DecisionTable('t', inputs={'d': ('c', 'f')}, rows=[((ANY,), 'JUMP')],\n"
     "                  commands=CMDS)\n", "output command 'JUMP' must be one of"),
    ("c = ClientSpec('nav', ClientKind.GENERAL_CONTROLLER, 12)\n",
     "priority 12 is outside 1..10"),
    ("cmd = CMDS['GO-FRWD'](-3)\n", "GO-FRWD: d must be >= 0 in, got -3"),
    ("cmd = CMDS['TURN-LEFT'](0)\n", "TURN-LEFT: a must be > 0 deg, got 0"),
    ("b = Bands('cf', [('c', 0.1, 1.0), ('f', 0.8, 5.0)], range=(0.1, 5.0))\n",
     "bands 'c' [0.1, 1.0) and 'f' [0.8, 5.0) overlap"),
])
def test_bad_input_gets_one_line_and_exit_2(tmp_path, capsys, body, message):
    path = model_file(tmp_path, body)
    code, out, err = run(capsys, "check", path)
    assert code == 2
    assert message in err
    assert err.startswith("error: ")
    assert err.count("\n") == 1
    assert "Traceback" not in err + out


def test_missing_file_and_non_python(tmp_path, capsys):
    code, _, err = run(capsys, "check", str(tmp_path / "nope.py"))
    assert code == 2
    assert "no such file" in err
    (tmp_path / "m.txt").write_text("x")
    code, _, err = run(capsys, "check", str(tmp_path / "m.txt"))
    assert code == 2
    assert "not a Python model file" in err


def test_the_error_names_the_users_line(tmp_path, capsys):
    path = model_file(tmp_path, "x = 1\ny = CMDS['GO-FRWD'](-3)\n")
    _, _, err = run(capsys, "check", path)
    line = (HEADER + "x = 1\n").count("\n") + 1
    assert f"model.py:{line}:" in err


@pytest.mark.parametrize(("body", "expect"), [
    (GOOD_AUT.replace('("FORWARD", "STOP", "IDLE")',
                      '("FORWARD", "STOP", "IDLE"), ("IDLE", "GO-FRWD", "IDLE")'),
     "Nondeterministic transitions: [\"IDLE --GO-FRWD--> ['FORWARD', 'IDLE']\"]"),
    (GOOD_AUT.replace('"FORWARD": {}', '"FORWARD": {}, "LOST": {}'),
     "States unreachable from 'IDLE': ['LOST']"),
    ("t = DecisionTable('t', inputs={'d': ('c', 'f')}, rows=[(('c',), 'STOP')],\n"
     "                  commands=CMDS)\n", "Combinations no row covers (1): (d=f)"),
    ("t = DecisionTable('t', inputs={'d': ('c', 'f')},\n"
     "                  rows=[((ANY,), 'STOP'), (('c',), 'GO-FRWD 1')], commands=CMDS)\n",
     "Overlapping rows with different outputs: [(1, 2)]"),
])
def test_failing_rules_exit_1_naming_items(tmp_path, capsys, body, expect):
    code, out, err = run(capsys, "check", model_file(tmp_path, body))
    assert code == 1, err
    assert "FAIL" in out
    assert expect in out


def test_failing_declared_check_shows_witness(tmp_path, capsys):
    body = GOOD_AUT.replace('"FORWARD": {}', '"FORWARD": {}, "LEFT": {}').replace(
        '("FORWARD", "STOP", "IDLE")',
        '("FORWARD", "STOP", "IDLE"), ("FORWARD", "TURN-LEFT", "LEFT"), '
        '("LEFT", "STOP", "IDLE"), ("IDLE", "TURN-LEFT", "LEFT")')
    body += ("ok = checks.passes_through(aut, ['FORWARD', 'LEFT'], ['FORWARD', 'LEFT'],\n"
             "                           via=['IDLE'])\n")
    code, out, _ = run(capsys, "check", model_file(tmp_path, body))
    assert code == 1
    assert "FORWARD --TURN-LEFT--> LEFT bypasses IDLE" in out


def test_render_writes_one_file_per_object_and_format(tmp_path, capsys):
    code, out, _ = run(capsys, "render", LABMATE, "--out", str(tmp_path), "--format", "dot",
                       "--format", "mermaid,md")
    assert code == 0
    names = sorted(Path(p).name for p in out.split())
    # the model's automaton, its table, its two supervisors and its architecture (DOT only)
    assert names == sorted(["labmate.dot", "labmate.md", "labmate.mmd", "table1.md",
                            "architecture.dot",
                            *(f"{s}.{x}" for s in ("at-most-two-turns", "no-back-after-bump")
                              for x in ("dot", "md", "mmd"))])
    assert all((tmp_path / n).exists() for n in names)


def test_render_bad_format_and_nothing_to_render(tmp_path, capsys):
    code, _, err = run(capsys, "render", LABMATE, "--format", "gif")
    assert code == 2
    assert "--format 'gif' must be one of" in err
    code, _, err = run(capsys, "render", model_file(tmp_path, "x = 1\n"), "--out",
                       str(tmp_path))
    assert code == 2
    assert "nothing to render" in err


def test_help_has_examples(capsys):
    for sub in ("check", "render"):
        with pytest.raises(SystemExit) as info:
            main([sub, "--help"])
        assert info.value.code == 0
        assert f"des-robot {sub} models/labmate.py" in capsys.readouterr().out
    assert main([]) == 2


def test_check_and_render_accept_a_folder(tmp_path, capsys):
    code, out, err = run(capsys, "check", str(ROOT / "models"))
    assert code == 0, err
    assert "every direction change passes IDLE" in out  # the LABMATE
    assert "every change of motion passes REST" in out  # and the scout
    code, out, err = run(capsys, "render", str(ROOT / "models"), "--out", str(tmp_path),
                         "--format", "dot")
    assert code == 0, err
    assert (tmp_path / "labmate" / "labmate.dot").is_file()
    assert (tmp_path / "scout" / "scout.dot").is_file()


def test_a_folder_with_a_broken_model_is_one_line(tmp_path, capsys):
    (tmp_path / "ok.py").write_text(HEADER + GOOD_AUT)
    (tmp_path / "broken.py").write_text("x = (\n")
    code, _, err = run(capsys, "check", str(tmp_path))
    assert code == 2
    assert_one_line_error(err, r"broken\.py:\d+: syntax error")
    empty = tmp_path / "empty"
    empty.mkdir()
    code, _, err = run(capsys, "check", str(empty))
    assert code == 2
    assert_one_line_error(err, r"a folder with no model file")
