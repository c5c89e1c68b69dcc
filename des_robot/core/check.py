"""Checks as objects: a named property of one model object, run later, and its result.

A model holds its declared checks (:attr:`des_robot.core.model.Model.checks`); the property
checks a model file declares are built in :mod:`des_robot.analysis.checks`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from des_robot.errors import CheckFailed, InvalidModel

__all__ = ["Check", "CheckResult", "assert_check", "valid"]


@dataclass(frozen=True)
class CheckResult:
    """The outcome of one check.

    Parameters
    ----------
    subject : str
        Name of the object checked (an automaton or a decision table).
    check : str
        Name of the check.
    passed : bool
        Whether the property holds.
    detail : str
        Why it failed (empty when it passed).
    witness : object
        The counterexample (a :class:`~des_robot.analysis.queries.Path`, a list of rows,
        ...) or None.

    Examples
    --------
    >>> r = CheckResult("door", "OPEN is reachable", True)
    >>> r.passed, r.detail, r.witness
    (True, '', None)
    """

    subject: str
    check: str
    passed: bool
    detail: str = ""
    witness: Any = None


@dataclass(frozen=True)
class Check:
    """A property of one object, to be run later.

    The checks of :mod:`des_robot.analysis.checks` build these; a model file lists them in
    its ``CHECKS`` (or a model's ``checks``), and ``des-robot check`` and pytest run them.

    Parameters
    ----------
    name : str
        What the property says, in a few words (shown in reports).
    subject : object
        The object checked; its ``name`` attribute (or its ``str``) names it in the result.
    func : callable
        Takes no argument; returns ``None`` when the property holds, else
        ``(detail, witness)``: why it failed and the counterexample.

    Examples
    --------
    >>> c = Check("is even", 3, lambda: None if 3 % 2 == 0 else ("3 is odd", 3))
    >>> c.run()
    CheckResult(subject='3', check='is even', passed=False, detail='3 is odd', witness=3)
    """

    name: str
    subject: Any
    func: Callable[[], tuple[str, Any] | None] = field(repr=False)

    @property
    def subject_name(self) -> str:
        """Name of the checked object."""
        return str(getattr(self.subject, "name", self.subject))

    def run(self) -> CheckResult:
        """Run the check and return its result (never raises for a failing property)."""
        outcome = self.func()
        if outcome is None:
            return CheckResult(self.subject_name, self.name, True)
        detail, witness = outcome
        return CheckResult(self.subject_name, self.name, False, detail, witness)


def assert_check(check: Check) -> CheckResult:
    """Run ``check``; raise :class:`CheckFailed` (an AssertionError) with the witness if it fails.

    Parameters
    ----------
    check : Check
        The check to run.

    Returns
    -------
    CheckResult
        The result, when the property holds.

    Raises
    ------
    CheckFailed
        When it does not: the message says the subject, the check and why; ``witness``
        holds the counterexample.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> from des_robot.analysis.checks import reachable
    >>> a = Automaton("a", states={"A": {"initial": True}, "B": {}}, events=["e"],
    ...               transitions=[("A", "e", "B")])
    >>> assert_check(reachable(a, "B")).passed
    True
    """
    result = check.run()
    if not result.passed:
        raise CheckFailed(f"{result.subject}: {result.check} failed: {result.detail}",
                          witness=result.witness)
    return result


def valid(obj: Any) -> Check:
    """The object's own validation (automaton rules or table checks) as one check.

    Parameters
    ----------
    obj : object
        Anything with a ``validate()`` that raises :class:`InvalidModel`: an
        :class:`~des_robot.core.automaton.Automaton`, a
        :class:`~des_robot.core.table.DecisionTable`, a :class:`~des_robot.core.model.Model`.

    Returns
    -------
    Check
        Named ``"valid"``; when it fails, the detail joins the problems and the witness
        lists them.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"A": {"initial": True}, "B": {}}, events=["e"],
    ...               transitions=[("A", "e", "B")])
    >>> for problem in valid(a).run().witness:
    ...     print(problem)
    [trap] States with no way out (declare terminal=True if meant): ['B']
    [blocking] No marked state: mark at least one state (marked=True) or switch off 'blocking'
    """

    def run() -> tuple[str, Any] | None:
        try:
            obj.validate()
        except InvalidModel as exc:
            return "; ".join(exc.problems), exc.problems
        return None

    return Check("valid", obj, run)
