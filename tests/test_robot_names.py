"""The run layers ask the robot for its command and state names: no LABMATE name in their code.

An AST scan of the string constants of the run-layer files below, docstrings aside (a
docstring may well say what the LABMATE does). The LABMATE's names live in
``models/labmate.py``; a client finds its commands through the robot's bindings
(``ctx.bound(action)``, :meth:`~des_robot.core.robot.Robot.command_for`) and its states
through the model (``ctx.rest``, :attr:`~des_robot.core.model.Model.fault_states`).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "des_robot"
LABMATE_NAMES = frozenset({
    "GO-FRWD", "GO-BKWD", "TURN-LEFT", "TURN-RIGHT", "STOP", "RESET", "GET-POSITION",
    "READ-SONAR", "IDLE", "FORWARD", "BACKWARD", "LEFT", "RIGHT", "FAULT", "BUMP", "DONE",
})
"""The LABMATE's commands, states and events (``models/labmate.py``)."""
LAYERS = ("runtime", "live", "trace", "experiments", "studies")
"""The run layers: none names a LABMATE command or state (docstrings aside)."""
FILES = tuple(sorted(str(p.relative_to(PACKAGE)) for layer in LAYERS
                     for p in (PACKAGE / layer).rglob("*.py")))
"""Every module of the run layers."""


def labmate_names(source: str) -> list[tuple[int, str]]:
    """``(line, name)`` of each string constant that is a LABMATE name, docstrings aside.

    Examples
    --------
    >>> labmate_names('def f():\\n    "Sends STOP."\\n    return "STOP", "IDLE 2"')
    [(3, 'STOP')]
    """
    tree = ast.parse(source)
    docstrings = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list):
            # a docstring, or an attribute's docstring: a string statement on its own
            docstrings |= {id(s.value) for s in body if isinstance(s, ast.Expr)
                           and isinstance(s.value, ast.Constant)}
    return sorted((n.lineno, n.value) for n in ast.walk(tree)
                  if isinstance(n, ast.Constant) and isinstance(n.value, str)
                  and id(n) not in docstrings and n.value in LABMATE_NAMES)


def test_the_scan_finds_a_name_in_code_and_not_in_a_docstring():
    source = ('"""Module: GO-FRWD."""\nMIRROR = {"TURN-LEFT": "TURN-RIGHT"}\n'
              'X = 1\n"""X: IDLE."""\n'
              'def f(ctx, command: str = "GO-FRWD"):\n    """Sends STOP."""\n'
              '    return ctx.state == "FAULT"\n')
    assert labmate_names(source) == [(2, "TURN-LEFT"), (2, "TURN-RIGHT"), (5, "GO-FRWD"),
                                     (7, "FAULT")]


@pytest.mark.parametrize("name", FILES)
def test_no_labmate_name_in_the_run_layers_code(name):
    found = labmate_names((PACKAGE / name).read_text(encoding="utf-8"))
    assert found == [], f"des_robot/{name} names LABMATE commands or states: {found}"
