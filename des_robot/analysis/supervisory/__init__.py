"""Supervisory control of discrete-event systems (Ramadge-Wonham) on :class:`Automaton`.

Composition, reachability, controllability, the supremal controllable and nonblocking
supervisor, projection, determinisation, minimisation, language comparison with witness
strings, and libFAUDES's ``.gen`` files. Also importable as :mod:`des_robot.supervisory`.

Inside, automata are integer arrays (:mod:`.arrays`); the functions take and return
:class:`Automaton` objects. What they return is an :class:`.arrays.ArrayAutomaton`, which
builds its networkx graph only when asked, and is never validated on construction: a
product may well have blocking states; ``validate()`` remains a separate, explicit step.

Examples
--------
>>> from des_robot import Automaton, Event
>>> machine = Automaton("machine", states={"I": {"initial": True, "marked": True}, "W": {}},
...                     events=["start", Event("finish", controllable=False)],
...                     transitions=[("I", "start", "W"), ("W", "finish", "I")])
>>> once = Automaton("once", states={"0": {"initial": True, "marked": True}, "1": {}},
...                  events=["start", Event("finish", controllable=False)],
...                  transitions=[("0", "start", "1"), ("1", "finish", "1")])
>>> is_controllable(machine, once).holds
True
>>> s = supcon(machine, once)
>>> sorted(s.states), is_empty(s)
(['I|0'], False)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from des_robot.analysis.supervisory import compose as _c
from des_robot.analysis.supervisory.arrays import ArrayAutomaton, Arrays, arrays_of, build
from des_robot.analysis.supervisory.compose import Verdict
from des_robot.analysis.supervisory.gen import parse_gen, write_gen
from des_robot.analysis.supervisory.languages import included, minimal
from des_robot.analysis.supervisory.subsets import determinise, projection
from des_robot.analysis.supervisory.supervisor import Supervisor, Tracker, Violation, monitor
from des_robot.core.automaton import Automaton, Event
from des_robot.core.loader import regular_file
from des_robot.errors import GenFormatError, SupervisoryError

__all__ = [
    "ArrayAutomaton",
    "Supervisor",
    "Tracker",
    "Verdict",
    "Violation",
    "accessible",
    "coaccessible",
    "deterministic",
    "from_gen",
    "is_controllable",
    "is_empty",
    "is_nonblocking",
    "is_trim",
    "language_equal",
    "language_included",
    "minimize",
    "monitor",
    "parallel",
    "product",
    "project",
    "rename",
    "supcon",
    "to_gen",
    "trim",
]


def parallel(*automata: Automaton, name: str | None = None) -> ArrayAutomaton:
    """Synchronous composition: shared events synchronise, private ones interleave.

    A composed state is named ``"a|b|..."`` after its components' states and is marked when
    every component's is. Only the accessible part is built.

    Parameters
    ----------
    *automata : Automaton
        The components.
    name : str, optional
        The result's name; by default one made from the inputs'.

    Returns
    -------
    ArrayAutomaton
        The accessible part of the composition.

    Raises
    ------
    SupervisoryError
        If two automata disagree on an event's controllability.
    """
    return build(_c.compose([arrays_of(a) for a in automata], name=name).result)


def product(*automata: Automaton, name: str | None = None) -> ArrayAutomaton:
    """Product: only the events common to every alphabet occur, all synchronised.

    Parameters
    ----------
    *automata : Automaton
        The components.
    name : str, optional
        The result's name; by default one made from the inputs'.

    Returns
    -------
    ArrayAutomaton
        The accessible part of the product.

    Raises
    ------
    SupervisoryError
        If two automata disagree on an event's controllability.
    """
    return build(_c.compose([arrays_of(a) for a in automata], shared_only=True,
                            name=name).result)


def accessible(a: Automaton) -> ArrayAutomaton:
    """The part of ``a`` reachable from its initial state.

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).

    Returns
    -------
    ArrayAutomaton
    """
    return build(_c.accessible(arrays_of(a)))


def coaccessible(a: Automaton) -> ArrayAutomaton:
    """The part of ``a`` from which a marked state can be reached.

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).

    Returns
    -------
    ArrayAutomaton
    """
    return build(_c.coaccessible(arrays_of(a)))


def trim(a: Automaton) -> ArrayAutomaton:
    """The accessible and coaccessible part (the empty automaton when nothing is left).

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).

    Returns
    -------
    ArrayAutomaton
    """
    return build(_c.trim(arrays_of(a)))


def is_trim(a: Automaton) -> bool:
    """Whether every state is accessible and coaccessible.

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).

    Returns
    -------
    bool
    """
    arr = arrays_of(a)
    return bool((_c.accessible_mask(arr) & _c.coaccessible_mask(arr)).all())


def is_nonblocking(a: Automaton) -> Verdict:
    """Whether every accessible state can reach a marked state.

    When not, the witness is a shortest string to a state from which no marked state is
    reachable.

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).

    Returns
    -------
    Verdict
        Truthy when it holds; else with the witness string.
    """
    return _c.nonblocking(arrays_of(a))


def is_empty(a: Automaton) -> bool:
    """Whether the marked language is empty (no accessible marked state).

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).

    Returns
    -------
    bool
    """
    arr = arrays_of(a)
    return not bool((_c.accessible_mask(arr) & arr.marked).any())


def is_controllable(plant: Automaton, spec: Automaton) -> Verdict:
    """Whether ``spec``'s closed language is controllable with respect to ``plant``.

    As libFAUDES ``IsControllable``: no string of both closed languages may be followed by an
    uncontrollable event the plant allows and the spec does not. The spec may leave plant
    events out (they are unconstrained). The witness is the shortest such string; ``event``
    names the uncontrollable event.

    Parameters
    ----------
    plant : Automaton
        The plant.
    spec : Automaton
        The specification, over events of the plant.

    Returns
    -------
    Verdict
        Truthy when controllable; else the witness string and the uncontrollable ``event``.

    Raises
    ------
    SupervisoryError
        If the spec uses an event the plant lacks, or they disagree on a controllability.
    """
    return _c.controllability(arrays_of(plant), arrays_of(spec))


def supcon(plant: Automaton, spec: Automaton, *, name: str | None = None) -> ArrayAutomaton:
    """The supremal controllable and nonblocking supervisor, trim (libFAUDES ``SupCon``).

    Its marked language is the supremal controllable sublanguage of
    ``Lm(plant) ∩ Lm(spec)`` with respect to the plant's uncontrollable events, and its closed
    language the prefixes of that. When that language is empty, the result is one unmarked
    initial state with no transitions, and :func:`is_empty` says so.

    Parameters
    ----------
    plant : Automaton
        The plant; its uncontrollable events cannot be disabled.
    spec : Automaton
        The specification, over events of the plant.
    name : str, optional
        The result's name; by default one made from the inputs'.

    Returns
    -------
    ArrayAutomaton
        The supervisor; its states are ``"plant|spec"`` pairs.

    Raises
    ------
    SupervisoryError
        If the spec uses an event the plant lacks, or they disagree on a controllability.
    """
    return build(_c.supcon(arrays_of(plant), arrays_of(spec), name=name))


def project(a: Automaton, events: Iterable[str], *, name: str | None = None
            ) -> ArrayAutomaton:
    """Natural projection onto ``events``, determinised (subset construction).

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).
    events : iterable of str
        The events kept; the others are erased.
    name : str, optional
        The result's name; by default one made from the inputs'.

    Returns
    -------
    ArrayAutomaton
        A deterministic automaton over ``events``.
    """
    return build(projection(arrays_of(a), events, name=name))


def deterministic(a: Automaton) -> ArrayAutomaton:
    """An equivalent deterministic automaton (accessible subsets of states).

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).

    Returns
    -------
    ArrayAutomaton
    """
    return build(determinise(arrays_of(a)))


def minimize(a: Automaton) -> ArrayAutomaton:
    """The minimal deterministic automaton with the same closed and marked languages.

    Hopcroft's partition refinement on the accessible, determinised input; for a trim
    deterministic input the state count is the minimal one (as libFAUDES ``StateMin``).

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).

    Returns
    -------
    ArrayAutomaton
    """
    return build(minimal(arrays_of(a)))


def language_included(a: Automaton, b: Automaton, *, closed: bool = False) -> Verdict:
    """Whether the marked (``closed``: closed) language of ``a`` is included in ``b``'s.

    When not, the witness is a shortest string in ``a``'s language and not in ``b``'s.

    Parameters
    ----------
    a, b : Automaton
        The automata compared.
    closed : bool, default False
        Compare the closed languages instead of the marked ones.

    Returns
    -------
    Verdict
        Truthy when it holds; else with the witness string.
    """
    return included(arrays_of(a), arrays_of(b), closed=closed)


def language_equal(a: Automaton, b: Automaton, *, closed: bool = False) -> Verdict:
    """Whether ``a`` and ``b`` have the same marked (``closed``: closed) language.

    Parameters
    ----------
    a, b : Automaton
        The automata compared.
    closed : bool, default False
        Compare the closed languages instead of the marked ones.

    Returns
    -------
    Verdict
        Truthy when equal; else a shortest string in one language and not the other.
    """
    one = language_included(a, b, closed=closed)
    return one if not one else language_included(b, a, closed=closed)


def rename(a: Automaton, events: Callable[[str], str], *, states: Callable[[str], str]
           | None = None, name: str | None = None) -> ArrayAutomaton:
    """A copy of ``a`` with every event (and optionally state) renamed by a function.

    Used to make copies of one plant, e.g. ``rename(labmate, lambda e: f"{e}.1")``.

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).
    events : callable
        ``events(name) -> new name``, for every event.
    states : callable, optional
        ``states(name) -> new name``, for every state; by default states keep their names.
    name : str, optional
        The result's name; by default ``a``'s.

    Returns
    -------
    ArrayAutomaton
        The renamed copy (controllability and observability kept).

    Raises
    ------
    SupervisoryError
        If the renaming merges two events.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"A": {"initial": True, "marked": True}}, events=["e"],
    ...               transitions=[("A", "e", "A")])
    >>> list(rename(a, lambda e: f"{e}.1").events)
    ['e.1']
    """
    arr = arrays_of(a)
    evs = [Event(events(e.name), e.controllable, e.observable, e.description)
           for e in arr.events]
    if len({e.name for e in evs}) != len(evs):
        raise SupervisoryError(f"renaming the events of {a.name!r} merges two of them")
    names = arr.names()
    new_names = names if states is None else [states(s) for s in names]
    out = Arrays(name or a.name, evs, arr.init, arr.marked, arr.src, arr.ev, arr.dst,
                 names=new_names, fault=arr.fault)
    return build(out)


def to_gen(a: Automaton, path: str | Path | None = None) -> str:
    """The libFAUDES ``.gen`` text of ``a`` (written to ``path`` if given).

    Parameters
    ----------
    a : Automaton
        The automaton (an :class:`Automaton` or an :class:`ArrayAutomaton`).
    path : str or pathlib.Path, optional
        A file to write the text to (UTF-8).

    Returns
    -------
    str
        The ``.gen`` text; :func:`from_gen` reads it back.
    """
    text = write_gen(arrays_of(a))
    if path is not None:
        Path(path).write_text(text, encoding="utf-8")
    return text


def from_gen(source: str | Path) -> ArrayAutomaton:
    """Read a libFAUDES ``.gen`` file (a path) or text (a string holding ``<Generator``).

    Parameters
    ----------
    source : str or pathlib.Path
        A path, or the text itself.

    Returns
    -------
    ArrayAutomaton
        The automaton.

    Raises
    ------
    GenFormatError
        With the file and line of what cannot be read.

    Examples
    --------
    >>> from des_robot import Automaton
    >>> a = Automaton("a", states={"A": {"initial": True, "marked": True}, "B": {}},
    ...               events=["e"], transitions=[("A", "e", "B"), ("B", "e", "A")])
    >>> b = from_gen(to_gen(a))
    >>> sorted(b.states), bool(language_equal(a, b))
    (['A', 'B'], True)
    """
    if isinstance(source, str) and "<Generator" in source:
        return build(parse_gen(source))
    p = regular_file(source, error=GenFormatError)  # a FIFO would block the read
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise GenFormatError(f"{p}: cannot be read ({exc})") from None
    return build(parse_gen(text, str(p)))

