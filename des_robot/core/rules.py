"""Structural validation rules for automata: one function and one message template per rule."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import networkx as nx

from des_robot.errors import InvalidModel

if TYPE_CHECKING:
    from des_robot.core.automaton import Automaton

__all__ = ["RULES", "problems", "validate"]


def nondeterminism(aut: Automaton) -> str | None:
    """Same state, same event, two or more targets."""
    bad = [f"{src} --{ev}--> {list(aut.targets(src, ev))}"
           for (src, ev) in {(s, e) for s, e, _ in aut.transitions()}
           if len(aut.targets(src, ev)) > 1]
    return f"Nondeterministic transitions: {sorted(bad)!r}" if bad else None


def unreachable(aut: Automaton) -> str | None:
    """States no path from the initial state reaches."""
    seen = nx.descendants(aut.graph, aut.initial) | {aut.initial}
    bad = [s for s in aut.states if s not in seen]
    return f"States unreachable from {aut.initial!r}: {bad!r}" if bad else None


def trap(aut: Automaton) -> str | None:
    """States with no transition to another state, unless declared terminal."""
    g = aut.graph
    bad = [s for s in aut.states
           if not aut.states[s].terminal and all(v == s for v in g.successors(s))]
    return f"States with no way out (declare terminal=True if meant): {bad!r}" if bad else None


def blocking(aut: Automaton) -> str | None:
    """Reachable states from which no marked state can be reached."""
    marked = set(aut.by_flag("marked"))
    if not marked:
        return "No marked state: mark at least one state (marked=True) or switch off 'blocking'"
    reach = nx.descendants(aut.graph, aut.initial) | {aut.initial}
    coreach = set(marked)
    for m in marked:
        coreach |= nx.ancestors(aut.graph, m)
    bad = [s for s in aut.states if s in reach and s not in coreach]
    return f"Blocking states (no path to a marked state): {bad!r}" if bad else None


def completeness(aut: Automaton) -> str | None:
    """Each state handles every event of ``complete_over`` unless declared ignored there."""
    if aut.complete_over is None:
        return None
    bad = []
    for s in aut.states:
        skip = aut.ignored.get(s, frozenset())
        missing = [e for e in aut.events if e in aut.complete_over and e not in skip
                   and not aut.targets(s, e)]
        if missing:
            bad.append(f"{s}: {missing!r}")
    return f"Events neither handled nor declared ignored: {bad!r}" if bad else None


RULES: dict[str, Callable[[Automaton], str | None]] = {
    "nondeterminism": nondeterminism,
    "unreachable": unreachable,
    "trap": trap,
    "blocking": blocking,
    "completeness": completeness,
}
"""Every rule by name; ``Automaton(rules_off=...)`` takes these names."""


def problems(aut: Automaton) -> dict[str, str]:
    """Run every rule not switched off; return rule name -> problem for those that fail."""
    out = {}
    for name, rule in RULES.items():
        if name in aut.rules_off:
            continue
        msg = rule(aut)
        if msg is not None:
            out[name] = msg
    return out


def validate(aut: Automaton) -> None:
    """Raise :class:`InvalidModel` listing every problem of ``aut``, or return None."""
    found = problems(aut)
    if found:
        raise InvalidModel([f"[{k}] {v}" for k, v in found.items()], subject=aut.name)
