"""Analysis of models: property queries with witness paths, and declared checks built on them.

``queries`` answers questions about an automaton (is a state reachable, does every path
between two sets pass a third, is a state left only by given events) with a witness path of
``(state, event, state)`` steps; ``checks`` turns each into a declared :class:`Check` that
``des-robot check`` and the pytest plugin run. Supervisory control will live here too.
"""

from des_robot.analysis import checks, queries
from des_robot.analysis.queries import (
    Path,
    Step,
    left_only_by,
    passes_through,
    reachable,
    shortest_path,
)

__all__ = [
    "Path",
    "Step",
    "checks",
    "left_only_by",
    "passes_through",
    "queries",
    "reachable",
    "shortest_path",
]
