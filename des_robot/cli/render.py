"""``des-robot render``: draw a model's automata, tables, robot and architecture into files."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from des_robot.cli.check import model_files
from des_robot.cli.common import EXIT_OK, error
from des_robot.core.loader import load_file
from des_robot.core.model import Model, collect
from des_robot.diagram import FORMATS, draw_robot, have_dot, write, write_architecture
from des_robot.errors import ModelLoadError, one_of

__all__ = ["register"]


def _render_targets(path: str) -> tuple[list[Model], list[Any]]:
    models, loose, _ = collect(vars(load_file(path)))
    objs: list[Any] = []
    for m in models:
        objs += [m.automaton, *m.tables.values()]
        objs += list(m.supervisors.values())
    objs += loose
    if not objs:
        raise ModelLoadError(f"{path}: nothing to render (no Model, Automaton or "
                             f"DecisionTable at module level)")
    return models, objs


def _stem(kind: str, model: Model, models: list[Model], objs: list[Any]) -> str:
    """The file stem of a model's ``kind`` of drawing (``robot`` or ``architecture``).

    Prefixed with the model's name when the file holds several models or already has an
    object of that name.
    """
    taken = {getattr(o, "name", None) for o in objs}
    return kind if len(models) == 1 and kind not in taken else f"{model.name}-{kind}"


def _draw_model(model: Model, stems: tuple[str, str], out: Path, formats: list[str],
                dot_formats: list[str]) -> list[Path]:
    """The robot drawing and the architecture of one model, in the formats that apply."""
    written: list[Path] = []
    robot_stem, arch_stem = stems
    if model.robot is not None:
        raster = [out / f"{robot_stem}.{f}" for f in formats if f in ("png", "pdf")]
        if "svg" in formats:
            written.append(draw_robot(model, out / f"{robot_stem}.svg"))
        if raster:
            from des_robot.paper.robot_figure import paint_robot  # matplotlib: only if asked

            out.mkdir(parents=True, exist_ok=True)
            written += paint_robot(model, raster)
    elif any(f in formats for f in ("svg", "png", "pdf")):
        print(f"note: model {model.name!r} declares no robot (Model(robot=...)), so it has no "
              f"robot drawing", file=sys.stderr)
    for fmt in dot_formats:
        path = write_architecture(model, out, fmt, stem=arch_stem)
        if path is not None:
            written.append(path)
    return written


def _cmd_render(args: argparse.Namespace) -> int:
    formats = [f.strip() for part in args.format for f in part.split(",") if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        return error(one_of("--format", bad[0], FORMATS))
    try:
        paths = model_files(args.model)
        # one folder per model file when rendering a folder: two files may name a table alike
        targets = [(args.out if len(paths) == 1 and path == Path(args.model)
                    else Path(args.out) / path.stem, *_render_targets(str(path)))
                   for path in paths]
    except ModelLoadError as exc:
        return error(str(exc))
    images = [f for f in formats if f in ("svg", "png", "pdf")]
    dot_formats = formats
    if images and not have_dot():
        print(f"note: Graphviz's 'dot' program is missing, so {images} of the diagrams are "
              f"skipped; install it with 'apt-get install graphviz' (DOT and Mermaid are "
              f"still written, and the robot drawing)", file=sys.stderr)
        dot_formats = [f for f in formats if f not in images]
    written = []
    for out, models, objs in targets:
        for obj in objs:
            for fmt in dot_formats:
                path = write(obj, out, fmt, fold_queries=not args.full)
                if path is not None:
                    written.append(path)
        if not args.no_robot:
            for m in models:
                stems = (_stem("robot", m, models, objs), _stem("architecture", m, models, objs))
                written += _draw_model(m, stems, Path(out), formats, dot_formats)
    for path in written:
        print(path)
    if not written:
        return error(f"no file written: none of {formats} applies to {args.model}")
    return EXIT_OK


def register(sub: Any) -> None:
    """Add ``render`` to the top-level parser."""
    p = sub.add_parser(
        "render", help="draw a model's automata, tables, robot and architecture into files",
        description="Write one file per automaton and decision table of MODEL.py, named after "
                    "the object, the drawing of each model's robot (robot.svg/png/pdf: "
                    "footprint, transducers and their cones, bumpers, logical sensors) and "
                    "its control architecture (architecture.dot/svg/png/pdf), and print the "
                    "paths. The diagrams' image formats need Graphviz's 'dot'; the robot "
                    "drawing does not.",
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
    p.add_argument("--no-robot", action="store_true",
                   help="skip the robot drawing and the architecture diagram")
    p.set_defaults(func=_cmd_render)
