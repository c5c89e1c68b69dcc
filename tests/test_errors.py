"""The error module: the one "must be one of" wording, and every error on one line."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import des_robot
from des_robot.errors import DeclarationError, ModelLoadError, one_line, one_of

PACKAGE = Path(des_robot.__file__).resolve().parent

# Files whose messages the lead changes after merging issue 20's run pipeline (they are
# being rewritten at the same time); each still words its own "must be one of". Remove a
# file from here once its messages call one_of.
NOT_YET: set[str] = set()


def _strings(tree: ast.AST) -> list[tuple[int, str]]:
    """Every string literal of a module but its docstrings, f-strings' text parts joined."""
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef
                                | ast.AsyncFunctionDef)
                  and node.body and isinstance(node.body[0], ast.Expr)
                  and isinstance(node.body[0].value, ast.Constant)}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.JoinedStr):
            text = "".join(v.value if isinstance(v, ast.Constant) else "{}" for v in node.values)
            out.append((node.lineno, text))
        elif (isinstance(node, ast.Constant) and isinstance(node.value, str)
              and id(node) not in docstrings):
            out.append((node.lineno, node.value))
    return out


def test_must_be_one_of_is_worded_only_in_the_error_module():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        if rel == "errors.py" or any(rel.endswith(n) for n in NOT_YET):
            continue
        for line, text in _strings(ast.parse(path.read_text(encoding="utf-8"))):
            if re.search(r"must\s+be\s+one\s+of", text):
                found.append(f"{rel}:{line}")
    assert found == [], "word it with des_robot.errors.one_of"


def test_one_of_names_the_value_and_lists_the_allowed_in_order():
    assert one_of("hold", "lock", ("motion", "reaction", "none")) == (
        "hold 'lock' must be one of ['motion', 'reaction', 'none']")
    assert one_of("bound", "x", ["a", None]) == "bound 'x' must be one of ['a', None]"
    assert one_of("fusion", 3, {"max": 1}, alternative="a callable") == (
        "fusion 3 must be one of ['max'] or a callable")


def test_one_of_cuts_a_long_value():
    message = one_of("units", ["m"] * 100, ["m"])
    assert message.startswith("units ['m', 'm'")
    assert "..." in message
    assert len(message) < 100



def test_every_error_renders_itself_on_one_line():
    assert ModelLoadError("a\nb").one_line() == "a b"
    many = DeclarationError(["x is bad", "y is bad"], subject="m")
    assert "\n" in str(many)
    assert many.one_line() == "invalid declaration in 'm': x is bad; y is bad"
    assert one_line(many) == many.one_line()
    assert one_line(KeyError("k")) == "'k'"
    assert one_line(TypeError("first\nsecond")) == "first second"
