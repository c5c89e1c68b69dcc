"""des_robot.analysis.checks: the supervisory checks, directly and as pytest items."""

from __future__ import annotations

import textwrap

import pytest

from des_robot import Automaton, Event, checks
from des_robot.errors import CheckFailed

PLANT = Automaton("plant", states={"I": {"initial": True, "marked": True}, "W": {}},
                  events=["start", Event("done", controllable=False)],
                  transitions=[("I", "start", "W"), ("W", "done", "I")])
NO_DONE = Automaton("no-done", states={"0": {"initial": True, "marked": True}, "1": {}},
                    events=["start", Event("done", controllable=False)],
                    transitions=[("0", "start", "1")])


def test_controllable_fails_with_the_string_and_the_event() -> None:
    result = checks.controllable(PLANT, NO_DONE).run()
    assert not result.passed
    assert result.witness == ("start", "done")
    assert "after start the plant can do the uncontrollable done" in result.detail
    assert checks.controllable(PLANT, PLANT).run().passed


def test_nonblocking_and_equivalent() -> None:
    r = checks.nonblocking(NO_DONE).run()
    assert not r.passed
    assert r.witness == ("start",)
    assert checks.nonblocking(PLANT).run().passed
    e = checks.equivalent(PLANT, NO_DONE, closed=True).run()
    assert not e.passed
    assert e.witness == ("start", "done")
    assert checks.equivalent(PLANT, PLANT).run().passed
    with pytest.raises(CheckFailed, match="no marked state"):
        checks.assert_check(checks.nonblocking(NO_DONE))


MODEL = """
from des_robot import Automaton, Event, checks
from des_robot.supervisory import parallel, supcon

plant = Automaton("plant", states={"I": {"initial": True, "marked": True}, "W": {}},
                  events=["start", Event("done", controllable=False)],
                  transitions=[("I", "start", "W"), ("W", "done", "I")])
spec = Automaton("spec", states={"0": {"initial": True, "marked": True}, "1": {}},
                 events=["start", Event("done", controllable=False)],
                 transitions=[("0", "start", "1")])
sup = supcon(plant, spec)          # derived: not run through the structural rules
both = parallel(plant, spec)       # has a blocking state, and is not refused for it
found = [checks.controllable(plant, spec), checks.nonblocking(sup),
         checks.equivalent(sup, plant, name="the supervisor changes nothing")]
"""


def test_supervisory_checks_are_pytest_items(pytester: pytest.Pytester) -> None:
    models = pytester.mkdir("models")
    (models / "factory.py").write_text(textwrap.dedent(MODEL))
    result = pytester.runpytest("models", "-v")
    # plant and spec are validated (the spec, declared by hand, breaks the trap rule);
    # sup and both are derived and not; the three declared checks run
    result.assert_outcomes(passed=2, failed=3)
    assert "both" not in result.stdout.str()
    result.stdout.fnmatch_lines([
        "*spec: valid FAILED*",
        "*spec: spec is controllable for plant FAILED*",
        "*the supervisor changes nothing FAILED*",
        "*after start the plant can do the uncontrollable done*",
    ])
    assert "Traceback" not in result.stdout.str()
