import re
import sys
import textwrap
import types
import xml.etree.ElementTree as ET
from fractions import Fraction
from pathlib import Path

import pytest

from des_robot.analysis.timed.query import Answer, Step
from des_robot.analysis.timed.spec import CHECKER_MODULE
from des_robot.cli import main

ROOT = Path(__file__).resolve().parent.parent
LAMP = str(ROOT / "examples" / "timed_lamp.py")

TWO = """
from des_robot.analysis.timed import Location, Network, TimedAutomaton
from des_robot.analysis.timed.spec import TimedSpec

def one(name):
    return TimedAutomaton(name, [Location("a"), Location("b")], "a")

FIRST = Network([one("P")])
SECOND = Network([one("Q")])
SPEC = TimedSpec("spec", FIRST, ["A[] P.a"])
"""


def model(tmp_path, text):
    path = tmp_path / "m.py"
    path.write_text(textwrap.dedent(text))
    return str(path)


def stub(monkeypatch, answers):
    """Stand in for the zone checker: answer each query text with ``answers[text]``."""

    def check(net, query, **options):
        holds, value, witness = answers[query.text]
        return Answer(query, holds, value=value, attained=value is not None,
                      witness=witness, states=3)

    module = types.ModuleType(CHECKER_MODULE)
    module.check = check
    monkeypatch.setitem(sys.modules, CHECKER_MODULE, module)


def no_checker(monkeypatch):
    monkeypatch.setitem(sys.modules, CHECKER_MODULE, None)  # import raises ModuleNotFoundError


def steps(*rows):
    return [Step(Fraction(t), edges, locs, (), tuple(Fraction(c) for c in clocks))
            for t, edges, locs, clocks in rows]


def test_a_model_with_no_timed_network_and_no_scenario_exits_2_asking_for_one(capsys):
    assert main(["verify", str(ROOT / "examples" / "door.py")]) == 2
    err = capsys.readouterr().err
    assert "door.py: declares no timed network" in err
    assert "give --scenario S" in err
    assert "Traceback" not in err


AGV, AGV_STUDY = str(ROOT / "models" / "agv.py"), str(ROOT / "sim" / "agv_timing.py")


def test_scenario_builds_the_reaction_pipeline_of_a_robot_unlike_the_labmate(capsys):
    """The AGV (an uneven front fan of 8, logical sensors of 3, 2, 2 and 1, its own drive
    delays): the centralized pipeline from its study's run, the sup at most the analytic
    bound, and a limit below the sup fails with the witness schedule."""
    assert main(["verify", AGV, "--scenario", AGV_STUDY, "--scheme", "centralized"]) == 0
    out = capsys.readouterr().out
    bound = int(re.search(r"analytic bound (\d+)", out).group(1))
    sup = int(re.search(r"max = (\d+)", out).group(1))
    assert "8 transducers, a processor each, serial I/O" in out
    assert 0 < sup <= bound
    assert f"sup{{obs.done}}: r <= {bound}" in out
    assert "schedule of" in out
    assert "obs: react" in out
    assert main(["verify", AGV, "--scenario", AGV_STUDY, "--scheme", "centralized",
                 f"sup{{obs.done}}: r <= {sup - 1}"]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out
    assert "witness of" in out


@pytest.mark.parametrize(("extra", "message"), [
    ([], "its timing study has schemes ['centralized', 'distributed']; choose one with "
         "--scheme"),
    (["--scheme", "nope"], "scheme 'nope' must be one of ['centralized', 'distributed']"),
    (["--scheme", "centralized", "--sensors", "12"], "varying the number of sensors "
                                                      "re-spaces an evenly spaced ring"),
    (["--scheme", "centralized", "--unit", "0"], "--unit must be a positive number"),
    (["--scheme", "centralized", "--processors", "-1"], "--processors must be a whole number"),
    (["--scheme", "centralized", "--max-states", "0"], "--max-states must be a whole number"),
    (["--scheme", "distributed", "--max-states", "50"], "more than max_states=50 symbolic "
                                                        "states"),
])
def test_scenario_bad_input_exits_2_naming_it(extra, message, capsys):
    assert main(["verify", AGV, "--scenario", AGV_STUDY, *extra]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err


def test_scenario_options_without_a_scenario_exit_2(capsys):
    assert main(["verify", LAMP, "--network", "lamp", "--scheme", "centralized",
                 "--unit", "1"]) == 2
    assert "--scheme, --unit build a network from a scenario: give --scenario S" in \
        capsys.readouterr().err


def test_scenario_of_another_model_exits_2_naming_both(capsys):
    assert main(["verify", str(ROOT / "models" / "labmate.py"), "--scenario", AGV_STUDY,
                 "--scheme", "centralized"]) == 2
    err = capsys.readouterr().err
    assert "agv_timing.py: its scenario runs model '../models/agv.py', not" in err
    assert "labmate.py" in err


def test_a_missing_model_file_exits_2_naming_it(tmp_path, capsys):
    assert main(["verify", str(tmp_path / "none.py")]) == 2
    assert "none.py: no such file" in capsys.readouterr().err


def test_a_network_uppaal_cannot_read_exits_2_naming_the_names(tmp_path, capsys):
    path = model(tmp_path, """
        from des_robot.analysis.timed import Location, Network, TimedAutomaton
        from des_robot.analysis.timed.spec import TimedSpec
        SPEC = TimedSpec("s", Network([TimedAutomaton("A", [Location("int")], "int")]),
                         ["E<> A.int"])
        """)
    assert main(["verify", path, "--uppaal", str(tmp_path / "out.xml")]) == 2
    assert "network 's': cannot export to UPPAAL: ['int'] are not UPPAAL identifiers" in \
        capsys.readouterr().err
    assert not (tmp_path / "out.xml").exists()


def test_a_checker_error_on_the_model_exits_2_naming_the_query(monkeypatch, capsys):
    def check(net, query, **options):
        raise ValueError("variable 'n' = 4 leaves [0, 3] on edge A: l0->l1")

    module = types.ModuleType(CHECKER_MODULE)
    module.check = check
    monkeypatch.setitem(sys.modules, CHECKER_MODULE, module)
    assert main(["verify", LAMP, "--network", "lamp"]) == 2
    assert ("query 'E<> lamp.bright': variable 'n' = 4 leaves [0, 3]"
            in capsys.readouterr().err)


def test_an_unknown_network_name_exits_2_naming_the_declared_ones(capsys):
    assert main(["verify", LAMP, "--network", "nope"]) == 2
    assert ("no timed network 'nope' (declared: ['lamp', 'lamp-double-press'])"
            in capsys.readouterr().err)


def test_several_networks_need_network_and_bare_networks_are_named_by_their_variable(
        tmp_path, capsys):
    # FIRST is the spec's network, so it is listed once, under the spec's name
    path = model(tmp_path, TWO)
    assert main(["verify", path]) == 2
    assert "declares 2 timed networks ['SECOND', 'spec']; choose one with --network" in \
        capsys.readouterr().err
    assert main(["verify", path, "--network", "SECOND"]) == 2
    assert "network 'SECOND' declares no queries; give QUERY" in capsys.readouterr().err
    assert main(["verify", path, "--network", "FIRST"]) == 2
    assert "no timed network 'FIRST'" in capsys.readouterr().err


def test_a_query_that_does_not_parse_exits_2_naming_it(capsys):
    assert main(["verify", LAMP, "--network", "lamp", "E<> lamp.dim"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ")
    assert "query 'E<> lamp.dim': automaton 'lamp': location 'dim' must be one of" in err
    assert main(["verify", LAMP, "--network", "lamp", "lamp.on -> lamp.off"]) == 2
    assert "a query starts with 'E<>', 'A[]'" in capsys.readouterr().err


def test_scenario_is_refused_when_the_model_declares_networks(capsys):
    assert main(["verify", LAMP, "--scenario", "s.py"]) == 2
    assert "--scenario builds a network from a model that declares none" in \
        capsys.readouterr().err


def test_a_missing_checker_is_one_error_line_not_a_pass(monkeypatch, capsys):
    no_checker(monkeypatch)
    assert main(["verify", LAMP, "--network", "lamp"]) == 2
    out = capsys.readouterr()
    assert "error: timed checker not available" in out.err
    assert "pass" not in out.out


def test_uppaal_writes_a_file_that_parses_with_the_checked_queries(monkeypatch, tmp_path,
                                                                   capsys):
    no_checker(monkeypatch)
    out = tmp_path / "lamp.xml"
    assert main(["verify", LAMP, "--network", "lamp", "--uppaal", str(out)]) == 2
    assert f"wrote {out}" in capsys.readouterr().out
    root = ET.parse(out).getroot()
    assert [t.findtext("name") for t in root.iter("template")] == ["lamp", "user"]
    assert [q.findtext("formula") for q in root.iter("query")] == [
        "E<> lamp.bright", "A[] !lamp.bright || lamp.y >= 1", "sup{lamp.low}: lamp.y",
        "(lamp.low) --> (lamp.off || lamp.bright)"]


def test_queries_may_come_before_or_after_the_options(monkeypatch, capsys):
    stub(monkeypatch, {"E<> lamp.bright": (True, None, None),
                       "A[] lamp.off": (False, None, None)})
    assert main(["verify", LAMP, "E<> lamp.bright", "--network", "lamp", "A[] lamp.off"]) == 1
    out = capsys.readouterr().out
    assert "E<> lamp.bright" in out
    assert "A[] lamp.off" in out


def test_the_answers_table_and_witness_with_a_stand_in_checker(monkeypatch, capsys):
    # the stand-in answers as told: this checks the command's plumbing, not the answers
    witness = steps((0, (), ("off", "idle"), (0, 0)),
                    (1, ("user: press", "lamp: press"), ("low", "idle"), (0, 0)),
                    (Fraction(5, 2), ("user: press", "lamp: press quickly"),
                     ("bright", "idle"), (Fraction(3, 2), 0)))
    stub(monkeypatch, {"A[] !lamp.bright || y >= 2": (False, None, witness)})
    assert main(["verify", LAMP, "--network", "lamp-double-press"]) == 1
    out = capsys.readouterr().out
    assert "network lamp-double-press (2 automata, 2 clocks)" in out
    assert "A[] !lamp.bright || y >= 2  holds     does not hold  FAIL" in out
    assert "witness of A[] !lamp.bright || y >= 2:" in out
    assert "2.5 (5/2)  user: press, lamp: press quickly  lamp.bright user.idle" in out
    assert "y=1.5 (3/2) z=0" in out
    assert "0 of 1 queries as expected" in out


def test_a_sup_shows_its_schedule_even_when_it_passes(monkeypatch, capsys):
    witness = steps((0, (), ("off", "idle"), (0, 0)),
                    (10, ("lamp: time out",), ("off", "idle"), (10, 10)))
    stub(monkeypatch, {"sup{lamp.low}: y": (True, Fraction(10), witness)})
    assert main(["verify", LAMP, "--network", "lamp", "sup{lamp.low}: y <= 10"]) == 0
    out = capsys.readouterr().out
    assert "sup{lamp.low}: y <= 10  sup <= 10  max = 10  pass" in out
    assert "schedule of sup{lamp.low}: y <= 10:" in out
    assert "lamp: time out" in out
    stub(monkeypatch, {"sup{lamp.low}: y": (True, Fraction(21, 2), witness)})
    assert main(["verify", LAMP, "--network", "lamp", "sup{lamp.low}: y <= 10"]) == 1
    assert "max = 21/2  FAIL" in capsys.readouterr().out


def test_the_lamp_spec_holds_with_the_zone_checker(capsys):
    pytest.importorskip(CHECKER_MODULE)
    assert main(["verify", LAMP, "--network", "lamp"]) == 0
    out = capsys.readouterr().out
    assert "4 of 4 queries as expected" in out
    assert "max = 10" in out


def test_the_double_press_spec_fails_with_two_presses_one_apart(capsys):
    pytest.importorskip(CHECKER_MODULE)
    assert main(["verify", LAMP, "--network", "lamp-double-press"]) == 1
    out = capsys.readouterr().out
    assert "witness of A[] !lamp.bright || y >= 2:" in out
    assert "lamp: press quickly" in out
    assert "0 of 1 queries as expected" in out



def test_the_help_examples_read_over_the_example_model(monkeypatch, tmp_path, capsys):
    from des_robot.cli.main import build_parser

    sub = build_parser()._subparsers._group_actions[0].choices["verify"]
    lines = [ln.split("des-robot verify ", 1)[1] for ln in sub.epilog.splitlines()
             if "des-robot verify " in ln]
    assert len(lines) == 4
    no_checker(monkeypatch)
    for line in lines:
        words = [w.strip("'") for w in re.findall(r"'[^']*'|\S+", line)]
        words = [str(ROOT / w) if w.endswith(".py") else
                 str(tmp_path / w) if w.endswith(".xml") else w for w in words]
        assert main(["verify", *words]) == 2  # read, then stopped for want of the checker
        assert capsys.readouterr().err.startswith("error: timed checker not available")
    assert ET.parse(tmp_path / "lamp.xml").getroot().tag == "nta"


def test_words_left_after_the_options_go_to_verify_only(capsys):
    assert main(["verify", LAMP, "--network", "lamp", "--bogus"]) == 2
    assert "des-robot: unrecognized arguments: --bogus" in capsys.readouterr().err
    assert main(["check", LAMP, "extra"]) == 2
    assert "des-robot: unrecognized arguments: extra" in capsys.readouterr().err
