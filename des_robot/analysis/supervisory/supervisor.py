"""Supervisors a model declares: a plant, a specification, and the synthesised automaton.

A :class:`Supervisor` is synthesised once (:func:`supcon`) when declared. ``check`` runs its
:meth:`Supervisor.checks`; the runtime follows it with a :class:`Tracker`, which says whether
a command is enabled in the supervisor's current state and steps it on every executed
command and uncontrollable event; :func:`monitor` runs a specification over a string of
events and reports the first one that leaves its language.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from des_robot.analysis.supervisory import compose as _c
from des_robot.analysis.supervisory.arrays import ArrayAutomaton, arrays_of, build
from des_robot.analysis.supervisory.languages import included
from des_robot.core.automaton import Automaton
from des_robot.core.check import Check
from des_robot.errors import SupervisoryError

__all__ = ["Supervisor", "Tracker", "Violation", "monitor", "trace_events", "trace_robots"]


@dataclass(frozen=True)
class Supervisor:
    """A specification on a plant and the supremal supervisor that enforces it.

    Parameters
    ----------
    name : str
        Name of the supervisor (used in trace records and reports).
    plant : Automaton
        The plant (for a robot: the model's automaton, whose uncontrollable events cannot be
        disabled).
    spec : Automaton
        The specification, over events of the plant.
    description : str
        One line: what the specification asks, in words.
    sensors : sequence of SensorEvents
        The logical sensors whose band changes are events of ``plant``
        (:mod:`~des_robot.analysis.supervisory.sensed`); a run that enforces the supervisor
        emits them. Empty for a plant of commands and robot events only.

    Raises
    ------
    SupervisoryError
        If the plant and the specification cannot be composed (an event controllable in
        one and uncontrollable in the other, a specification event the plant lacks).

    Examples
    --------
    A robot that must not back up after a bump until it has gone forward again:

    >>> from des_robot import Automaton, Event
    >>> bump = Event("bump", controllable=False)
    >>> plant = Automaton(
    ...     "robot", states={"IDLE": {"initial": True, "marked": True}, "FWD": {}, "BWD": {}},
    ...     events=["go", "back", "stop", bump],
    ...     transitions=[("IDLE", "go", "FWD"), ("IDLE", "back", "BWD"), ("FWD", "stop", "IDLE"),
    ...                  ("BWD", "stop", "IDLE"), ("FWD", "bump", "IDLE")])
    >>> spec = Automaton(
    ...     "no-back-after-bump",
    ...     states={"OK": {"initial": True, "marked": True}, "BUMPED": {"marked": True}},
    ...     events=["back", "go", bump],
    ...     transitions=[("OK", "back", "OK"), ("OK", "go", "OK"), ("OK", "bump", "BUMPED"),
    ...                  ("BUMPED", "bump", "BUMPED"), ("BUMPED", "go", "OK")])
    >>> sup = Supervisor("no-back-after-bump", plant, spec)
    >>> [c.run().passed for c in sup.checks()], sup.disabled("IDLE|BUMPED")
    ([True, True, True, True], ['back'])
    """

    name: str
    plant: Automaton
    spec: Automaton
    description: str = ""
    sensors: tuple[Any, ...] = ()
    automaton: ArrayAutomaton = field(init=False, repr=False)
    """The synthesised supervisor (trim; its states are ``plant|spec`` pairs)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "sensors", tuple(self.sensors))
        sup = _c.supcon(arrays_of(self.plant), arrays_of(self.spec), name=self.name)
        object.__setattr__(self, "automaton", build(sup))

    @property
    def empty(self) -> bool:
        """Whether the supervisor allows nothing (an empty marked language)."""
        a = arrays_of(self.automaton)
        return not bool((_c.accessible_mask(a) & a.marked).any())

    def disabled(self, state: str) -> list[str]:
        """The plant's events the supervisor disables in ``state``, in alphabet order.

        Parameters
        ----------
        state : str
            A state of the supervisor (``"plant|spec"``, as :attr:`automaton` names them).

        Returns
        -------
        list of str
            The events enabled in the plant's state but not in the supervisor's.
        """
        on = set(self.automaton.enabled(state))
        # the plant's own state names may be compositions too (a plant with sensor events)
        parts = len(self.plant.initial.split("|"))
        plant_state = "|".join(state.split("|")[:parts])
        return [e for e in self.plant.enabled(plant_state) if e not in on]

    def checks(self) -> list[Check]:
        """Controllable, nonblocking, nonempty, and within the spec: what ``check`` runs."""
        sup, plant, spec = self.automaton, self.plant, self.spec

        def nonempty() -> tuple[str, Any] | None:
            return ("the supervisor is empty: no controllable, nonblocking behaviour meets "
                    f"{spec.name!r}", None) if self.empty else None

        def controllable() -> tuple[str, Any] | None:
            v = _c.controllability(arrays_of(plant), arrays_of(sup))
            return None if v else (v.reason, (*(v.witness or ()), v.event))

        def nonblocking() -> tuple[str, Any] | None:
            v = _c.nonblocking(arrays_of(sup))
            return None if v else (v.reason, v.witness)

        def within() -> tuple[str, Any] | None:
            both = _c.compose([arrays_of(plant), arrays_of(spec)]).result
            v = included(arrays_of(sup), both, closed=True)
            return None if v else (v.reason, v.witness)

        return [Check("nonempty", sup, nonempty),
                Check("controllable for the plant", sup, controllable),
                Check("nonblocking", sup, nonblocking),
                Check(f"within {spec.name}", sup, within)]

    def tracker(self) -> Tracker:
        """A fresh tracker in the initial state."""
        return Tracker(self.automaton)


class Tracker:
    """The current state of an automaton followed through a run.

    Events outside its alphabet leave the state alone; an event of its alphabet that is not
    enabled is a violation (the state is then ``None``, and everything is allowed).

    Parameters
    ----------
    automaton : Automaton
        The automaton followed (a supervisor's :attr:`Supervisor.automaton`, a spec).

    Examples
    --------
    >>> from des_robot import Automaton
    >>> spec = Automaton("once", states={"A": {"initial": True}, "B": {"marked": True}},
    ...                  events=["e"], transitions=[("A", "e", "B")])
    >>> t = Tracker(spec)
    >>> t.allows("e"), t.allows("e", times=2), t.observe("e"), t.observe("e"), t.state
    (True, False, True, False, None)
    """

    def __init__(self, automaton: Automaton) -> None:
        self.automaton = automaton
        self.alphabet = frozenset(automaton.events)
        self.state: str | None = automaton.initial
        """The current state, or ``None`` once the run has left the automaton's language."""

    def allows(self, event: str, times: int = 1) -> bool:
        """Whether ``event`` may happen now (``times`` times in a row).

        Parameters
        ----------
        event : str
            An event's name; one outside the alphabet is always allowed.
        times : int, default 1
            How many times in a row it must be allowed.

        Returns
        -------
        bool
            Whether the automaton can take it that often from its current state (always,
            once the run has left its language).
        """
        if self.state is None or event not in self.alphabet:
            return True
        state: str | None = self.state
        for _ in range(times):
            state = self.automaton.next_state(state, event) if state is not None else None
        return state is not None

    def observe(self, event: str) -> bool:
        """Step on ``event``; return False if it left the language.

        Parameters
        ----------
        event : str
            An event that happened; one outside the alphabet leaves the state alone.

        Returns
        -------
        bool
            False if this event was not enabled (the state becomes ``None``).
        """
        if self.state is None or event not in self.alphabet:
            return True
        self.state = self.automaton.next_state(self.state, event)
        return self.state is not None


@dataclass(frozen=True)
class Violation:
    """The first event of a string that leaves a specification's language.

    :func:`monitor` returns one.

    Parameters
    ----------
    index : int
        Position of the event in the string (0-based).
    event : str
        The event.
    state : str
        The specification's state in which it is not enabled.
    prefix : tuple of str
        The string before it (over the specification's alphabet).
    """

    index: int
    """Position of the event in the string (0-based)."""
    event: str
    """The event."""
    state: str
    """The specification's state in which it is not enabled."""
    prefix: tuple[str, ...]
    """The string before it (over the specification's alphabet)."""


def monitor(spec: Automaton, events: Iterable[str]) -> Violation | None:
    """Run ``spec`` over ``events`` (others ignored); the first violation, or ``None``.

    Parameters
    ----------
    spec : Automaton
        The specification.
    events : iterable of str
        A string of events (a run's, say); those outside ``spec``'s alphabet are skipped.

    Returns
    -------
    Violation or None
        The first event ``spec`` does not enable, ``None`` when the string stays in its
        language.

    Raises
    ------
    SupervisoryError
        If ``spec`` has no events.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> once = Automaton("once", states={"A": {"initial": True}, "B": {"marked": True}},
    ...                  events=["e"], transitions=[("A", "e", "B")])
    >>> monitor(once, ["x", "e", "x", "e"])
    Violation(index=3, event='e', state='B', prefix=('e',))
    """
    if not spec.events:
        raise SupervisoryError(f"specification {spec.name!r} has no events")
    t = Tracker(spec)
    prefix: list[str] = []
    for i, e in enumerate(events):
        if e not in t.alphabet:
            continue
        before = t.state
        if not t.observe(e):
            return Violation(i, e, str(before), tuple(prefix))
        prefix.append(e)
    return None


def trace_robots(records: Iterable[Mapping[str, Any]]) -> list[str]:
    """The robots a trace's records name (a fleet's), in order of their first record.

    A one-robot run's records name none: the list is empty.

    Examples
    --------
    >>> trace_robots([{"t": 0.0, "kind": "start", "robot": "b"},
    ...               {"t": 0.0, "kind": "start", "robot": "a"}])
    ['b', 'a']
    >>> trace_robots([{"t": 0.0, "kind": "start"}])
    []
    """
    seen: dict[str, None] = {}
    for rec in records:
        name = rec.get("robot")
        if isinstance(name, str):
            seen.setdefault(name, None)
    return list(seen)


_HOLD = 64
"""Events :func:`trace_events` holds back before giving them out, so that a command whose
broadcast came ``late`` steps after it can still be put before them."""


def trace_events(records: Iterable[Mapping[str, Any]], events: Iterable[str], *,
                 robot: str | None = None
                 ) -> Iterator[tuple[int, Mapping[str, Any], str]]:
    """The plant events a run's trace records show, in order: ``(index, record, event)``.

    A ``state`` record is one step of the automaton with its cause (a command or an
    uncontrollable event such as ``BUMP``), at the instant it happened; a direction change
    that the automaton routes through a rest state is two such steps, as the controller
    takes them. A ``sensor`` record is its ``event`` (a logical sensor's band change, the
    uncontrollable events of a plant with sensor events,
    :mod:`des_robot.analysis.supervisory.sensed`). A ``broadcast`` record is an executed
    command; when no ``state`` record showed it (a command that keeps the state, e.g.
    ``READ-SONAR``) it counts at the broadcast, or, when the broadcast says the automaton
    took ``late`` steps between the command and it (a bump during the latency back to the
    server), before those steps.
    Only events in ``events`` are reported.

    A fleet's trace interleaves its robots' records: ``robot`` names the robot whose events
    are wanted, and a record naming another robot is skipped (its index still counts).
    Without ``robot``, a record that names a robot is an error: the robots' events
    interleaved are no robot's string.

    Raises
    ------
    SupervisoryError
        If ``robot`` is not given and a record names a robot.
    """
    alphabet = set(events)
    shown: set[str] = set()
    held: deque[tuple[int, Mapping[str, Any], str]] = deque()  # events not yet given out
    for i, rec in enumerate(records):
        while len(held) > _HOLD:
            yield held.popleft()
        owner = rec.get("robot")
        if robot is None and owner is not None:
            raise SupervisoryError(
                f"record {i} names robot {owner!r}: a fleet's trace is read one robot at a "
                f"time (name the robot)")
        if owner != robot:
            continue
        kind = rec.get("kind")
        if kind == "state":
            cause = rec.get("cause")
            if isinstance(cause, str) and cause in alphabet:
                shown.add(cause)
                held.append((i, rec, cause))
        elif kind == "sensor":  # a logical sensor's band change: an uncontrollable event
            event = rec.get("event")
            if isinstance(event, str) and event in alphabet:
                held.append((i, rec, event))
        elif kind == "broadcast":
            cmd = rec.get("command")
            if isinstance(cmd, str) and cmd in alphabet:
                if cmd in shown:  # its steps were shown (a BUMP's broadcast too, say)
                    shown.discard(cmd)
                else:
                    # a command that kept the state counts at its broadcast; where the
                    # automaton took ``late`` steps between the command and its broadcast
                    # (a bump during the latency back), it came before those steps
                    late = rec.get("late", 0)
                    late = late if isinstance(late, int) and late > 0 else 0
                    held.insert(max(0, len(held) - late), (i, rec, cmd))
    yield from held
