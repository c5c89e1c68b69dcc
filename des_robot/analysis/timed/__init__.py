"""Timed automata: networks declared in Python, queries, and the checkers that answer them.

Beside the untimed supervisory algebra of :mod:`des_robot.analysis.supervisory`: where that
asks which strings of events a system can produce, this asks how late it can produce them.
:mod:`.model` declares networks of timed automata (UPPAAL's formalism), :mod:`.query` reads
``E<>``, ``A[]``, ``sup`` and bounded-response queries, :class:`.spec.TimedSpec` declares
them in a model file; :func:`.zones.check` and :func:`.digital.check` answer them. See
docs/verify.md.
"""

from __future__ import annotations

from des_robot.analysis.timed.model import (
    Constraint,
    Edge,
    Location,
    Network,
    TimedAutomaton,
)
from des_robot.analysis.timed.query import Answer, Query, Step, parse_query
from des_robot.analysis.timed.spec import TimedSpec

__all__ = [
    "Answer",
    "Constraint",
    "Edge",
    "Location",
    "Network",
    "Query",
    "Step",
    "TimedAutomaton",
    "TimedSpec",
    "parse_query",
]
