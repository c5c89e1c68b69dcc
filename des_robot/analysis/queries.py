"""Property queries on automata that return witness paths of ``(state, event, state)`` steps."""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Set
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from des_robot.core.automaton import Automaton

__all__ = ["Path", "Step", "left_only_by", "passes_through", "reachable", "shortest_path"]


@dataclass(frozen=True)
class Step:
    """One transition of a path.

    Parameters
    ----------
    source : str
        The state it leaves.
    event : str
        The event taken.
    target : str
        The state it enters.

    Examples
    --------
    >>> print(Step("IDLE", "go", "FWD"))
    IDLE --go--> FWD
    """

    source: str
    event: str
    target: str

    def __str__(self) -> str:
        return f"{self.source} --{self.event}--> {self.target}"


class Path(tuple[Step, ...]):
    """A sequence of steps; prints as ``A --e--> B --f--> C``.

    A tuple: the queries return one as a witness, ``None`` where there is none.

    Parameters
    ----------
    iterable : iterable of Step, optional
        The steps, each starting where the one before ends; empty by default.

    Examples
    --------
    >>> p = Path([Step("IDLE", "go", "FWD"), Step("FWD", "stop", "IDLE")])
    >>> print(p)
    IDLE --go--> FWD --stop--> IDLE
    >>> p.states
    ['IDLE', 'FWD', 'IDLE']
    >>> print(Path())
    (empty path)
    """

    __slots__ = ()

    def __str__(self) -> str:
        if not self:
            return "(empty path)"
        text = str(self[0])
        for st in self[1:]:
            text += f" --{st.event}--> {st.target}"
        return text

    @property
    def states(self) -> list[str]:
        """The states visited, first to last."""
        return [self[0].source, *(s.target for s in self)] if self else []


def _check_states(aut: Automaton, names: Iterable[str]) -> set[str]:
    names = set(names)
    unknown = sorted(names - set(aut.states))
    if unknown:
        raise ValueError(f"unknown states {unknown!r} in automaton {aut.name!r}")
    return names


def _bfs(aut: Automaton, source: str, goal: set[str], *, avoid: Set[str] = frozenset(),
         nonempty: bool = False) -> Path | None:
    """Shortest path from ``source`` to a state of ``goal`` whose inner states avoid ``avoid``."""
    if source in goal and not nonempty:
        return Path()
    parent: dict[str, Step | None] = {source: None}
    queue = deque([source])
    while queue:
        u = queue.popleft()
        for _, v, ev in aut.graph.out_edges(u, keys=True):
            if v in goal and (v != source or nonempty):
                steps = [Step(u, ev, v)]
                node = u
                while parent[node] is not None:
                    st = parent[node]
                    assert st is not None
                    steps.append(st)
                    node = st.source
                return Path(reversed(steps))
            if v in parent or v in avoid:
                continue
            parent[v] = Step(u, ev, v)
            queue.append(v)
    return None


def reachable(aut: Automaton, target: str, *, source: str | None = None) -> Path | None:
    """A shortest witness path from ``source`` (default: the initial state) to ``target``.

    Parameters
    ----------
    aut : Automaton
        The automaton searched (a :class:`~des_robot.core.automaton.Automaton`).
    target : str
        The state to reach.
    source : str, optional
        The state to start from; the initial state by default.

    Returns
    -------
    Path or None
        The shortest path (empty when ``source`` is ``target``); ``None`` when ``target``
        cannot be reached.

    Raises
    ------
    ValueError
        If ``source`` or ``target`` is not a state of ``aut``.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"A": {"initial": True}, "B": {}}, events=["e"],
    ...               transitions=[("A", "e", "B")])
    >>> print(reachable(a, "B"))
    A --e--> B
    """
    src = aut.initial if source is None else source
    _check_states(aut, [src, target])
    return _bfs(aut, src, {target})


def shortest_path(aut: Automaton, source: str, target: str) -> Path:
    """The shortest path from ``source`` to ``target``.

    Parameters
    ----------
    aut : Automaton
        The automaton searched (a :class:`~des_robot.core.automaton.Automaton`).
    source : str
        The state to start from.
    target : str
        The state to reach.

    Returns
    -------
    Path
        A path with the fewest steps (empty when ``source`` is ``target``).

    Raises
    ------
    ValueError
        If a state is unknown or there is no path.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"A": {"initial": True}, "B": {}, "C": {}},
    ...               events=["e", "f"], transitions=[("A", "e", "B"), ("B", "f", "C")])
    >>> print(shortest_path(a, "A", "C"))
    A --e--> B --f--> C
    >>> shortest_path(a, "C", "A")
    Traceback (most recent call last):
    ...
    ValueError: no path from 'C' to 'A' in automaton 'a'
    """
    _check_states(aut, [source, target])
    path = _bfs(aut, source, {target})
    if path is None:
        raise ValueError(f"no path from {source!r} to {target!r} in automaton {aut.name!r}")
    return path


def passes_through(aut: Automaton, sources: Iterable[str], targets: Iterable[str],
                   via: Iterable[str]) -> Path | None:
    """Check that every path between two different states of the sets passes ``via``.

    Every path from a state of ``sources`` to a *different* state of ``targets`` must pass
    through a state of ``via``. Returns ``None`` when the property holds, else the shortest
    counterexample path.

    Parameters
    ----------
    aut : Automaton
        The automaton searched (a :class:`~des_robot.core.automaton.Automaton`).
    sources, targets : iterable of str
        Sets of state names (a set, a list or a tuple; not a single name).
    via : iterable of str
        The states every such path must pass, a set of names too.

    Returns
    -------
    Path or None
        ``None`` when the property holds, else a shortest path that bypasses ``via``.

    Raises
    ------
    ValueError
        If a set names a state ``aut`` does not have.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"I": {"initial": True}, "F": {}, "L": {}},
    ...               events=["f", "l", "s"],
    ...               transitions=[("I", "f", "F"), ("F", "s", "I"), ("I", "l", "L"),
    ...                            ("L", "s", "I"), ("F", "l", "L")])
    >>> print(passes_through(a, {"F", "L"}, {"F", "L"}, via={"I"}))
    F --l--> L
    """
    src = _check_states(aut, sources)
    dst = _check_states(aut, targets)
    mid = _check_states(aut, via)
    best: Path | None = None
    for s in sorted(src - mid):
        path = _bfs(aut, s, dst - mid - {s}, avoid=mid)
        if path is not None and (best is None or len(path) < len(best)):
            best = path
    return best


def left_only_by(aut: Automaton, state: str, events: Iterable[str]) -> Path | None:
    """Check that ``state`` is left (to another state) only by the given events.

    Parameters
    ----------
    aut : Automaton
        The automaton searched (a :class:`~des_robot.core.automaton.Automaton`).
    state : str
        The state's name.
    events : iterable of str
        The events allowed to take ``state`` to another state.

    Returns
    -------
    Path or None
        ``None`` when it holds, else the first offending transition as a one-step path.

    Raises
    ------
    ValueError
        If ``state`` or one of ``events`` is undeclared.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"A": {"initial": True}, "B": {}}, events=["e", "f"],
    ...               transitions=[("A", "e", "B"), ("A", "f", "B"), ("B", "e", "A")])
    >>> print(left_only_by(a, "A", ["e"]))
    A --f--> B
    >>> left_only_by(a, "B", ["e"]) is None
    True
    """
    _check_states(aut, [state])
    allowed = set(events)
    unknown = sorted(allowed - set(aut.events))
    if unknown:
        raise ValueError(f"unknown events {unknown!r} in automaton {aut.name!r}")
    for _, v, ev in aut.graph.out_edges(state, keys=True):
        if v != state and ev not in allowed:
            return Path([Step(state, ev, v)])
    return None
