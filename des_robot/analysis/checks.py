"""Declared checks: named properties a model file asks to hold, run by the CLI and by pytest.

:class:`Check`, :class:`CheckResult`, :func:`valid` and :func:`assert_check` are defined in
:mod:`des_robot.core.check` (a model holds its checks) and re-exported here with the
property checks built on :mod:`des_robot.analysis.queries`.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from des_robot.analysis import queries
from des_robot.analysis import supervisory as sv
from des_robot.core.check import Check, CheckResult, assert_check, valid
from des_robot.errors import DeclarationError

__all__ = [
    "Check",
    "CheckResult",
    "assert_check",
    "controllable",
    "enabled_everywhere",
    "equivalent",
    "leads_to",
    "left_only_by",
    "nonblocking",
    "passes_through",
    "reachable",
    "valid",
]


def reachable(aut: Any, target: str, *, name: str | None = None) -> Check:
    """Check that ``target`` is reachable from the initial state.

    Parameters
    ----------
    aut : Automaton
        The automaton checked (a :class:`~des_robot.core.automaton.Automaton`).
    target : str
        A state's name.
    name : str, optional
        The check's name in reports; by default one that says the property.

    Returns
    -------
    Check
        Run it with :meth:`Check.run` or :func:`assert_check`, or list it in the model
        file's ``CHECKS``.

    Examples
    --------
    >>> from des_robot import Automaton, Event
    >>> robot = Automaton(
    ...     "robot", states={"IDLE": {"initial": True, "marked": True}, "FWD": {}, "LEFT": {}},
    ...     events=["go", "left", "stop", Event("bump", controllable=False)],
    ...     transitions=[("IDLE", "go", "FWD"), ("IDLE", "left", "LEFT"),
    ...                  ("FWD", "left", "LEFT"), ("FWD", "stop", "IDLE"), ("LEFT", "stop", "IDLE"),
    ...                  ("FWD", "bump", "IDLE"), ("LEFT", "bump", "IDLE")])
    >>> reachable(robot, "LEFT").run().passed
    True
    """

    def run() -> tuple[str, Any] | None:
        path = queries.reachable(aut, target)
        return None if path is not None else (f"{target!r} is unreachable from "
                                              f"{aut.initial!r}", None)

    return Check(name or f"{target} is reachable", aut, run)


def passes_through(aut: Any, sources: Iterable[str], targets: Iterable[str],
                   via: Iterable[str], *, name: str | None = None) -> Check:
    """Check that every path between two different states of the sets passes ``via``.

    The paper's "every change of direction passes IDLE": every path from a state of
    ``sources`` to a *different* state of ``targets`` passes a state of ``via``. The
    witness of a failure is the shortest path that bypasses them
    (:func:`des_robot.analysis.queries.passes_through`).

    Parameters
    ----------
    aut : Automaton
        The automaton checked (a :class:`~des_robot.core.automaton.Automaton`).
    sources, targets : iterable of str
        Sets of state names (a set, a list or a tuple; not a single name).
    via : iterable of str
        The states every such path must pass, a set of names too.
    name : str, optional
        The check's name in reports; by default one that says the property.

    Returns
    -------
    Check
        Run it with :meth:`Check.run` or :func:`assert_check`, or list it in the model
        file's ``CHECKS``.

    Raises
    ------
    ValueError
        When run, if a set names an undeclared state.

    Examples
    --------
    >>> from des_robot import Automaton, Event
    >>> robot = Automaton(
    ...     "robot", states={"IDLE": {"initial": True, "marked": True}, "FWD": {}, "LEFT": {}},
    ...     events=["go", "left", "stop", Event("bump", controllable=False)],
    ...     transitions=[("IDLE", "go", "FWD"), ("IDLE", "left", "LEFT"),
    ...                  ("FWD", "left", "LEFT"), ("FWD", "stop", "IDLE"), ("LEFT", "stop", "IDLE"),
    ...                  ("FWD", "bump", "IDLE"), ("LEFT", "bump", "IDLE")])
    >>> check = passes_through(robot, {"FWD", "LEFT"}, {"FWD", "LEFT"}, via={"IDLE"})
    >>> check.run().detail
    'FWD --left--> LEFT bypasses IDLE'
    """
    src, dst, mid = sorted(sources), sorted(targets), sorted(via)
    label = "/".join(mid)

    def run() -> tuple[str, Any] | None:
        path = queries.passes_through(aut, src, dst, mid)
        return None if path is None else (f"{path} bypasses {label}", path)

    return Check(name or f"every path {src} -> {dst} passes {label}", aut, run)


def left_only_by(aut: Any, state: str, events: Iterable[str], *, name: str | None = None
                 ) -> Check:
    """Check that ``state`` is left only by the given events.

    Parameters
    ----------
    aut : Automaton
        The automaton checked (a :class:`~des_robot.core.automaton.Automaton`).
    state : str
        A state's name.
    events : iterable of str
        The events that may take ``state`` to another state; self-loops of other events
        are allowed.
    name : str, optional
        The check's name in reports; by default one that says the property.

    Returns
    -------
    Check
        Run it with :meth:`Check.run` or :func:`assert_check`, or list it in the model
        file's ``CHECKS``.

    Raises
    ------
    ValueError
        When run, if ``state`` or an event is undeclared.

    Examples
    --------
    >>> from des_robot import Automaton, Event
    >>> robot = Automaton(
    ...     "robot", states={"IDLE": {"initial": True, "marked": True}, "FWD": {}, "LEFT": {}},
    ...     events=["go", "left", "stop", Event("bump", controllable=False)],
    ...     transitions=[("IDLE", "go", "FWD"), ("IDLE", "left", "LEFT"),
    ...                  ("FWD", "left", "LEFT"), ("FWD", "stop", "IDLE"), ("LEFT", "stop", "IDLE"),
    ...                  ("FWD", "bump", "IDLE"), ("LEFT", "bump", "IDLE")])
    >>> left_only_by(robot, "FWD", ["stop", "bump"]).run().detail
    "FWD --left--> LEFT leaves FWD by another event than ['bump', 'stop']"
    """
    evs = sorted(events)

    def run() -> tuple[str, Any] | None:
        path = queries.left_only_by(aut, state, evs)
        return None if path is None else (f"{path} leaves {state} by another event than "
                                          f"{evs!r}", path)

    return Check(name or f"{state} is left only by {'/'.join(evs)}", aut, run)


def leads_to(aut: Any, states: Iterable[str], event: str, target: str, *,
             name: str | None = None) -> Check:
    """Check that ``event`` takes each of ``states`` to ``target``.

    Unlike :func:`passes_through`, whose arguments are all sets, ``target`` is one state:
    the check holds when ``event`` is enabled in each of ``states`` and leads only there.

    Parameters
    ----------
    aut : Automaton
        The automaton checked (a :class:`~des_robot.core.automaton.Automaton`).
    states : iterable of str
        The states it starts from, a set of names (a single name is not a set).
    event : str
        The event's name.
    target : str
        The one state it must lead to.
    name : str, optional
        The check's name in reports; by default one that says the property.

    Returns
    -------
    Check
        Run it with :meth:`Check.run` or :func:`assert_check`, or list it in the model
        file's ``CHECKS``.

    Examples
    --------
    >>> from des_robot import Automaton, Event
    >>> robot = Automaton(
    ...     "robot", states={"IDLE": {"initial": True, "marked": True}, "FWD": {}, "LEFT": {}},
    ...     events=["go", "left", "stop", Event("bump", controllable=False)],
    ...     transitions=[("IDLE", "go", "FWD"), ("IDLE", "left", "LEFT"),
    ...                  ("FWD", "left", "LEFT"), ("FWD", "stop", "IDLE"), ("LEFT", "stop", "IDLE"),
    ...                  ("FWD", "bump", "IDLE"), ("LEFT", "bump", "IDLE")])
    >>> leads_to(robot, {"FWD", "LEFT"}, "stop", "IDLE").run().passed
    True
    >>> leads_to(robot, {"IDLE", "FWD"}, "stop", "IDLE").run().detail
    "stop from ['IDLE'] does not lead (only) to IDLE: {'IDLE': []}"
    """
    if not isinstance(target, str) or isinstance(states, str):
        # the sets of passes_through beside it invite a set here: say which argument is which
        raise DeclarationError([
            f"leads_to(aut, states, event, target): target must be one state name, got "
            f"{target!r}; states is the set of states it starts from"
            if not isinstance(target, str) else
            f"leads_to(aut, states, event, target): states must be a set of state names, "
            f"got the string {states!r}"])
    srcs = sorted(states)

    def run() -> tuple[str, Any] | None:
        bad = [s for s in srcs if aut.targets(s, event) != (target,)]
        if not bad:
            return None
        got = {s: list(aut.targets(s, event)) for s in bad}
        return f"{event} from {bad!r} does not lead (only) to {target}: {got!r}", bad

    return Check(name or f"{event} leads to {target} from {'/'.join(srcs)}", aut, run)


def enabled_everywhere(aut: Any, events: Iterable[str], *, name: str | None = None) -> Check:
    """Check that each event is accepted in every state.

    Parameters
    ----------
    aut : Automaton
        The automaton checked (a :class:`~des_robot.core.automaton.Automaton`).
    events : iterable of str
        The events that must be enabled in every state (a bump, an emergency stop).
    name : str, optional
        The check's name in reports; by default one that says the property.

    Returns
    -------
    Check
        Run it with :meth:`Check.run` or :func:`assert_check`, or list it in the model
        file's ``CHECKS``.

    Examples
    --------
    >>> from des_robot import Automaton, Event
    >>> robot = Automaton(
    ...     "robot", states={"IDLE": {"initial": True, "marked": True}, "FWD": {}, "LEFT": {}},
    ...     events=["go", "left", "stop", Event("bump", controllable=False)],
    ...     transitions=[("IDLE", "go", "FWD"), ("IDLE", "left", "LEFT"),
    ...                  ("FWD", "left", "LEFT"), ("FWD", "stop", "IDLE"), ("LEFT", "stop", "IDLE"),
    ...                  ("FWD", "bump", "IDLE"), ("LEFT", "bump", "IDLE")])
    >>> enabled_everywhere(robot, ["bump"]).run().detail
    "not accepted: ['bump in IDLE']"
    """
    evs = sorted(events)

    def run() -> tuple[str, Any] | None:
        bad = [f"{e} in {s}" for s in aut.states for e in evs if not aut.targets(s, e)]
        return None if not bad else (f"not accepted: {bad!r}", bad)

    return Check(name or f"{'/'.join(evs)} accepted in every state", aut, run)


# -- supervisory control ---------------------------------------------------------------------
def _word(w: Iterable[str] | None) -> str:
    w = list(w or ())
    return " ".join(w) if w else "(empty string)"


def controllable(plant: Any, spec: Any, *, name: str | None = None) -> Check:
    """Check that ``spec`` is controllable with respect to ``plant``.

    Fails with the shortest string after which the plant can do an uncontrollable event the
    spec disables (the witness is that string, the event appended).

    Parameters
    ----------
    plant : Automaton
        The plant (or a :class:`~des_robot.analysis.supervisory.ArrayAutomaton`).
    spec : Automaton
        The specification or supervisor, over the plant's events.
    name : str, optional
        The check's name in reports; by default one that says the property.

    Returns
    -------
    Check
        A check of ``spec``.

    Examples
    --------
    >>> from des_robot import Automaton, Event
    >>> events = ["go", "stop", Event("bump", controllable=False)]
    >>> states = {"IDLE": {"initial": True, "marked": True}, "FWD": {}}
    >>> plant = Automaton("plant", states=states, events=events,
    ...                   transitions=[("IDLE", "go", "FWD"), ("FWD", "stop", "IDLE"),
    ...                                ("FWD", "bump", "IDLE")])
    >>> spec = Automaton("no-bump", states=states, events=events,
    ...                  transitions=[("IDLE", "go", "FWD"), ("FWD", "stop", "IDLE")])
    >>> controllable(plant, spec).run().detail
    'after go the plant can do the uncontrollable bump, which no-bump disables'
    """

    def run() -> tuple[str, Any] | None:
        v = sv.is_controllable(plant, spec)
        if v:
            return None
        w = (*(v.witness or ()), v.event or "")
        return (f"after {_word(v.witness)} the plant can do the uncontrollable {v.event}, "
                f"which {spec.name} disables", w)

    return Check(name or f"{spec.name} is controllable for {plant.name}", spec, run)


def nonblocking(aut: Any, *, name: str | None = None) -> Check:
    """Check that every reachable state of ``aut`` can still reach a marked state.

    Fails with the shortest string to a state from which no marked state is reachable.

    Parameters
    ----------
    aut : Automaton
        The automaton checked (a :class:`~des_robot.core.automaton.Automaton`).
    name : str, optional
        The check's name in reports; by default one that says the property.

    Returns
    -------
    Check
        Run it with :meth:`Check.run` or :func:`assert_check`, or list it in the model
        file's ``CHECKS``.

    Examples
    --------
    >>> from des_robot import Automaton, Event
    >>> robot = Automaton(
    ...     "robot", states={"IDLE": {"initial": True, "marked": True}, "FWD": {}, "LEFT": {}},
    ...     events=["go", "left", "stop", Event("bump", controllable=False)],
    ...     transitions=[("IDLE", "go", "FWD"), ("IDLE", "left", "LEFT"),
    ...                  ("FWD", "left", "LEFT"), ("FWD", "stop", "IDLE"), ("LEFT", "stop", "IDLE"),
    ...                  ("FWD", "bump", "IDLE"), ("LEFT", "bump", "IDLE")])
    >>> nonblocking(robot).run().passed
    True
    """

    def run() -> tuple[str, Any] | None:
        v = sv.is_nonblocking(aut)
        if v:
            return None
        return f"after {_word(v.witness)} no marked state can be reached", v.witness

    return Check(name or "nonblocking", aut, run)


def equivalent(a: Any, b: Any, *, closed: bool = False, name: str | None = None) -> Check:
    """Check that ``a`` and ``b`` have the same marked language (``closed``: closed language).

    Fails with a shortest string in one language and not in the other.

    Parameters
    ----------
    a, b : Automaton
        The automata compared, over the same events; the check's subject is ``a``.
    closed : bool, default False
        Compare the closed languages (every string the automata can do) instead of the
        marked ones.
    name : str, optional
        The check's name in reports; by default one that says the property.

    Returns
    -------
    Check
        Run it with :meth:`Check.run` or :func:`assert_check`, or list it in the model
        file's ``CHECKS``.

    Examples
    --------
    >>> from des_robot import Automaton, Event
    >>> robot = Automaton(
    ...     "robot", states={"IDLE": {"initial": True, "marked": True}, "FWD": {}, "LEFT": {}},
    ...     events=["go", "left", "stop", Event("bump", controllable=False)],
    ...     transitions=[("IDLE", "go", "FWD"), ("IDLE", "left", "LEFT"),
    ...                  ("FWD", "left", "LEFT"), ("FWD", "stop", "IDLE"), ("LEFT", "stop", "IDLE"),
    ...                  ("FWD", "bump", "IDLE"), ("LEFT", "bump", "IDLE")])
    >>> equivalent(robot, robot).run().passed
    True
    """

    def run() -> tuple[str, Any] | None:
        v = sv.language_equal(a, b, closed=closed)
        return None if v else (v.reason, v.witness)

    which = "closed" if closed else "marked"
    return Check(name or f"same {which} language as {b.name}", a, run)
