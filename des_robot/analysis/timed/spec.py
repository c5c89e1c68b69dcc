"""Timed specifications declared in a model file: a network, its queries, what each should give.

A model file declares a :class:`TimedSpec` at module level (alone, or in a list or tuple),
as it declares its checks; ``des-robot check``, ``des-robot verify`` and the pytest plugin
find it there. Each query carries what it should give:

* a plain string expects the query to hold (``E<>``: reachable; ``A[]`` and ``-->``: holds;
  ``sup``: the supremum is finite);
* ``(query, False)`` expects it not to hold (``E<> A.broken`` when ``broken`` must be
  unreachable is better written ``A[] !A.broken``, but both work);
* ``"sup{p}: x <= 40"``, or ``("sup{p}: x", 40)``, expects the supremum to be at most 40 (a
  supremum over no state at all is at most anything).

Each query becomes one :class:`~des_robot.core.check.Check`, run by the zone checker of
:mod:`des_robot.analysis.timed.zones`, imported only when a check runs; when it is not
installed, running raises :class:`CheckerUnavailable` (``check`` reports the check as not
run, pytest skips it) instead of passing.

Examples
--------
>>> from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
>>> lamp = TimedAutomaton("lamp", clocks=["x"], initial="off",
...                       locations=[Location("off"), Location("on", invariant="x <= 10")],
...                       edges=[Edge("off", "on", reset=["x"]), Edge("on", "off")])
>>> spec = TimedSpec("lamp", Network([lamp]),
...                  ["sup{lamp.on}: x <= 10", ("E<> lamp.on && x > 10", False)])
>>> [(e.text, e.expected) for e in spec.expectations]
[('sup{lamp.on}: x <= 10', 'sup <= 10'), ('E<> lamp.on && x > 10', 'does not hold')]
>>> [c.name for c in spec.checks()]
['sup{lamp.on}: x <= 10', 'E<> lamp.on && x > 10 (does not hold)']
>>> TimedSpec("bad", Network([lamp]), ["A[] lamp.dim", ("E<> lamp.on", "yes")])
Traceback (most recent call last):
...
des_robot.errors.DeclarationError: 2 invalid declaration in "timed spec 'bad'":
  - query 'A[] lamp.dim': automaton 'lamp': location 'dim' must be one of ['off', 'on']
  - query 'E<> lamp.on': the expectation must be True, False or a sup's integer limit, got 'yes'
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, NamedTuple

from des_robot.analysis.timed.model import Network
from des_robot.analysis.timed.query import Answer, Query, Step, parse_query
from des_robot.core.check import Check
from des_robot.errors import DeclarationError, DesRobotError

__all__ = ["CHECKER_MODULE", "CheckerUnavailable", "Expectation", "TimedSpec", "checker",
           "declared_networks", "expectation", "judge", "schedule_rows", "timed_specs"]

CHECKER_MODULE = "des_robot.analysis.timed.zones"
"""The module whose ``check(net, query) -> Answer`` answers the queries."""

_LIMIT = re.compile(r"^(\s*sup\s*\{.*\}\s*:\s*[A-Za-z_][\w.]*)\s*<=\s*(-?\d+)\s*$")


class CheckerUnavailable(DesRobotError):
    """The timed checker (:data:`CHECKER_MODULE`) is not installed, so a query cannot run."""


def checker() -> Callable[..., Answer]:
    """The zone checker's ``check`` function, imported now.

    Raises
    ------
    CheckerUnavailable
        If :data:`CHECKER_MODULE` does not exist (an error inside it propagates as it is).
    """
    try:
        zones = importlib.import_module(CHECKER_MODULE)
    except ModuleNotFoundError as exc:
        if exc.name != CHECKER_MODULE:
            raise
        raise CheckerUnavailable(f"timed checker not available ({CHECKER_MODULE} is not "
                                 f"installed)") from None
    func: Callable[..., Answer] = zones.check
    return func


class Expectation(NamedTuple):
    """One query of a spec and what it should give.

    ``holds``: whether the query should hold (for sup: whether the supremum should be
    finite); ``limit``: for sup, the most the supremum may be (``None``: no limit).
    """

    query: Query
    holds: bool
    limit: int | None
    text: str
    """The query as declared (with its ``<= limit`` for sup)."""

    @property
    def expected(self) -> str:
        """What the query should give, in words."""
        if self.limit is not None:
            return f"sup <= {self.limit}"
        if self.query.kind == "sup":
            return "finite" if self.holds else "unbounded"
        return "holds" if self.holds else "does not hold"


def expectation(net: Network, item: str | tuple[str, Any], problems: list[str]
                ) -> Expectation | None:
    """Read one declared query (a string, or ``(string, expect)``); problems are appended."""
    expect: Any = True
    text: Any = item
    if isinstance(item, tuple):
        if len(item) != 2:
            problems.append(f"{item!r}: a query is a string or (string, expectation)")
            return None
        text, expect = item
    if not isinstance(text, str):
        problems.append(f"{text!r}: a query must be a string")
        return None
    limit: int | None = None
    m = _LIMIT.match(text)
    core = m.group(1).strip() if m else text.strip()
    if m is not None:
        limit = int(m.group(2))
    try:
        query = parse_query(net, core)
    except DeclarationError as exc:
        problems += exc.problems
        return None
    where = f"query {core!r}"
    if isinstance(expect, bool):
        holds = expect
    elif isinstance(expect, int) and query.kind == "sup" and limit is None:
        holds, limit = True, expect
    else:
        problems.append(f"{where}: the expectation must be True, False or a sup's integer "
                        f"limit, got {expect!r}")
        return None
    if limit is not None and not holds:
        problems.append(f"{where}: a sup with a limit cannot also be expected unbounded")
        return None
    shown = text.strip() if m else (f"{core} <= {limit}" if limit is not None else core)
    return Expectation(query, holds, limit, shown)


def judge(e: Expectation, answer: Answer) -> tuple[bool, str]:
    """Whether ``answer`` meets ``e``, and the answer in a few words."""
    said = str(answer).removeprefix(f"{answer.query.text}: ")
    if e.limit is not None:
        # no state satisfying p (value None, not holds): a supremum below any limit
        ok = not answer.holds if answer.value is None else answer.value <= e.limit
        return ok, said
    if answer.query.kind == "sup":
        # expected to hold: finite (a value, or no state satisfying p); holds with no value
        # is unbounded
        finite = answer.value is not None or not answer.holds
        return finite == e.holds, said
    return answer.holds == e.holds, said


@dataclass(frozen=True)
class TimedSpec:
    """A timed network of a model file and the queries it should satisfy.

    Parameters
    ----------
    name : str
        Names the spec in reports and on ``des-robot verify --network``.
    network : Network
        The network the queries are about.
    queries : sequence of str or (str, expectation)
        See the module docstring for the forms.

    Raises
    ------
    DeclarationError
        Every query that cannot be read or whose expectation is wrong (subject
        ``"timed spec 'name'"``).
    """

    name: str
    network: Network
    queries: Sequence[str | tuple[str, Any]] = ()
    expectations: tuple[Expectation, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        problems: list[str] = []
        if not isinstance(self.network, Network):
            raise DeclarationError([f"network must be a Network, got "
                                    f"{type(self.network).__name__}"],
                                   subject=f"timed spec {self.name!r}")
        if isinstance(self.queries, str):
            problems.append("queries must be a list of queries, not one string")
            found: list[Expectation | None] = []
        else:
            found = [expectation(self.network, q, problems) for q in self.queries]
        if problems:
            raise DeclarationError(problems, subject=f"timed spec {self.name!r}")
        object.__setattr__(self, "expectations", tuple(e for e in found if e is not None))

    def checks(self) -> list[Check]:
        """One check per query; running one needs the timed checker (:func:`checker`)."""
        return [self._check(e) for e in self.expectations]

    def _check(self, e: Expectation) -> Check:
        def run() -> tuple[str, Any] | None:
            answer = checker()(self.network, e.query)
            ok, said = judge(e, answer)
            return None if ok else (f"expected {e.expected}, got {said}", answer)

        plain = (e.holds and e.query.kind != "sup") or e.limit is not None
        name = e.text if plain else f"{e.text} ({e.expected})"
        return Check(name, self, run)


def timed_specs(namespace: Mapping[str, Any]) -> list[TimedSpec]:
    """The :class:`TimedSpec` objects among a module's globals (alone, or in lists/tuples)."""
    out: list[TimedSpec] = []
    for v in namespace.values():
        items: Iterable[Any] = v if isinstance(v, (list, tuple)) else [v]
        out += [s for s in items if isinstance(s, TimedSpec) and s not in out]
    return out


def declared_networks(namespace: Mapping[str, Any]
                      ) -> dict[str, tuple[Network, TimedSpec | None]]:
    """Every timed network a module declares, by name: its specs', then bare ``Network`` globals.

    A spec is named by its ``name``; a bare network by its variable (unless a spec holds it).
    """
    out: dict[str, tuple[Network, TimedSpec | None]] = {}
    specs = timed_specs(namespace)
    for s in specs:
        out.setdefault(s.name, (s.network, s))
    owned = {id(s.network) for s in specs}
    for k, v in namespace.items():
        if isinstance(v, Network) and id(v) not in owned and not k.startswith("_"):
            out.setdefault(k, (v, None))
            owned.add(id(v))
    return out


def _number(x: Fraction) -> str:
    return str(x.numerator) if x.denominator == 1 else f"{float(x):.6g} ({x})"


def schedule_rows(net: Network, steps: Sequence[Step]) -> list[tuple[str, str, str, str, str]]:
    """A witness schedule as rows of ``(time, edges, locations, variables, clocks)`` text.

    Examples
    --------
    >>> from des_robot.analysis.timed.model import Location, Network, TimedAutomaton
    >>> net = Network([TimedAutomaton("A", [Location("l")], "l", clocks=["x"])])
    >>> schedule_rows(net, [Step(Fraction(5, 2), ("A: l->l",), ("l",), (), (Fraction(0),))])
    [('2.5 (5/2)', 'A: l->l', 'A.l', '', 'x=0')]
    """
    rows = []
    for s in steps:
        locs = " ".join(f"{a.name}.{loc}" for a, loc in zip(net.automata, s.locations,
                                                              strict=True))
        var = " ".join(f"{n}={v}" for n, v in zip(net.var_names, s.variables, strict=True))
        clk = " ".join(f"{n}={_number(v)}" for n, v in zip(net.clock_names, s.clocks,
                                                            strict=True))
        rows.append((_number(s.time), ", ".join(s.edges) or "(start)", locs, var, clk))
    return rows
