"""Hypothesis strategies for small random closed timed networks and queries over them.

Shared by the digital-clock checker's tests and the zone/digital cross-check. Every network
is built through the public declaration classes (so it passes Network validation): 1-3
automata of 2-4 locations, 1-2 shared clocks, constants 0-4, invariants ``x <= c``, guards
mixing lower and upper bounds and equalities (never strict, never diagonal: the digital
checker is exact only on closed networks), resets, optional binary and broadcast channels,
an optional bounded variable whose updates stay in range by their guards, and optional
urgent and committed locations. Edges are labelled ``e<k>`` so a witness names one edge.
"""

from __future__ import annotations

from dataclasses import dataclass

from hypothesis import strategies as st

from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton

__all__ = ["Case", "cases", "discrete_atoms", "negate", "networks"]

CLOCKS = ("x", "y")
OPS = ("<=", ">=", "==")
_NEG = {"<=": ">", ">=": "<", "==": "!=", "<": ">=", ">": "<=", "!=": "=="}


@dataclass(frozen=True)
class Case:
    """A generated network with a query over it (``text``) and the facts queries draw on."""

    net: Network
    text: str
    kind: str


def _clock_atom(draw: st.DrawFn, clocks: tuple[str, ...]) -> str:
    return (f"{draw(st.sampled_from(clocks))} {draw(st.sampled_from(OPS))} "
            f"{draw(st.integers(0, 4))}")


@st.composite
def _automaton(draw: st.DrawFn, name: str, clocks: tuple[str, ...],
               channels: dict[str, str], var: tuple[int, int] | None) -> TimedAutomaton:
    n_locs = draw(st.integers(2, 4))
    locations = []
    for k in range(n_locs):
        inv = (f"{draw(st.sampled_from(clocks))} <= {draw(st.integers(0, 4))}"
               if draw(st.integers(0, 2)) == 0 else "")
        # rare, and never initial: a network stuck at time 0 tells little
        kind = draw(st.sampled_from(("",) * 8 + ("urgent", "committed"))) if k else ""
        locations.append(Location(f"l{k}", invariant=inv, urgent=kind == "urgent",
                                  committed=kind == "committed"))
    edges = []
    for k in range(draw(st.integers(2, 6))):
        # the first edge leaves the initial location, so most runs get somewhere
        source = draw(st.integers(0, n_locs - 1)) if k else 0
        target = draw(st.integers(0, n_locs - 1))
        sync = None
        if channels and draw(st.booleans()):
            ch = draw(st.sampled_from(sorted(channels)))
            sync = ch + draw(st.sampled_from("!?"))
        atoms = []
        # a broadcast receiver may not have a clock guard (UPPAAL's rule)
        if not (sync is not None and sync.endswith("?") and channels[sync[:-1]] == "broadcast"):
            atoms += [_clock_atom(draw, clocks) for _ in range(draw(st.integers(0, 2)))]
        update = ""
        if var is not None and draw(st.booleans()):
            lo, hi = var
            # two synchronised edges' increments would add up past a guard's check, so
            # only internal edges count
            how = draw(st.sampled_from(("inc", "dec", "set", "test") if sync is None
                                       else ("set", "test")))
            if how == "inc":
                atoms.append(f"n < {hi}")
                update = "n += 1"
            elif how == "dec":
                atoms.append(f"n > {lo}")
                update = "n -= 1"
            elif how == "set":
                update = f"n = {draw(st.integers(lo, hi))}"
            else:
                atoms.append(f"n {draw(st.sampled_from(OPS))} {draw(st.integers(lo, hi))}")
        reset = draw(st.lists(st.sampled_from(clocks), unique=True, max_size=len(clocks)))
        edges.append(Edge(f"l{source}", f"l{target}", guard=" && ".join(atoms), sync=sync,
                          reset=reset, update=update, label=f"e{k}"))
    return TimedAutomaton(name, locations=locations, initial="l0", edges=edges)


@st.composite
def networks(draw: st.DrawFn) -> Network:
    """A small closed network (see the module docstring)."""
    clocks = CLOCKS[:draw(st.integers(1, 2))]
    channels: dict[str, str] = {}
    if draw(st.booleans()):
        channels["a"] = "binary"
    if draw(st.booleans()):
        channels["b"] = "broadcast"
    var = None
    variables = {}
    if draw(st.booleans()):
        hi = draw(st.integers(1, 3))
        var = (0, hi)
        variables["n"] = (0, hi, draw(st.integers(0, hi)))
    automata = [draw(_automaton(name, clocks, channels, var))
                for name in ("A", "B", "C")[:draw(st.integers(1, 3))]]
    return Network(automata, clocks=clocks, channels=channels, variables=variables)


def discrete_atoms(draw: st.DrawFn, net: Network) -> list[str]:
    """One or two location or variable atoms over ``net`` (a conjunction's parts)."""
    atoms = []
    for _ in range(draw(st.integers(1, 2))):
        if net.var_names and draw(st.integers(0, 3)) == 0:
            lo, hi, _ = net.variables["n"]
            atoms.append(f"n {draw(st.sampled_from(OPS))} {draw(st.integers(lo, hi))}")
            continue
        a = draw(st.sampled_from(net.automata))
        loc = draw(st.sampled_from(a.locations))
        atoms.append(f"{'!' if draw(st.integers(0, 3)) == 0 else ''}{a.name}.{loc.name}")
    return atoms


def negate(atoms: list[str]) -> str:
    """The negation of the conjunction of ``atoms`` (location or variable atoms), as a
    disjunction."""
    out = []
    for atom in atoms:
        if "." in atom:
            out.append(atom[1:] if atom.startswith("!") else "!" + atom)
        else:
            var, op, value = atom.split()
            out.append(f"{var} {_NEG[op]} {value}")
    return " || ".join(out)


@st.composite
def predicates(draw: st.DrawFn, net: Network, *, clocks: bool = True) -> str:
    """A state predicate: a conjunction, sometimes with clock atoms, sometimes two terms."""
    terms = []
    for _ in range(draw(st.integers(1, 2))):
        atoms = discrete_atoms(draw, net)
        if clocks and draw(st.booleans()):
            atoms.append(_clock_atom(draw, net.clock_names))
        if clocks and draw(st.integers(0, 5)) == 0:
            atoms.append("deadlock")
        terms.append(" && ".join(atoms))
    return " || ".join(terms)


@st.composite
def cases(draw: st.DrawFn, kinds: tuple[str, ...] = ("reach", "invariant", "sup", "response")
          ) -> Case:
    """A network and one query over it: ``E<>``, ``A[]``, ``sup`` or a bounded response
    (one of ``kinds``)."""
    net = draw(networks())
    kind = draw(st.sampled_from(kinds))
    # a response's p holds location and variable atoms only (the zone checker refuses more)
    p = draw(predicates(net, clocks=kind != "response"))
    if kind == "reach":
        text = f"E<> {p}"
    elif kind == "invariant":
        text = f"A[] {p}"
    elif kind == "sup":
        text = f"sup{{{p}}}: {draw(st.sampled_from(net.clock_names))}"
    else:
        q = draw(predicates(net, clocks=False))
        text = f"{p} --> {q} within {draw(st.integers(0, 5))}"
    return Case(net, text, kind)
