"""``des-robot render``: draw a model's automata and tables into files."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from des_robot.cli.check import model_files
from des_robot.cli.common import EXIT_OK, error
from des_robot.core.loader import load_file
from des_robot.core.model import collect
from des_robot.diagram import FORMATS, have_dot, write
from des_robot.errors import ModelLoadError, one_of

__all__ = ["register"]


def _render_targets(path: str) -> list[Any]:
    models, loose, _ = collect(vars(load_file(path)))
    objs: list[Any] = []
    for m in models:
        objs += [m.automaton, *m.tables.values()]
        objs += list(m.supervisors.values())
    objs += loose
    if not objs:
        raise ModelLoadError(f"{path}: nothing to render (no Model, Automaton or "
                             f"DecisionTable at module level)")
    return objs


def _cmd_render(args: argparse.Namespace) -> int:
    formats = [f.strip() for part in args.format for f in part.split(",") if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        return error(one_of("--format", bad[0], FORMATS))
    try:
        paths = model_files(args.model)
        # one folder per model file when rendering a folder: two files may name a table alike
        targets = [(args.out if len(paths) == 1 and path == Path(args.model)
                    else Path(args.out) / path.stem, _render_targets(str(path)))
                   for path in paths]
    except ModelLoadError as exc:
        return error(str(exc))
    images = [f for f in formats if f in ("svg", "png", "pdf")]
    if images and not have_dot():
        print(f"note: Graphviz's 'dot' program is missing, so {images} are skipped; install it "
              f"with 'apt-get install graphviz' (DOT and Mermaid are still written)",
              file=sys.stderr)
        formats = [f for f in formats if f not in images]
    written = []
    for out, objs in targets:
        for obj in objs:
            for fmt in formats:
                path = write(obj, out, fmt, fold_queries=not args.full)
                if path is not None:
                    written.append(path)
                    print(path)
    if not written:
        return error(f"no file written: none of {formats} applies to {args.model}")
    return EXIT_OK


def register(sub: Any) -> None:
    """Add ``render`` to the top-level parser."""
    p = sub.add_parser(
        "render", help="draw a model's automata and tables into files",
        description="Write one file per automaton and decision table of MODEL.py, named after "
                    "the object, and print the paths. Image formats need Graphviz's 'dot'.",
        epilog="examples:\n  des-robot render models/labmate.py --out out\n"
               "  des-robot render models/labmate.py --out out --format dot --format md",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model", help="path of a Python model file, or a folder of them (each "
                                 "drawn into a sub-folder of --out named after the file)")
    p.add_argument("--out", default="out", help="output directory (default: out)")
    p.add_argument("--format", action="append", default=None, metavar="FMT",
                   help="svg, png, pdf, dot, mermaid or md; repeat or comma-separate "
                        "(default: svg,dot,mermaid,md)")
    p.add_argument("--full", action="store_true",
                   help="draw every transition, the queries' self-loops too (default: as the "
                        "paper's Figure 13, events that never change the state in a note)")
    p.set_defaults(func=_cmd_render)
