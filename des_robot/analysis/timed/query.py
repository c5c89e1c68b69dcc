"""Queries on a timed network, and the answers every checker gives in one shape.

The query language is the part of UPPAAL's that the reaction-time questions need
(Behrmann, David and Larsen, "A Tutorial on Uppaal", 2004, section 2.2):

* ``E<> p``: some run reaches a state where ``p`` holds;
* ``A[] p``: ``p`` holds in every reachable state;
* ``sup{p}: x``: the supremum of clock ``x`` over the reachable states where ``p`` holds;
* ``p --> q within T``: every run that makes ``p`` true reaches ``q`` within ``T`` time
  units of it (and cannot stay in ``p`` and not ``q`` forever, nor get stuck there).

A state predicate ``p`` is a disjunction (``||``) of conjunctions (``&&``) of atoms: a
location ``A.loc`` (or ``!A.loc``), a variable comparison ``n < 3``, a clock comparison
``x > 5`` or ``x - y <= 2``, ``deadlock`` (no step and no delay leads out), ``true``.

Examples
--------
>>> from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
>>> a = TimedAutomaton("A", clocks=["x"], initial="l0",
...                    locations=[Location("l0", invariant="x <= 4"), Location("l1")],
...                    edges=[Edge("l0", "l1", guard="x >= 1")])
>>> net = Network([a])
>>> q = parse_query(net, "sup{A.l0}: x")
>>> q.kind, q.clock, q.text
('sup', 1, 'sup{A.l0}: x')
>>> term = parse_query(net, "E<> A.l1 && x > 3").predicate.terms[0]
>>> term.locations, term.clocks
(((0, 1, False),), (Constraint(i=0, j=1, bound=-3, strict=True),))
>>> try:
...     parse_query(net, "A[] A.l2")
... except ValueError as exc:
...     print(exc.problems)
["query 'A[] A.l2': automaton 'A': location 'l2' must be one of ['l0', 'l1']"]
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from fractions import Fraction
from typing import NamedTuple

from des_robot.analysis.timed.model import Constraint, Network, VarGuard, _clock_constraints
from des_robot.errors import DeclarationError

__all__ = ["Answer", "Conj", "Predicate", "Query", "Step", "parse_predicate", "parse_query"]

KINDS = ("reach", "invariant", "sup", "response")


class Conj(NamedTuple):
    """A conjunction of atoms (a state predicate's term).

    Locations as ``(automaton, location, negated)``, variable guards, clock constraints,
    and whether the state must be a deadlock.
    """

    locations: tuple[tuple[int, int, bool], ...]
    variables: tuple[VarGuard, ...]
    clocks: tuple[Constraint, ...]
    deadlock: bool


@dataclass(frozen=True)
class Predicate:
    """A disjunction of :class:`Conj` terms (no terms: false); ``text`` as written."""

    terms: tuple[Conj, ...]
    text: str

    def discrete(self, locs: tuple[int, ...], vals: tuple[int, ...], names: tuple[str, ...]
                 ) -> list[Conj]:
        """The terms whose location and variable atoms hold in ``(locs, vals)``."""
        env = dict(zip(names, vals, strict=True))
        return [t for t in self.terms
                if all((locs[a] == k) != neg for a, k, neg in t.locations)
                and all(g.holds(env[g.var]) for g in t.variables)]


@dataclass(frozen=True)
class Query:
    """A parsed query: ``kind`` one of reach, invariant, sup, response."""

    kind: str
    text: str
    predicate: Predicate
    clock: int = 0
    """``sup``: the clock whose supremum is asked (index in the network's clock space)."""
    target: Predicate | None = None
    """``response``: ``q`` of ``p --> q within T``."""
    within: int = 0
    """``response``: ``T``."""


class Step(NamedTuple):
    """One step of a concrete witness schedule.

    ``time`` is when the step is taken (after the delay since the previous step); ``edges``
    the edges taken together (``"automaton: label"``; empty for the first row, the initial
    state); the locations, variables and clocks right after.
    """

    time: Fraction
    edges: tuple[str, ...]
    locations: tuple[str, ...]
    variables: tuple[int, ...]
    clocks: tuple[Fraction, ...]


@dataclass
class Answer:
    """A checker's answer to one query.

    ``holds``: for reach, whether the state is reachable; for invariant and response,
    whether the property holds; for sup, whether some reachable state satisfies ``p``.
    ``value``: the supremum for sup (``None`` when ``holds`` and it is unbounded, or when
    nothing satisfies ``p``: ``holds`` false), with ``attained``
    saying whether it is a maximum (a closed bound) or only approached. ``witness``: a
    concrete schedule reaching what the answer rests on (the reached state, the violating
    state, the state of the supremum), ``symbolic`` the same path as location vectors with
    their zones (the zone checker's; the digital-clock checker gives integer clocks).
    """

    query: Query
    holds: bool
    value: Fraction | None = None
    attained: bool = False
    witness: list[Step] | None = None
    symbolic: list[tuple[tuple[str, ...], str]] | None = None
    states: int = 0
    """Symbolic (or digital) states explored."""
    notes: list[str] = field(default_factory=list)

    def __str__(self) -> str:
        q = self.query
        if q.kind == "sup":
            if self.value is None:
                return f"{q.text}: " + ("unbounded" if self.holds else "no state satisfies it")
            op = "max" if self.attained else "sup (not attained)"
            return f"{q.text}: {op} = {self.value}"
        return f"{q.text}: {'holds' if self.holds else 'does not hold'}"


_LOC = re.compile(r"^\s*(!?)\s*([A-Za-z_]\w*)\.([A-Za-z_]\w*)\s*$")
_CLOCK_ATOM = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*(?:-\s*([A-Za-z_][\w.]*)\s*)?"
                         r"(<=|<|>=|>|==|!=)\s*(-?\d+|[A-Za-z_]\w*)\s*$")


def _integer(net: Network, raw: str, problems: list[str], where: str) -> int | None:
    """``raw`` as a whole number or a constant of ``net``; ``None`` (a problem named) if neither."""
    if re.fullmatch(r"-?\d+", raw):
        return int(raw)
    if raw in net.constants:
        return int(net.constants[raw])
    problems.append(f"{where}: {raw!r} is not an integer or a constant")
    return None


def parse_predicate(net: Network, text: str, problems: list[str], where: str) -> Predicate:
    """Read a state predicate over ``net``; problems are appended, named by ``where``."""
    terms = []
    for disj in text.split("||"):
        locs: list[tuple[int, int, bool]] = []
        var: list[VarGuard] = []
        clocks: list[Constraint] = []
        dead = False
        false = False
        for part in disj.split("&&"):
            p = part.strip().strip("()").strip()
            if p in ("true", ""):
                if not p:
                    problems.append(f"{where}: an empty atom in {text!r}")
                continue
            if p == "false":
                false = True
                continue
            if p == "deadlock":
                dead = True
                continue
            m = _CLOCK_ATOM.match(p)
            if m is not None:
                left, minus, op, raw = m.groups()
                value = _integer(net, raw, problems, where)
                if value is None:
                    continue
                c = value
                if left in net.clock_names:
                    if op == "!=":
                        problems.append(f"{where}: a clock cannot be compared with '!='")
                        continue
                    j = 0
                    if minus is not None:
                        if minus not in net.clock_names:
                            problems.append(f"{where}: {minus!r} is not a clock")
                            continue
                        j = net.clock(minus)
                    clocks += _clock_constraints(net.clock(left), j, op, c)
                elif left in net.variables and minus is None:
                    var.append(VarGuard(left, op, c))
                else:
                    problems.append(f"{where}: {left!r} is neither a clock nor a variable "
                                    f"(clocks {list(net.clock_names)}, variables "
                                    f"{list(net.variables)})")
                continue
            m = _LOC.match(p)
            if m is None:
                problems.append(f"{where}: cannot read {p!r} (atoms: 'A.loc', '!A.loc', "
                                f"'x op c', 'n op c', 'deadlock')")
                continue
            neg, aname, lname = m.groups()
            try:
                k = [a.name for a in net.automata].index(aname)
                locs.append((k, net.automata[k].location(lname), bool(neg)))
            except ValueError as exc:
                msg = str(exc) if not str(exc).endswith("is not in list") else \
                    f"no automaton {aname!r} (known: {[a.name for a in net.automata]})"
                problems.append(f"{where}: {msg}")
        if not false:
            terms.append(Conj(tuple(locs), tuple(var), tuple(clocks), dead))
    return Predicate(tuple(terms), text.strip())


_SUP = re.compile(r"^\s*sup\s*\{(.*)\}\s*:\s*([A-Za-z_][\w.]*)\s*$")
_RESP = re.compile(r"^(.*)-->(.*?)(?:\bwithin\s+(-?\d+|[A-Za-z_]\w*))?\s*$")


def parse_query(net: Network, text: str) -> Query:
    """Read one query over ``net`` (the forms of the module docstring).

    Raises
    ------
    DeclarationError
        What cannot be read, naming the query (subject ``"query"``).
    """
    problems: list[str] = []
    where = f"query {text.strip()!r}"
    s = text.strip()
    query: Query | None = None
    if s.startswith("E<>"):
        query = Query("reach", s, parse_predicate(net, s[3:], problems, where))
    elif s.startswith("A[]"):
        query = Query("invariant", s, parse_predicate(net, s[3:], problems, where))
    elif (m := _SUP.match(s)) is not None:
        pred = parse_predicate(net, m.group(1), problems, where)
        clock = 0
        if m.group(2) in net.clock_names:
            clock = net.clock(m.group(2))
        else:
            problems.append(f"{where}: {m.group(2)!r} is not a clock (clocks "
                            f"{list(net.clock_names)})")
        query = Query("sup", s, pred, clock=clock)
    elif (m := _RESP.match(s)) is not None and "-->" in s:
        p = parse_predicate(net, m.group(1), problems, where)
        q = parse_predicate(net, m.group(2), problems, where)
        raw = m.group(3)
        if raw is None:
            problems.append(f"{where}: a response needs 'within T' (unbounded leads-to is "
                            f"not supported)")
            within = 0
        else:
            within = _integer(net, raw, problems, where) or 0
        if within < 0:
            problems.append(f"{where}: 'within' must be >= 0, got {within}")
        for term in q.terms:
            if term.clocks or term.deadlock:
                problems.append(f"{where}: the target of '-->' may hold only location and "
                                f"variable atoms")
                break
        query = Query("response", s, p, target=q, within=within)
    else:
        problems.append(f"{where}: a query starts with 'E<>', 'A[]' or 'sup{{...}}:', or is "
                        f"'p --> q within T'")
    if problems or query is None:
        raise DeclarationError(problems, subject="query")
    return query
