"""Finite automata on ``networkx.MultiDiGraph``: states, events and labelled transitions."""

from __future__ import annotations

import io
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import networkx as nx

from des_robot.core.rules import RULES
from des_robot.core.rules import validate as validate_rules
from des_robot.core.views import view
from des_robot.errors import DeclarationError

__all__ = ["Automaton", "Event", "State"]


@dataclass(frozen=True)
class State:
    """One state of an automaton.

    Parameters
    ----------
    name : str
        Unique name, e.g. ``"IDLE"``.
    initial : bool
        The automaton starts here; exactly one state must be initial.
    marked : bool
        A marked (accepting, "task complete") state, used by the nonblocking rule.
    fault : bool
        A fault state (drawn in red; e.g. the LABMATE's ``FAULT``).
    terminal : bool
        Declared as having no way out on purpose, so the trap rule leaves it alone.
    data : Mapping
        Free-form attributes carried into the networkx graph.

    Examples
    --------
    >>> s = State("IDLE", initial=True, marked=True)
    >>> s.initial, s.fault
    (True, False)
    """

    name: str
    initial: bool = False
    marked: bool = False
    fault: bool = False
    terminal: bool = False
    data: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Event:
    """One event of an automaton's alphabet.

    Parameters
    ----------
    name : str
        Unique name, e.g. ``"GO-FRWD"`` or ``"BUMP"``.
    controllable : bool
        Whether a controller can cause or prevent it (commands are; a bumper hit is not).
    observable : bool
        Whether the controller sees it happen.
    description : str
        One line for documentation and diagrams.

    Examples
    --------
    >>> Event("BUMP", controllable=False, description="a bumper is pressed")
    Event(name='BUMP', controllable=False, observable=True, description='a bumper is pressed')
    """

    name: str
    controllable: bool = True
    observable: bool = True
    description: str = ""


StateLike = State | str
EventLike = Event | str
TransitionLike = tuple[str, str, str]


def _as_states(states: Iterable[StateLike] | Mapping[str, Mapping[str, Any]],
               problems: list[str]) -> list[Any]:
    if not isinstance(states, Mapping):
        return [State(s) if isinstance(s, str) else s for s in states]
    out: list[Any] = []
    for name, opts in states.items():
        if not isinstance(opts, Mapping):
            problems.append(f"options of state {name!r} must be a mapping, got {opts!r}")
            continue
        unknown = sorted(set(opts) - {"initial", "marked", "fault", "terminal", "data"})
        if unknown:
            problems.append(f"state {name!r} has unknown options {unknown!r}")
            continue
        out.append(State(name, **dict(opts)))
    return out


def _as_events(events: Iterable[EventLike]) -> list[Any]:
    return [Event(e) if isinstance(e, str) else e for e in events]


class Automaton:
    """A deterministic-or-not finite automaton, checked at declaration.

    The declaration is refused as a whole (one :class:`DeclarationError` listing every
    offending name) when it cannot be a model: no or two initial states, a transition
    naming an undeclared state or event, a duplicate name, a value of the wrong type.
    A model that builds may still break the structural rules; run :meth:`validate`.

    Parameters
    ----------
    name : str
        Name of the automaton (used for file names and messages).
    states : iterable of State or str, or mapping name -> options
        The states. A bare string is a plain state.
    events : iterable of Event or str
        The alphabet. A bare string is a controllable, observable event.
    transitions : iterable of (source, event, target)
        Labelled transitions.
    complete_over : iterable of str, optional
        Ask the completeness rule to require a transition for each of these events in
        every state, except where ``ignored`` says otherwise.
    ignored : mapping state -> iterable of event names, optional
        Events deliberately not handled in a state (the completeness rule accepts it).
    rules_off : iterable of str, optional
        Names of validation rules switched off for this model (see :mod:`des_robot.core.rules`).
    description : str
        One line for documentation.

    Examples
    --------
    >>> door = Automaton(
    ...     "door",
    ...     states={"CLOSED": {"initial": True, "marked": True}, "OPEN": {}},
    ...     events=["open", "close"],
    ...     transitions=[("CLOSED", "open", "OPEN"), ("OPEN", "close", "CLOSED")],
    ... )
    >>> door.initial
    'CLOSED'
    >>> door.targets("CLOSED", "open")
    ('OPEN',)
    >>> door.validate()
    """

    def __init__(
        self,
        name: str,
        *,
        states: Iterable[StateLike] | Mapping[str, Mapping[str, Any]],
        events: Iterable[EventLike],
        transitions: Iterable[TransitionLike],
        complete_over: Iterable[str] | None = None,
        ignored: Mapping[str, Iterable[str]] | None = None,
        rules_off: Iterable[str] = (),
        description: str = "",
    ) -> None:
        problems: list[str] = []
        if not isinstance(name, str) or not name:
            problems.append(f"automaton name must be a non-empty string, got {name!r}")
        state_list = _as_states(states, problems)
        event_list = _as_events(events)
        trans_list = list(transitions)

        self.name = name
        """Name of the automaton."""
        self.description = description
        """One-line description."""
        self._states: dict[str, State] = {}
        self._events: dict[str, Event] = {}
        for s in state_list:
            if not isinstance(s, State) or not isinstance(s.name, str) or not s.name:
                problems.append(f"a state must be a State or a non-empty str, got {s!r}")
            elif s.name in self._states:
                problems.append(f"state {s.name!r} is declared twice")
            else:
                self._states[s.name] = s
                flags = ("initial", "marked", "fault", "terminal")
                wrong = [f for f in flags if not isinstance(getattr(s, f), bool)]
                if wrong:
                    problems.append(f"state {s.name!r}: {wrong!r} must be True or False")
                if not isinstance(s.data, Mapping):
                    problems.append(f"state {s.name!r}: data must be a mapping, got {s.data!r}")
                else:
                    clash = sorted(str(k) for k in s.data if k in flags)
                    if clash:
                        problems.append(f"state {s.name!r}: data keys {clash!r} are the "
                                        f"state's own flags; give them as State options, or "
                                        f"name the data otherwise")
        for e in event_list:
            if not isinstance(e, Event) or not isinstance(e.name, str) or not e.name:
                problems.append(f"an event must be an Event or a non-empty str, got {e!r}")
            elif e.name in self._events:
                problems.append(f"event {e.name!r} is declared twice")
            else:
                self._events[e.name] = e
                wrong = [f for f in ("controllable", "observable")
                         if not isinstance(getattr(e, f), bool)]
                if wrong:
                    problems.append(f"event {e.name!r}: {wrong!r} must be True or False")
        initials = [s.name for s in self._states.values() if s.initial]
        if not initials:
            problems.append("no initial state: mark exactly one state initial=True")
        elif len(initials) > 1:
            problems.append(f"two or more initial states: {initials!r}")

        bad_states: list[str] = []
        bad_events: list[str] = []
        for t in trans_list:
            if not (isinstance(t, tuple) and len(t) == 3 and all(isinstance(x, str) for x in t)):
                problems.append(f"a transition must be a (source, event, target) tuple of str, "
                                f"got {t!r}")
                continue
            src, ev, dst = t
            bad_states += [x for x in (src, dst) if x not in self._states]
            if ev not in self._events:
                bad_events.append(ev)
        if bad_states:
            problems.append(f"transitions name undeclared states: {sorted(set(bad_states))!r}")
        if bad_events:
            problems.append(f"transitions name events missing from the alphabet: "
                            f"{sorted(set(bad_events))!r}")

        self.complete_over: frozenset[str] | None = (
            None if complete_over is None else frozenset(complete_over))
        """Events the completeness rule requires in every state, or ``None``."""
        if self.complete_over is not None:
            missing = sorted(self.complete_over - set(self._events))
            if missing:
                problems.append(f"complete_over names undeclared events: {missing!r}")
        ign = {k: frozenset([v] if isinstance(v, str) else v) for k, v in (ignored or {}).items()}
        unknown_ign_states = sorted(set(ign) - set(self._states))
        unknown_ign_events = sorted({e for v in ign.values() for e in v} - set(self._events))
        if unknown_ign_states:
            problems.append(f"ignored names undeclared states: {unknown_ign_states!r}")
        if unknown_ign_events:
            problems.append(f"ignored names undeclared events: {unknown_ign_events!r}")
        self.ignored: Mapping[str, frozenset[str]] = MappingProxyType(ign)
        """Per state, the events deliberately left unhandled."""

        self.rules_off: frozenset[str] = frozenset(rules_off)
        """Validation rules switched off for this model."""
        unknown_rules = sorted(self.rules_off - set(RULES))
        if unknown_rules:
            problems.append(f"rules_off names unknown rules {unknown_rules!r}; "
                            f"must be among {sorted(RULES)!r}")
        if problems:
            raise DeclarationError(problems, subject=name if isinstance(name, str) else "")

        g = nx.MultiDiGraph(name=name)
        for s in self._states.values():
            # the data goes in as a dict, not as keywords: any key (``self``, a number, ...)
            # is an attribute, none can collide with add_node's own parameters
            g.add_node(s.name)
            g.nodes[s.name].update({**dict(s.data), "initial": s.initial, "marked": s.marked,
                                    "fault": s.fault, "terminal": s.terminal})
        delta: dict[tuple[str, str], list[str]] = {}
        for src, ev, dst in trans_list:
            targets = delta.setdefault((src, ev), [])
            if dst in targets:
                continue  # the same transition declared twice is one transition
            targets.append(dst)
            g.add_edge(src, dst, key=ev, event=ev,
                       controllable=self._events[ev].controllable,
                       observable=self._events[ev].observable)
        self._graph = nx.freeze(g)
        self._delta = {k: tuple(v) for k, v in delta.items()}
        self.initial: str = initials[0]
        """Name of the initial state."""

    # -- read access -------------------------------------------------------------------
    @property
    def graph(self) -> nx.MultiDiGraph:
        """The underlying (frozen) networkx graph: nodes are states, edge keys are events."""
        return self._graph

    @property
    def states(self) -> Mapping[str, State]:
        """States by name, in declaration order."""
        return MappingProxyType(self._states)

    @property
    def events(self) -> Mapping[str, Event]:
        """Events by name, in declaration order."""
        return MappingProxyType(self._events)

    @property
    def fault_states(self) -> tuple[str, ...]:
        """The states declared ``fault=True``, in declaration order (the LABMATE's FAULT)."""
        return tuple(n for n, st in self._states.items() if st.fault)

    def transitions(self) -> Iterator[tuple[str, str, str]]:
        """Iterate over ``(source, event, target)`` in declaration order."""
        for (src, ev), targets in self._delta.items():
            for dst in targets:
                yield (src, ev, dst)

    def targets(self, state: str, event: str) -> tuple[str, ...]:
        """Targets of ``event`` in ``state`` (empty when the event is not enabled there).

        Parameters
        ----------
        state : str
            A state's name.
        event : str
            An event's name.

        Returns
        -------
        tuple of str
            The target states, in declaration order; several on a nondeterministic model.
        """
        return self._delta.get((state, event), ())

    def step(self, state: str, event: str) -> str | None:
        """The one target of ``event`` in ``state``, or ``None`` if not enabled.

        Parameters
        ----------
        state : str
            A declared state.
        event : str
            A declared event.

        Returns
        -------
        str or None
            The target state.

        Raises
        ------
        ValueError
            If the state or event is undeclared, or the step is nondeterministic.

        Examples
        --------
        >>> door = Automaton("door", states={"CLOSED": {"initial": True}, "OPEN": {}},
        ...                  events=["open", "close"],
        ...                  transitions=[("CLOSED", "open", "OPEN"), ("OPEN", "close", "CLOSED")])
        >>> door.step("CLOSED", "open"), door.step("CLOSED", "close")
        ('OPEN', None)
        >>> door.step("CLOSED", "slam")
        Traceback (most recent call last):
        ...
        ValueError: unknown event 'slam' in automaton 'door'
        """
        if state not in self._states:
            raise ValueError(f"unknown state {state!r} in automaton {self.name!r}")
        if event not in self._events:
            raise ValueError(f"unknown event {event!r} in automaton {self.name!r}")
        targets = self._delta.get((state, event), ())
        if len(targets) > 1:
            raise ValueError(f"event {event!r} in state {state!r} is nondeterministic: "
                             f"{list(targets)!r}")
        return targets[0] if targets else None

    def next_state(self, state: str, event: str) -> str | None:
        """The first target of ``event`` in ``state``, or ``None``.

        :meth:`step` without the checks, for hot paths that only use declared names on a
        deterministic model.

        Parameters
        ----------
        state : str
            A declared state.
        event : str
            A declared event.

        Returns
        -------
        str or None
            The first declared target, ``None`` if ``event`` is not enabled in ``state``.
        """
        targets = self._delta.get((state, event))
        return targets[0] if targets else None

    def enabled(self, state: str) -> list[str]:
        """Events with at least one transition out of ``state``, in alphabet order.

        Parameters
        ----------
        state : str
            A state's name.

        Returns
        -------
        list of str
            The enabled events, in the order the alphabet declares them.
        """
        return [e for e in self._events if (state, e) in self._delta]

    def by_flag(self, flag: str) -> list[str]:
        """Names of the states whose boolean attribute ``flag`` is set (e.g. ``"marked"``).

        Parameters
        ----------
        flag : {"initial", "marked", "fault", "terminal"}
            A boolean attribute of :class:`State`.

        Returns
        -------
        list of str
            The states with the flag set, in declaration order.

        Examples
        --------
        >>> door = Automaton("door", states={"CLOSED": {"initial": True, "marked": True},
        ...                                  "OPEN": {}},
        ...                  events=["open"], transitions=[("CLOSED", "open", "OPEN")])
        >>> door.by_flag("marked"), door.enabled("CLOSED"), door.enabled("OPEN")
        (['CLOSED'], ['open'], [])
        """
        return [s.name for s in self._states.values() if getattr(s, flag)]

    # -- checks and export -------------------------------------------------------------
    def validate(self) -> None:
        """Run every rule not switched off; raise one :class:`InvalidModel` listing all problems.

        Raises
        ------
        InvalidModel
            With ``.problems`` holding one sentence per broken rule.
        """
        validate_rules(self)

    def to_graphml(self, path: str | None = None) -> str:
        """Write GraphML (to ``path`` if given) and return its text.

        Parameters
        ----------
        path : str, optional
            A file to write the text to (UTF-8); by default nothing is written.

        Returns
        -------
        str
            The GraphML document: the states with their flags and data (data that is not a
            string or number as its ``repr``), the transitions with their event and flags.
        """
        g = nx.MultiDiGraph(self._graph)
        for node in g.nodes:
            for key in [k for k, v in g.nodes[node].items() if not isinstance(v, (str, int,
                                                                                  float, bool))]:
                g.nodes[node][key] = repr(g.nodes[node][key])
        buf = io.BytesIO()
        nx.write_graphml(g, buf)
        text = buf.getvalue().decode()
        if path is not None:
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text)
        return text

    def __repr__(self) -> str:
        return (f"Automaton({self.name!r}, {len(self._states)} states, "
                f"{len(self._events)} events, {self._graph.number_of_edges()} transitions)")

    # Jupyter representations, drawn by the diagram layer through core.views
    def _repr_svg_(self) -> str | None:
        return view("automaton-svg", self)

    def _repr_markdown_(self) -> str:
        return f"```mermaid\n{view('automaton-mermaid', self)}```\n"
