"""Declared checks: named properties a model file asks to hold, run by the CLI and by pytest."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from des_robot import queries
from des_robot.errors import CheckFailed, InvalidModel

__all__ = [
    "Check",
    "CheckResult",
    "assert_check",
    "enabled_everywhere",
    "leads_to",
    "left_only_by",
    "passes_through",
    "reachable",
    "valid",
]


@dataclass(frozen=True)
class CheckResult:
    """The outcome of one check.

    Attributes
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
        The counterexample (a :class:`~des_robot.queries.Path`, a list of rows, ...) or None.
    """

    subject: str
    check: str
    passed: bool
    detail: str = ""
    witness: Any = None


@dataclass(frozen=True)
class Check:
    """A property of one object, to be run later.

    ``func`` returns ``None`` when the property holds, else ``(detail, witness)``.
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

    Examples
    --------
    >>> from des_robot import Automaton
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
    """The object's own validation (automaton rules or table checks) as one check."""

    def run() -> tuple[str, Any] | None:
        try:
            obj.validate()
        except InvalidModel as exc:
            return "; ".join(exc.problems), exc.problems
        return None

    return Check("valid", obj, run)


def reachable(aut: Any, target: str, *, name: str | None = None) -> Check:
    """Check that ``target`` is reachable from the initial state."""

    def run() -> tuple[str, Any] | None:
        path = queries.reachable(aut, target)
        return None if path is not None else (f"{target!r} is unreachable from "
                                              f"{aut.initial!r}", None)

    return Check(name or f"{target} is reachable", aut, run)


def passes_through(aut: Any, sources: Iterable[str], targets: Iterable[str],
                   via: Iterable[str], *, name: str | None = None) -> Check:
    """Check that every path between two different states of the sets passes ``via``."""
    src, dst, mid = sorted(sources), sorted(targets), sorted(via)
    label = "/".join(mid)

    def run() -> tuple[str, Any] | None:
        path = queries.passes_through(aut, src, dst, mid)
        return None if path is None else (f"{path} bypasses {label}", path)

    return Check(name or f"every path {src} -> {dst} passes {label}", aut, run)


def left_only_by(aut: Any, state: str, events: Iterable[str], *, name: str | None = None
                 ) -> Check:
    """Check that ``state`` is left only by the given events."""
    evs = sorted(events)

    def run() -> tuple[str, Any] | None:
        path = queries.left_only_by(aut, state, evs)
        return None if path is None else (f"{path} leaves {state} by another event than "
                                          f"{evs!r}", path)

    return Check(name or f"{state} is left only by {'/'.join(evs)}", aut, run)


def leads_to(aut: Any, states: Iterable[str], event: str, target: str, *,
             name: str | None = None) -> Check:
    """Check that ``event`` takes each of ``states`` to ``target``."""
    srcs = sorted(states)

    def run() -> tuple[str, Any] | None:
        bad = [s for s in srcs if aut.targets(s, event) != (target,)]
        if not bad:
            return None
        got = {s: list(aut.targets(s, event)) for s in bad}
        return f"{event} from {bad!r} does not lead (only) to {target}: {got!r}", bad

    return Check(name or f"{event} leads to {target} from {'/'.join(srcs)}", aut, run)


def enabled_everywhere(aut: Any, events: Iterable[str], *, name: str | None = None) -> Check:
    """Check that each event is accepted in every state."""
    evs = sorted(events)

    def run() -> tuple[str, Any] | None:
        bad = [f"{e} in {s}" for s in aut.states for e in evs if not aut.targets(s, e)]
        return None if not bad else (f"not accepted: {bad!r}", bad)

    return Check(name or f"{'/'.join(evs)} accepted in every state", aut, run)
