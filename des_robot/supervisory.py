"""Supervisory control: ``import des_robot.supervisory`` for :mod:`des_robot.analysis.supervisory`.

A thin alias module; everything is defined in the analysis layer.
"""

from des_robot.analysis.supervisory import (
    ArrayAutomaton,
    Verdict,
    accessible,
    coaccessible,
    deterministic,
    from_gen,
    is_controllable,
    is_empty,
    is_nonblocking,
    is_trim,
    language_equal,
    language_included,
    minimize,
    parallel,
    product,
    project,
    rename,
    supcon,
    to_gen,
    trim,
)

__all__ = [
    "ArrayAutomaton",
    "Verdict",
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
    "parallel",
    "product",
    "project",
    "rename",
    "supcon",
    "to_gen",
    "trim",
]
