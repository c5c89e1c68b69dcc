"""Networks of timed automata, declared in Python and validated at declaration.

The formalism is UPPAAL's (Behrmann, David and Larsen, "A Tutorial on Uppaal", 2004): each
automaton has locations with *invariants* (upper bounds on clocks), edges with *guards* (on
clocks and bounded integer variables), *resets* of clocks, *updates* of variables and an
optional synchronisation on a *channel* (``c!`` sends, ``c?`` receives; a binary channel
joins one sender and one receiver, a broadcast channel a sender and every receiver that can
take part). Time does not pass in an *urgent* location, nor while any automaton is in a
*committed* one (and then the next step must leave a committed location).

Clock constraints are written as in UPPAAL, joined by ``&&``: ``"x <= 5"``, ``"x > 2 && y
== 0"``, ``"x - y < 3"``; bounds are integers or declared integer constants. Variable guards
use the same operators (``"n < 3"``, ``"busy == 0"``) and updates ``"n = n + 1"``, ``"n +=
1"``, ``"busy = 0"``; a clock on the left of ``= 0`` in an update is a reset. The model is
in integer time units (the pipeline of :mod:`.pipeline` uses milliseconds).

Everything wrong with a declaration is collected and raised together as one
:class:`~des_robot.errors.DeclarationError` naming the automaton, location or edge.

Examples
--------
>>> lamp = TimedAutomaton(
...     "lamp", clocks=["x"], initial="off",
...     locations=[Location("off"), Location("on", invariant="x <= 10")],
...     edges=[Edge("off", "on", sync="press?", reset=["x"]),
...            Edge("on", "off", guard="x >= 2", sync="press?"),
...            Edge("on", "off", guard="x == 10")])
>>> user = TimedAutomaton("user", locations=[Location("idle")], initial="idle",
...                       edges=[Edge("idle", "idle", sync="press!")])
>>> net = Network([lamp, user], channels={"press": "binary"})
>>> net.clock_names, [a.name for a in net.automata]
(('x',), ['lamp', 'user'])
>>> net.automata[0].edges[1].guard
(Constraint(i=0, j=1, bound=-2, strict=False),)
>>> Network([TimedAutomaton("bad", locations=[Location("a")], initial="b",
...                         edges=[Edge("a", "c", guard="z < 1")])])
Traceback (most recent call last):
...
des_robot.errors.DeclarationError: 3 invalid declaration in 'network':
  - automaton 'bad': initial location 'b' is not one of its locations ['a']
  - automaton 'bad': edge a -> c: target 'c' is not one of its locations ['a']
  - automaton 'bad': edge a -> c: guard 'z < 1': 'z' is neither a clock nor a variable
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

from des_robot.errors import DeclarationError, one_of

__all__ = [
    "CHANNEL_KINDS",
    "CompiledAutomaton",
    "CompiledEdge",
    "CompiledLocation",
    "Constraint",
    "Edge",
    "Location",
    "Network",
    "TimedAutomaton",
    "Update",
    "VarGuard",
]

CHANNEL_KINDS = ("binary", "broadcast")
_OPS = ("<=", "<", ">=", ">", "==", "!=")
_ATOM = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*(?:-\s*([A-Za-z_][\w.]*)\s*)?"
                   r"(<=|<|>=|>|==|!=)\s*(-?\d+|[A-Za-z_]\w*)\s*$")
_UPDATE = re.compile(r"^\s*([A-Za-z_]\w*)\s*(:=|=|\+=|-=)\s*(.+?)\s*$")
_EXPR = re.compile(r"^\s*(?:([A-Za-z_]\w*)\s*([+-])\s*)?(-?\d+|[A-Za-z_]\w*)\s*$")


class Constraint(NamedTuple):
    """``x_i - x_j < bound`` (``strict``) or ``<= bound``; clock 0 is the constant zero.

    The difference-bound form every checker works on: ``x <= 5`` is ``(x, 0, 5, False)``,
    ``x > 2`` is ``(0, x, -2, True)``.
    """

    i: int
    j: int
    bound: int
    strict: bool


class VarGuard(NamedTuple):
    """``variable op value`` on a bounded integer variable (op one of ``< <= > >= == !=``)."""

    var: str
    op: str
    value: int

    def holds(self, v: int) -> bool:
        """Whether the guard holds when the variable has value ``v``."""
        op, c = self.op, self.value
        return (v < c if op == "<" else v <= c if op == "<=" else v > c if op == ">"
                else v >= c if op == ">=" else v == c if op == "==" else v != c)


class Update(NamedTuple):
    """``var = (source + offset)``: ``source`` another variable (or ``var``) or ``None``."""

    var: str
    source: str | None
    offset: int


@dataclass(frozen=True)
class Location:
    """A location: its name, its invariant (upper bounds on clocks) and whether time stops.

    ``urgent``: no delay in it; ``committed``: no delay, and the next step leaves a committed
    location.
    """

    name: str
    invariant: str | Sequence[tuple[str, str, int]] = ""
    urgent: bool = False
    committed: bool = False


@dataclass(frozen=True)
class Edge:
    """An edge ``source -> target``: guard, channel (``"c!"``/``"c?"``), resets, updates.

    ``guard`` is a constraint string (clocks and variables mixed, joined by ``&&``) or a
    sequence of ``(name, op, value)`` atoms; ``reset`` names the clocks set to 0; ``update``
    is a comma-separated string of variable updates (``"n = n + 1, busy = 0"``; a clock set
    to 0 there is a reset). ``label`` names the edge in witnesses (default
    ``"source->target"``).
    """

    source: str
    target: str
    guard: str | Sequence[tuple[str, str, int]] = ""
    sync: str | None = None
    reset: Sequence[str] = ()
    update: str = ""
    label: str = ""


@dataclass(frozen=True)
class TimedAutomaton:
    """One automaton of a network: locations, the initial one, edges and its own clocks.

    Clocks named here are local to the automaton; the network's ``clocks`` are shared. Both
    live in one clock space of the network (a local clock ``x`` of ``A`` is ``A.x`` there
    when another automaton also has an ``x``; otherwise ``x``).
    """

    name: str
    locations: Sequence[Location]
    initial: str
    edges: Sequence[Edge] = ()
    clocks: Sequence[str] = ()


class CompiledLocation(NamedTuple):
    """A location as the checkers read it: invariant as upper-bound constraints."""

    name: str
    invariant: tuple[Constraint, ...]
    urgent: bool
    committed: bool


class CompiledEdge(NamedTuple):
    """An edge as the checkers read it (locations by index, clocks by index)."""

    source: int
    target: int
    guard: tuple[Constraint, ...]
    var_guard: tuple[VarGuard, ...]
    channel: str | None
    send: bool
    resets: tuple[int, ...]
    updates: tuple[Update, ...]
    label: str


class CompiledAutomaton(NamedTuple):
    """An automaton as the checkers read it."""

    name: str
    locations: tuple[CompiledLocation, ...]
    initial: int
    edges: tuple[CompiledEdge, ...]
    out: tuple[tuple[int, ...], ...]
    """Per location, the indices of the edges that leave it."""

    def location(self, name: str) -> int:
        """The index of the location called ``name`` (ValueError naming the known ones)."""
        for k, loc in enumerate(self.locations):
            if loc.name == name:
                return k
        raise ValueError(one_of(f"automaton {self.name!r}: location", name,
                                [loc.name for loc in self.locations]))


@dataclass
class _Scope:
    clocks: dict[str, int]
    variables: Mapping[str, tuple[int, int, int]]
    constants: Mapping[str, int]
    problems: list[str] = field(default_factory=list)

    def value(self, text: str, where: str) -> int | None:
        if re.fullmatch(r"-?\d+", text):
            return int(text)
        if text in self.constants:
            return int(self.constants[text])
        self.problems.append(f"{where}: {text!r} is not an integer or a declared constant")
        return None


def _atoms(spec: str | Sequence[tuple[str, str, int]], where: str, what: str,
           scope: _Scope) -> list[tuple[str, str | None, str, int]]:
    """``(left, minus, op, value)`` per atom of a constraint string or atom sequence."""
    out: list[tuple[str, str | None, str, int]] = []
    if isinstance(spec, str):
        if not spec.strip():
            return out
        for part in spec.split("&&"):
            m = _ATOM.match(part)
            if m is None:
                scope.problems.append(f"{where}: {what} {spec!r}: cannot read {part.strip()!r}"
                                      f" (atoms are 'x op c' or 'x - y op c', op one of "
                                      f"{list(_OPS)}, joined by '&&')")
                continue
            value = scope.value(m.group(4), f"{where}: {what} {spec!r}")
            if value is not None:
                out.append((m.group(1), m.group(2), m.group(3), value))
        return out
    for atom in spec:
        try:
            name, op, value = atom
        except (TypeError, ValueError):
            scope.problems.append(f"{where}: {what} atom {atom!r} is not (name, op, value)")
            continue
        if op not in _OPS or not isinstance(value, int) or isinstance(value, bool):
            scope.problems.append(f"{where}: {what} atom {atom!r}: "
                                  + (one_of("op", op, _OPS) if op not in _OPS
                                     else f"value {value!r} is not an integer"))
            continue
        out.append((str(name), None, op, value))
    return out


def _clock_constraints(left: int, right: int, op: str, c: int) -> list[Constraint]:
    """``x_left - x_right op c`` as difference bounds."""
    if op == "<=":
        return [Constraint(left, right, c, False)]
    if op == "<":
        return [Constraint(left, right, c, True)]
    if op == ">=":
        return [Constraint(right, left, -c, False)]
    if op == ">":
        return [Constraint(right, left, -c, True)]
    return [Constraint(left, right, c, False), Constraint(right, left, -c, False)]


def _guard(spec: str | Sequence[tuple[str, str, int]], where: str, what: str, scope: _Scope,
           ) -> tuple[list[Constraint], list[VarGuard]]:
    clocks: list[Constraint] = []
    variables: list[VarGuard] = []
    for left, minus, op, c in _atoms(spec, where, what, scope):
        text = f"{where}: {what} {spec!r}"
        if left in scope.clocks:
            j = 0
            if minus is not None:
                if minus not in scope.clocks:
                    scope.problems.append(f"{text}: {minus!r} is not a clock")
                    continue
                j = scope.clocks[minus]
            if op == "!=":
                scope.problems.append(f"{text}: a clock cannot be compared with '!=' (the "
                                      f"zone would not be convex)")
                continue
            clocks += _clock_constraints(scope.clocks[left], j, op, c)
        elif left in scope.variables:
            if minus is not None:
                scope.problems.append(f"{text}: a difference of variables is not supported")
                continue
            variables.append(VarGuard(left, op, c))
        else:
            scope.problems.append(f"{text}: {left!r} is neither a clock nor a variable")
    return clocks, variables


def _updates(spec: str, where: str, scope: _Scope) -> tuple[list[int], list[Update]]:
    resets: list[int] = []
    updates: list[Update] = []
    if not spec.strip():
        return resets, updates
    for part in spec.split(","):
        m = _UPDATE.match(part)
        text = f"{where}: update {spec!r}"
        if m is None:
            scope.problems.append(f"{text}: cannot read {part.strip()!r} (updates are "
                                  f"'v = expr', 'v += c' or 'v -= c')")
            continue
        name, op, expr = m.groups()
        if name in scope.clocks:
            if op in ("=", ":=") and expr == "0":
                resets.append(scope.clocks[name])
            else:
                scope.problems.append(f"{text}: clock {name!r} can only be reset to 0")
            continue
        if name not in scope.variables:
            scope.problems.append(f"{text}: {name!r} is not a declared variable")
            continue
        if op in ("+=", "-="):
            c = scope.value(expr, text)
            if c is not None:
                updates.append(Update(name, name, c if op == "+=" else -c))
            continue
        e = _EXPR.match(expr)
        if e is None:
            scope.problems.append(f"{text}: cannot read {expr!r} (an integer, a variable, or "
                                  f"'variable + c' / 'variable - c')")
            continue
        src, sign, term = e.groups()
        if src is None and term in scope.variables:
            updates.append(Update(name, term, 0))
            continue
        c = scope.value(term, text)
        if c is None:
            continue
        if src is not None and src not in scope.variables:
            scope.problems.append(f"{text}: {src!r} is not a declared variable")
            continue
        updates.append(Update(name, src, -c if sign == "-" else c))
    return resets, updates


class Network:
    """A network of timed automata: automata, shared clocks, channels, integer variables.

    Parameters
    ----------
    automata : sequence of TimedAutomaton
        The processes, run in parallel (names unique).
    clocks : iterable of str
        Shared clocks (besides each automaton's own).
    channels : mapping of str to str
        Each channel's kind, ``"binary"`` or ``"broadcast"``.
    variables : mapping of str to (low, high, initial)
        Bounded integer variables; a step that would take one outside its range is an error
        the checkers report (with the state).
    constants : mapping of str to int
        Named integer constants usable as bounds and values.

    Raises
    ------
    DeclarationError
        Every problem of the declaration, named (subject ``"network"``).
    """

    def __init__(self, automata: Sequence[TimedAutomaton], *, clocks: Iterable[str] = (),
                 channels: Mapping[str, str] | None = None,
                 variables: Mapping[str, tuple[int, int, int]] | None = None,
                 constants: Mapping[str, int] | None = None) -> None:
        self.declared = tuple(automata)
        self.channels = dict(channels or {})
        self.variables: dict[str, tuple[int, int, int]] = {
            k: tuple(v) for k, v in (variables or {}).items()}  # type: ignore[misc]
        self.constants = dict(constants or {})
        problems: list[str] = []
        shared = list(clocks)
        self.automata, self.clock_names = self._compile(shared, problems)
        if problems:
            raise DeclarationError(problems, subject="network")
        self.var_names = tuple(self.variables)

    @property
    def n_clocks(self) -> int:
        """Clocks of the network, the reference clock 0 not counted."""
        return len(self.clock_names)

    def initial_vars(self) -> tuple[int, ...]:
        """The variables' initial values, in :attr:`var_names` order."""
        return tuple(self.variables[v][2] for v in self.var_names)

    def _compile(self, shared: list[str], problems: list[str]
                 ) -> tuple[tuple[CompiledAutomaton, ...], tuple[str, ...]]:
        names = [a.name for a in self.declared]
        if not self.declared:
            problems.append("a network needs at least one automaton")
        for n in sorted({n for n in names if names.count(n) > 1}):
            problems.append(f"two automata are named {n!r}")
        for ch, kind in self.channels.items():
            if kind not in CHANNEL_KINDS:
                problems.append(one_of(f"channel {ch!r}: kind", kind, CHANNEL_KINDS))
        for v, spec in self.variables.items():
            if len(spec) != 3 or not all(isinstance(x, int) for x in spec):
                problems.append(f"variable {v!r}: (low, high, initial) integers expected, got "
                                f"{spec!r}")
            elif not spec[0] <= spec[2] <= spec[1]:
                problems.append(f"variable {v!r}: initial {spec[2]} is outside "
                                f"[{spec[0]}, {spec[1]}]")
        for k, value in self.constants.items():
            if not isinstance(value, int) or isinstance(value, bool):
                problems.append(f"constant {k!r}: {value!r} is not an integer")
        for n in sorted(set(shared) & (set(self.variables) | set(self.constants))):
            problems.append(f"{n!r} is declared as a clock and as a variable or constant")
        # one clock space: shared clocks first, then each automaton's own (qualified when
        # the plain name is taken)
        space: list[str] = []
        for c in shared:
            if c in space:
                problems.append(f"clock {c!r} is declared twice")
            else:
                space.append(c)
        owners: dict[str, int] = {}
        for a in self.declared:
            for c in a.clocks:
                owners[c] = owners.get(c, 0) + 1
        local: list[dict[str, int]] = []
        for a in self.declared:
            mine: dict[str, int] = {c: k + 1 for k, c in enumerate(space)}
            for c in a.clocks:
                if c in shared:
                    problems.append(f"automaton {a.name!r}: clock {c!r} is also a shared clock")
                    continue
                full = c if owners[c] == 1 else f"{a.name}.{c}"
                space.append(full)
                mine[c] = len(space)
            local.append(mine)
        compiled = []
        for a, clocks in zip(self.declared, local, strict=True):
            scope = _Scope(clocks, self.variables, self.constants, problems)
            compiled.append(self._automaton(a, scope))
        return tuple(compiled), tuple(space)

    def _automaton(self, a: TimedAutomaton, scope: _Scope) -> CompiledAutomaton:
        problems = scope.problems
        who = f"automaton {a.name!r}"
        locs = [loc.name for loc in a.locations]
        if not locs:
            problems.append(f"{who}: no locations")
        for n in sorted({n for n in locs if locs.count(n) > 1}):
            problems.append(f"{who}: two locations are named {n!r}")
        if a.initial not in locs:
            problems.append(f"{who}: initial location {a.initial!r} is not one of its "
                            f"locations {locs}")
        compiled_locs = []
        for loc in a.locations:
            where = f"{who}: location {loc.name!r}"
            if loc.urgent and loc.committed:
                problems.append(f"{where}: is both urgent and committed (say one)")
            inv, var = _guard(loc.invariant, where, "invariant", scope)
            if var:
                problems.append(f"{where}: invariant {loc.invariant!r}: variables cannot be "
                                f"in an invariant")
            for c in inv:
                if c.j != 0 or c.i == 0:
                    problems.append(f"{where}: invariant {loc.invariant!r}: only upper bounds "
                                    f"on single clocks ('x <= c', 'x < c') may be invariants")
                    break
            compiled_locs.append(CompiledLocation(loc.name, tuple(inv), loc.urgent,
                                                  loc.committed))
        index = {n: k for k, n in enumerate(locs)}
        edges = []
        for e in a.edges:
            where = f"{who}: edge {e.source} -> {e.target}"
            for end, name in (("source", e.source), ("target", e.target)):
                if name not in index:
                    problems.append(f"{where}: {end} {name!r} is not one of its locations "
                                    f"{locs}")
            guard, var = _guard(e.guard, where, "guard", scope)
            channel, send = None, False
            if e.sync is not None:
                m = re.fullmatch(r"\s*([A-Za-z_]\w*)\s*([!?])\s*", e.sync)
                if m is None:
                    problems.append(f"{where}: sync {e.sync!r} must be 'channel!' or "
                                    f"'channel?'")
                else:
                    channel, send = m.group(1), m.group(2) == "!"
                    if channel not in self.channels:
                        problems.append(f"{where}: channel {channel!r} is not declared "
                                        f"(known: {sorted(self.channels)})")
                    elif (self.channels[channel] == "broadcast" and not send and guard):
                        problems.append(f"{where}: a broadcast receiver may not have a clock "
                                        f"guard (as in UPPAAL)")
            resets: list[int] = []
            for name in e.reset:
                if name in scope.clocks:
                    resets.append(scope.clocks[name])
                else:
                    problems.append(f"{where}: reset {name!r} is not a clock")
            more, updates = _updates(e.update, where, scope)
            resets += more
            edges.append(CompiledEdge(index.get(e.source, -1), index.get(e.target, -1),
                                      tuple(guard), tuple(var), channel, send,
                                      tuple(sorted(set(resets))), tuple(updates),
                                      e.label or f"{e.source}->{e.target}"))
        out = tuple(tuple(k for k, e in enumerate(edges) if e.source == s)
                    for s in range(len(locs)))
        return CompiledAutomaton(a.name, tuple(compiled_locs), index.get(a.initial, 0),
                                 tuple(edges), out)

    def automaton(self, name: str) -> CompiledAutomaton:
        """The compiled automaton called ``name`` (ValueError naming the known ones)."""
        for a in self.automata:
            if a.name == name:
                return a
        raise ValueError(one_of("automaton", name, [a.name for a in self.automata]))

    def clock(self, name: str) -> int:
        """The index (1..n) of the clock called ``name`` in the network's clock space."""
        if name in self.clock_names:
            return self.clock_names.index(name) + 1
        raise ValueError(one_of("clock", name, self.clock_names))

    def diagonal_free(self) -> bool:
        """Whether no guard or invariant compares two clocks (``x - y ~ c``).

        Where one does, ``Extra+_LU`` is not exact and the checker keeps ``Extra_M``.
        """
        return not any(atom.i and atom.j for atom in self._clock_atoms())

    def _clock_atoms(self) -> list[Constraint]:
        """Every invariant and guard atom of every automaton."""
        return [atom for a in self.automata
                for atoms in [*(loc.invariant for loc in a.locations),
                              *(e.guard for e in a.edges)]
                for atom in atoms]

    def max_constants(self) -> tuple[int, ...]:
        """Per clock (index 0 the reference, 0), the largest constant it is compared with.

        For maximal-bound extrapolation: every guard and invariant atom ``x_i - x_j ~ c``
        counts ``|c|`` for ``x_i`` and ``x_j`` (diagonal atoms count for both clocks).
        """
        m = [0] * (self.n_clocks + 1)
        for atom in self._clock_atoms():
            for k in (atom.i, atom.j):
                if k:
                    m[k] = max(m[k], abs(atom.bound))
        return tuple(m)
