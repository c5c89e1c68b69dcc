import textwrap

MODEL = """
from des_robot import Automaton, checks

aut = Automaton("m", states={"IDLE": {"initial": True, "marked": True}, "FORWARD": {},
                             "LEFT": {}},
                events=["go", "left", "stop"],
                transitions=[("IDLE", "go", "FORWARD"), ("FORWARD", "stop", "IDLE"),
                             ("IDLE", "left", "LEFT"), ("LEFT", "stop", "IDLE"),
                             ("FORWARD", "left", "LEFT")])
direction = checks.passes_through(aut, ["FORWARD", "LEFT"], ["FORWARD", "LEFT"],
                                  via=["IDLE"], name="every direction change passes IDLE")
fault = checks.reachable(aut, "LEFT")
"""


def test_model_checks_are_collected_and_fail_with_witness(pytester):
    models = pytester.mkdir("models")
    (models / "robot.py").write_text(textwrap.dedent(MODEL))
    result = pytester.runpytest("models", "-v")
    result.assert_outcomes(passed=2, failed=1)
    result.stdout.fnmatch_lines([
        "*m: every direction change passes IDLE FAILED*",
        "*FORWARD --left--> LEFT bypasses IDLE*",
    ])
    assert "Traceback" not in result.stdout.str()


def test_labmate_checks_all_pass_through_pytest(pytester):
    from pathlib import Path

    src = Path(__file__).resolve().parent.parent / "models" / "labmate.py"
    models = pytester.mkdir("models")
    (models / "labmate.py").write_text(src.read_text())
    result = pytester.runpytest("models")
    result.assert_outcomes(passed=16)  # 8 model checks + 4 per declared supervisor


def test_a_broken_model_file_is_a_collection_error(pytester):
    models = pytester.mkdir("models")
    (models / "bad.py").write_text("import des_robot\nx = (\n")
    result = pytester.runpytest("models")
    result.assert_outcomes(errors=1)
    result.stdout.fnmatch_lines(["*bad.py:2: syntax error*"])


def test_test_modules_and_unrelated_files_are_left_alone(pytester):
    models = pytester.mkdir("models")
    (models / "notes.py").write_text("x = 1\n")
    (models / "test_thing.py").write_text("import des_robot\ndef test_ok():\n    assert 1\n")
    result = pytester.runpytest("models")
    result.assert_outcomes(passed=1)
