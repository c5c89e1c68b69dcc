"""Declared checks: named properties a model file asks to hold, run by the CLI and by pytest.

:class:`Check`, :class:`CheckResult`, :func:`valid` and :func:`assert_check` are defined in
:mod:`des_robot.core.check` (a model holds its checks) and re-exported here with the
property checks built on :mod:`des_robot.analysis.queries`.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from des_robot.analysis import queries
from des_robot.core.check import Check, CheckResult, assert_check, valid

__all__ = [
    "Check",
    "CheckResult",
    "assert_check",
    "enabled_everywhere",
    "leads_to",
    "left_only_by",
    "passes_through",
    "reachable",
    "valid",
]


def reachable(aut: Any, target: str, *, name: str | None = None) -> Check:
    """Check that ``target`` is reachable from the initial state."""

    def run() -> tuple[str, Any] | None:
        path = queries.reachable(aut, target)
        return None if path is not None else (f"{target!r} is unreachable from "
                                              f"{aut.initial!r}", None)

    return Check(name or f"{target} is reachable", aut, run)


def passes_through(aut: Any, sources: Iterable[str], targets: Iterable[str],
                   via: Iterable[str], *, name: str | None = None) -> Check:
    """Check that every path between two different states of the sets passes ``via``."""
    src, dst, mid = sorted(sources), sorted(targets), sorted(via)
    label = "/".join(mid)

    def run() -> tuple[str, Any] | None:
        path = queries.passes_through(aut, src, dst, mid)
        return None if path is None else (f"{path} bypasses {label}", path)

    return Check(name or f"every path {src} -> {dst} passes {label}", aut, run)


def left_only_by(aut: Any, state: str, events: Iterable[str], *, name: str | None = None
                 ) -> Check:
    """Check that ``state`` is left only by the given events."""
    evs = sorted(events)

    def run() -> tuple[str, Any] | None:
        path = queries.left_only_by(aut, state, evs)
        return None if path is None else (f"{path} leaves {state} by another event than "
                                          f"{evs!r}", path)

    return Check(name or f"{state} is left only by {'/'.join(evs)}", aut, run)


def leads_to(aut: Any, states: Iterable[str], event: str, target: str, *,
             name: str | None = None) -> Check:
    """Check that ``event`` takes each of ``states`` to ``target``."""
    srcs = sorted(states)

    def run() -> tuple[str, Any] | None:
        bad = [s for s in srcs if aut.targets(s, event) != (target,)]
        if not bad:
            return None
        got = {s: list(aut.targets(s, event)) for s in bad}
        return f"{event} from {bad!r} does not lead (only) to {target}: {got!r}", bad

    return Check(name or f"{event} leads to {target} from {'/'.join(srcs)}", aut, run)


def enabled_everywhere(aut: Any, events: Iterable[str], *, name: str | None = None) -> Check:
    """Check that each event is accepted in every state."""
    evs = sorted(events)

    def run() -> tuple[str, Any] | None:
        bad = [f"{e} in {s}" for s in aut.states for e in evs if not aut.targets(s, e)]
        return None if not bad else (f"not accepted: {bad!r}", bad)

    return Check(name or f"{'/'.join(evs)} accepted in every state", aut, run)
