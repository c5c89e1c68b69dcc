import sys
import types
from fractions import Fraction
from pathlib import Path

import pytest

from des_robot.analysis.timed import Edge, Location, Network, TimedAutomaton
from des_robot.analysis.timed.query import Answer, Step
from des_robot.analysis.timed.spec import (
    CHECKER_MODULE,
    CheckerUnavailable,
    TimedSpec,
    checker,
    declared_networks,
    judge,
    timed_specs,
)
from des_robot.cli import main
from des_robot.errors import DeclarationError

ROOT = Path(__file__).resolve().parent.parent
LAMP = ROOT / "examples" / "timed_lamp.py"


def net() -> Network:
    a = TimedAutomaton("A", clocks=["x"], initial="l0",
                       locations=[Location("l0", invariant="x <= 4"), Location("l1")],
                       edges=[Edge("l0", "l1", guard="x >= 1")])
    return Network([a])


def answer(spec, k, holds, value=None, witness=None):
    return Answer(spec.expectations[k].query, holds, value=value, witness=witness)


def test_the_forms_of_a_declared_query_and_what_each_expects():
    spec = TimedSpec("s", net(), ["E<> A.l1", ("A[] A.l0", False), "sup{A.l0}: x",
                                  "sup{A.l0}: x <= 4", ("sup{A.l0}: x", 3),
                                  ("sup{A.l1}: x", False)])
    assert [(e.text, e.holds, e.limit, e.expected) for e in spec.expectations] == [
        ("E<> A.l1", True, None, "holds"), ("A[] A.l0", False, None, "does not hold"),
        ("sup{A.l0}: x", True, None, "finite"), ("sup{A.l0}: x <= 4", True, 4, "sup <= 4"),
        ("sup{A.l0}: x <= 3", True, 3, "sup <= 3"),
        ("sup{A.l1}: x", False, None, "unbounded")]
    assert [c.name for c in spec.checks()] == [
        "E<> A.l1", "A[] A.l0 (does not hold)", "sup{A.l0}: x (finite)", "sup{A.l0}: x <= 4",
        "sup{A.l0}: x <= 3", "sup{A.l1}: x (unbounded)"]
    assert all(c.subject is spec for c in spec.checks())


def test_every_bad_query_of_a_spec_is_reported_together():
    with pytest.raises(DeclarationError, match="timed spec 's'") as info:
        TimedSpec("s", net(), ["E<> A.l2", ("A[] A.l0", 3), ("sup{A.l0}: x <= 2", False),
                               42, ("E<> A.l0",)])
    assert info.value.problems == [
        "query 'E<> A.l2': automaton 'A': location 'l2' must be one of ['l0', 'l1']",
        "query 'A[] A.l0': the expectation must be True, False or a sup's integer limit, "
        "got 3",
        "query 'sup{A.l0}: x': a sup with a limit cannot also be expected unbounded",
        "42: a query must be a string",
        "('E<> A.l0',): a query is a string or (string, expectation)"]
    with pytest.raises(DeclarationError, match="queries must be a list of queries"):
        TimedSpec("s", net(), "E<> A.l1")
    with pytest.raises(DeclarationError, match="network must be a Network, got str"):
        TimedSpec("s", "net", [])


def test_judging_answers_against_expectations():
    spec = TimedSpec("s", net(), ["E<> A.l1", ("A[] A.l0", False), "sup{A.l0}: x <= 4"])
    assert judge(spec.expectations[0], answer(spec, 0, True)) == (True, "holds")
    assert judge(spec.expectations[0], answer(spec, 0, False)) == (False, "does not hold")
    assert judge(spec.expectations[1], answer(spec, 1, False))[0]
    sup = spec.expectations[2]
    # a supremum only approached still meets a limit equal to it
    assert judge(sup, answer(spec, 2, True, Fraction(4))) == (True, "sup (not attained) = 4")
    assert not judge(sup, answer(spec, 2, True, Fraction(9, 2)))[0]
    assert not judge(sup, answer(spec, 2, True, None))[0]  # unbounded
    assert judge(sup, answer(spec, 2, False, None)) == (True, "no state satisfies it")


def test_a_sup_expected_finite_fails_when_unbounded():
    spec = TimedSpec("s", net(), ["sup{A.l0}: x", ("sup{A.l1}: x", False)])
    finite, unbounded = spec.expectations
    assert judge(finite, answer(spec, 0, True, Fraction(4)))[0]
    assert judge(finite, answer(spec, 0, False, None))[0]  # nothing satisfies p
    assert judge(finite, answer(spec, 0, True, None)) == (False, "unbounded")
    assert judge(unbounded, answer(spec, 1, True, None))[0]
    assert not judge(unbounded, answer(spec, 1, True, Fraction(3)))[0]


def test_specs_and_networks_are_found_among_a_modules_globals():
    n, m = net(), net()
    a, b = TimedSpec("a", n, []), TimedSpec("b", n, [])
    namespace = {"ONE": a, "MORE": [b, a], "N": n, "M": m, "_hidden": net(), "x": 3}
    assert timed_specs(namespace) == [a, b]
    found = declared_networks(namespace)
    assert list(found) == ["a", "b", "M"]
    assert found["a"] == (n, a)
    assert found["M"] == (m, None)


def test_checker_unavailable_is_raised_by_name(monkeypatch):
    monkeypatch.setitem(sys.modules, CHECKER_MODULE, None)
    with pytest.raises(CheckerUnavailable, match="timed checker not available"):
        checker()
    spec = TimedSpec("s", net(), ["E<> A.l1"])
    with pytest.raises(CheckerUnavailable):
        spec.checks()[0].run()


def test_an_import_error_inside_the_checker_is_not_hidden(monkeypatch):
    def broken(name, *args, **kwargs):
        raise ModuleNotFoundError("No module named 'numpyy'", name="numpyy")

    monkeypatch.delitem(sys.modules, CHECKER_MODULE, raising=False)
    monkeypatch.setattr("importlib.import_module", broken)
    with pytest.raises(ModuleNotFoundError, match="numpyy"):
        checker()


def stand_in(monkeypatch, fail_text):
    """A stand-in zone checker: every query holds except ``fail_text``, with a witness."""
    def check(network, query):
        ok = query.text != fail_text
        w = [Step(Fraction(0), (), ("off", "idle"), (), (Fraction(0), Fraction(0))),
             Step(Fraction(1), ("user: press", "lamp: press"), ("low", "idle"), (),
                  (Fraction(0), Fraction(0)))]
        return Answer(query, ok, value=Fraction(10) if query.kind == "sup" else None,
                      attained=True, witness=None if ok else w)

    module = types.ModuleType(CHECKER_MODULE)
    module.check = check
    monkeypatch.setitem(sys.modules, CHECKER_MODULE, module)


def test_check_reports_timed_queries_as_not_run_without_the_checker(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, CHECKER_MODULE, None)
    assert main(["check", str(LAMP)]) == 1
    out = capsys.readouterr().out
    assert out.count("n/a") == 5
    assert "pass" not in out.replace("passed", "")
    assert "0 of 5 checks passed; 5 not run: timed checker not available" in out


def test_check_reports_each_timed_query_and_the_failing_ones_witness(monkeypatch, capsys):
    stand_in(monkeypatch, "A[] !lamp.bright || y >= 2")
    assert main(["check", str(LAMP)]) == 1
    out = capsys.readouterr().out
    assert "lamp               sup{lamp.low}: y <= 10" in out
    assert "lamp-double-press  A[] !lamp.bright || y >= 2                      FAIL    " \
           "expected holds, got does not hold" in out
    assert "witness of lamp-double-press: A[] !lamp.bright || y >= 2:" in out
    assert "user: press, lamp: press  lamp.low user.idle" in out
    assert "4 of 5 checks passed\n" in out


def test_the_plugin_makes_one_item_per_timed_query(pytester, monkeypatch):
    models = pytester.mkdir("models")
    (models / "lamp.py").write_text(LAMP.read_text())
    stand_in(monkeypatch, "A[] !lamp.bright || y >= 2")
    result = pytester.runpytest("models", "-v")
    result.assert_outcomes(passed=4, failed=1)
    result.stdout.fnmatch_lines([
        "*lamp-double-press: A[] !lamp.bright || y >= 2 FAILED*",
        "*expected holds, got does not hold*", "*witness schedule:*",
        "*user: press, lamp: press  lamp.low user.idle*"])


def test_the_plugin_skips_timed_queries_without_the_checker(pytester, monkeypatch):
    models = pytester.mkdir("models")
    (models / "lamp.py").write_text(LAMP.read_text())
    monkeypatch.setitem(sys.modules, CHECKER_MODULE, None)
    result = pytester.runpytest("models", "-rs")
    result.assert_outcomes(skipped=5)
    result.stdout.fnmatch_lines(["*timed checker not available*"])


def test_the_example_with_the_zone_checker(pytester):
    pytest.importorskip(CHECKER_MODULE)
    models = pytester.mkdir("models")
    (models / "lamp.py").write_text(LAMP.read_text())
    result = pytester.runpytest("models")
    result.assert_outcomes(passed=4, failed=1)


def test_the_examples_of_docs_verify_run():
    import doctest

    result = doctest.testfile(str(ROOT / "docs" / "verify.md"), module_relative=False)
    assert result.attempted >= 7
    assert result.failed == 0
