"""Analysis of models: property queries with witness paths, and declared checks built on them.

``queries`` answers questions about an automaton (is a state reachable, does every path
between two sets pass a third, is a state left only by given events) with a witness path of
``(state, event, state)`` steps; ``checks`` turns each into a declared :class:`Check` that
``des-robot check`` and the pytest plugin run. ``supervisory`` holds supervisory control, and
``tolerance`` the tolerance analysis of a robot's sonar readings and its planner (the paper's
Sections 3.4 and 4, pure functions of the robot's declaration).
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
