"""Draw the package's layers from the import contracts: docs/layers.dot and docs/layers.svg.

Reads the ``layers`` contract in pyproject.toml, asks grimp (import-linter's import graph)
which layer imports which, lazy imports included, and draws one box per folder, top layer
first, with an arrow for every pair of layers that import one another directly. Imports that
the contract ignores, if it ever names some, are drawn dashed.

    python docs/layers.py            # writes docs/layers.dot and, with Graphviz, layers.svg
"""

from __future__ import annotations

import itertools
import sys
import tomllib
from pathlib import Path

import grimp

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def contract() -> tuple[list[list[str]], set[tuple[str, str]]]:
    """The layers (each a list of modules, top first) and the ignored imports."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    for c in config["tool"]["importlinter"]["contracts"]:
        if c["type"] == "layers":
            layers = [[m.strip() for m in layer.split("|")] for layer in c["layers"]]
            ignored = {tuple(x.strip() for x in i.split("->"))
                       for i in c.get("ignore_imports", [])}
            return layers, ignored  # type: ignore[return-value]
    raise SystemExit("pyproject.toml has no layers contract")


def edges(layers: list[list[str]]) -> dict[tuple[str, str], set[tuple[str, str]]]:
    """Per (importer layer module, imported layer module): the module pairs behind it."""
    graph = grimp.build_graph("des_robot", exclude_type_checking_imports=True)
    members = [m for layer in layers for m in layer]

    def owner(module: str) -> str | None:
        return next((m for m in members if module == m or module.startswith(m + ".")), None)

    out: dict[tuple[str, str], set[tuple[str, str]]] = {}
    for module in graph.modules:
        a = owner(module)
        if a is None:
            continue
        for imported in graph.find_modules_directly_imported_by(module):
            b = owner(imported)
            if b is not None and b != a:
                out.setdefault((a, b), set()).add((module, imported))
    return out


def dot(layers: list[list[str]], ignored: set[tuple[str, str]]) -> str:
    """The DOT text of the layer picture."""
    found = edges(layers)
    lines = ["digraph layers {", '  rankdir=TB; node [shape=box, fontname="Helvetica"];',
             '  edge [color="#555555", arrowsize=0.7];']
    for n, layer in enumerate(layers):
        names = " ".join(f'"{m}"' for m in layer)
        lines.append(f"  {{ rank=same; {names} }}  // layer {len(layers) - n}")
    for upper, lower in itertools.pairwise(layers):  # invisible: keeps the layers in order
        lines.append(f'  "{upper[0]}" -> "{lower[0]}" [style=invis];')
    for (a, b), pairs in sorted(found.items()):
        lazy = all(any(src.startswith(i) and dst.startswith(j) for i, j in ignored)
                   for src, dst in pairs)
        style = ' [style=dashed, label="ignored"]' if lazy else ""
        lines.append(f'  "{a}" -> "{b}"{style};')
    lines.append("}")
    return "\n".join(lines) + "\n"


def main() -> int:
    """Write the DOT file, and the SVG where Graphviz's ``dot`` is installed."""
    layers, ignored = contract()
    text = dot(layers, ignored)
    (HERE / "layers.dot").write_text(text, encoding="utf-8")
    print(HERE / "layers.dot")
    try:
        import graphviz

        svg = graphviz.Source(text).pipe(format="svg")
    except Exception as exc:  # the binary is optional: the DOT file is still there
        print(f"note: no SVG ({type(exc).__name__}: {exc})", file=sys.stderr)
        return 0
    (HERE / "layers.svg").write_bytes(svg)
    print(HERE / "layers.svg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
