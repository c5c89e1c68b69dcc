"""The record kinds: every kind the package writes is listed in trace.kinds and in docs/trace.md."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import des_robot
from des_robot.trace import kinds
from des_robot.trace.kinds import KINDS, RUN_KINDS, STUDY_KINDS

PACKAGE = Path(des_robot.__file__).resolve().parent
DOCS = Path(__file__).resolve().parent.parent / "docs"

# Writers that pass a kind they were given: the Trace itself, and live's merge of the
# processes' records into one trace.
PASSES_KINDS_ON = ("trace/records.py", "live/outputs.py")


def _receiver(call: ast.Call) -> str:
    return ast.unparse(call.func.value) if isinstance(call.func, ast.Attribute) else ""


def written_kinds() -> tuple[dict[str, list[str]], list[str]]:
    """Kinds written by ``emit``/``write_raw``/a trace's ``count`` -> where; and the others.

    A kind is a string literal or a constant of :mod:`des_robot.trace.kinds` (``kinds.SELECT``
    or ``SELECT`` imported from it); anything else is returned as "file:line" in the second
    list, unless the file passes on kinds it is given (:data:`PASSES_KINDS_ON`).
    """
    found: dict[str, list[str]] = {}
    unknown: list[str] = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)):
                continue
            attr = node.func.attr
            if attr in ("emit", "write_raw"):
                index = 1
            elif attr == "count" and _receiver(node).endswith("trace"):
                index = 0
            else:
                continue
            if len(node.args) <= index:
                continue
            arg = node.args[index]
            where = f"{rel}:{node.lineno}"
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                kind = arg.value
            elif isinstance(arg, ast.Attribute) and ast.unparse(arg.value).endswith("kinds"):
                kind = getattr(kinds, arg.attr)
            elif isinstance(arg, ast.Name) and arg.id.isupper() and hasattr(kinds, arg.id):
                kind = getattr(kinds, arg.id)
            else:
                if not rel.endswith(PASSES_KINDS_ON):
                    unknown.append(where)
                continue
            found.setdefault(kind, []).append(where)
    return found, unknown


def documented_kinds() -> set[str]:
    """Kinds docs/trace.md describes: its ``### `kind` — ...`` headings, and the rows of the
    table of the studies' kinds (``| `kind` | meaning |``)."""
    out: set[str] = set()
    section = ""
    for line in (DOCS / "trace.md").read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            section = line
        if line.startswith("### "):
            out.update(re.findall(r"`([a-z_]+)`", line.split(" — ")[0]))
        elif section.startswith("## Kinds written by") and line.startswith("| `"):
            out.add(line.split("`")[1])
    return out


def test_every_kind_the_package_writes_is_listed():
    found, unknown = written_kinds()
    assert unknown == [], "write a kind of des_robot.trace.kinds, not a computed one"
    unlisted = {k: v for k, v in found.items() if k not in KINDS}
    assert unlisted == {}, "add these kinds to des_robot/trace/kinds.py and docs/trace.md"


def test_every_listed_kind_is_written_somewhere():
    found, _ = written_kinds()
    assert sorted(set(KINDS) - set(found)) == []


def test_the_list_and_docs_trace_md_agree():
    assert sorted(documented_kinds() ^ set(KINDS)) == []


def test_the_constants_are_the_tuple():
    constants = {v for k, v in vars(kinds).items() if k.isupper() and isinstance(v, str)}
    assert constants == set(KINDS)
    assert len(KINDS) == len(set(KINDS)) == len(RUN_KINDS) + len(STUDY_KINDS)
    for name in kinds.__all__:
        assert hasattr(kinds, name)


@pytest.mark.parametrize("kind", KINDS)
def test_each_kind_has_a_docstring_line(kind):
    source = (PACKAGE / "trace" / "kinds.py").read_text(encoding="utf-8")
    constant = kind.upper()
    m = re.search(rf'^{constant} = "{kind}"\n"""(.+)"""$', source, re.M)
    assert m is not None
    assert m.group(1).endswith(".")
