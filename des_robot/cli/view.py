"""The ``des-robot view`` subcommand: write the replay page of a trace."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from des_robot.cli.common import EXIT_OK, error

__all__ = ["register"]


def _model_file(name: str, trace: Path) -> Path | None:
    """``models/<name>.py`` in the current folder or a folder above the trace, if any."""
    for folder in (Path.cwd(), *trace.resolve().parents):
        candidate = folder / "models" / f"{name}.py"
        if candidate.is_file():
            return candidate
    return None


def _cmd_view(args: argparse.Namespace) -> int:
    from des_robot.core.loader import load_model, regular_file
    from des_robot.errors import DesRobotError
    from des_robot.geometry.world_io import load_world
    from des_robot.trace.view import write_view

    trace = regular_file(args.trace, "trace file")
    try:
        from des_robot.trace.records import read_trace

        records = list(read_trace(trace))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        return error(f"{trace}: not a trace (JSON Lines): {exc}")
    start = next((r for r in records if r.get("kind") == "start"), None)
    if not records or not all(isinstance(r, dict) and "t" in r and "kind" in r
                              for r in records):
        return error(f"{trace}: not a trace: every line must be a record with t and kind")
    notes: list[str] = []
    world = None
    world_name = args.world or (start or {}).get("world")
    if world_name:
        try:
            world = load_world(world_name)
        except (DesRobotError, ValueError) as exc:
            if args.world:
                return error(f"--world: {exc}")
            notes.append(f"world {world_name!r} not found (give --world): drawn without walls")
    model = None
    model_path = Path(args.model) if args.model else None
    if model_path is None and start and start.get("model"):
        model_path = _model_file(str(start["model"]), trace)
        if model_path is None:
            notes.append(f"model {start['model']!r} not found as models/{start['model']}.py "
                         f"(give --model): robots drawn as circles, no state diagram")
    if model_path is not None:
        try:
            model = load_model(model_path)
        except (DesRobotError, ValueError, TypeError) as exc:
            return error(f"--model: {exc}")
    out = Path(args.out) if args.out else trace.with_name("view.html")
    title = f"{trace.parent.name or trace.stem}: replay"
    path = write_view(out, records, world=world, models=model, title=title)
    for note in notes:
        print(f"note: {note}")
    print(f"wrote {path} ({path.stat().st_size} bytes)")
    return EXIT_OK


def register(sub: Any) -> None:
    """Add ``view`` to the top-level parser."""
    p = sub.add_parser(
        "view", help="write a trace's replay page (one self-contained HTML file)",
        description="Write an HTML page that plays TRACE.jsonl back: the world, the robot's "
                    "footprint, heading, path, the sonar group read last over the rest of the "
                    "ring, each logical sensor's band, a timeline of the automaton's state, "
                    "the server windows, the marked events and the bumper's emergency exits, "
                    "the window panel and the state diagram. The page needs no network. "
                    "The world and the model are the ones the trace's start record names, "
                    "unless given.",
        epilog="examples:\n  des-robot view out/experiment1/trace.jsonl\n"
               "  des-robot view out/fleet/trace.jsonl --model models/labmate.py "
               "--out fleet.html",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trace", metavar="TRACE.jsonl", help="a run's trace")
    p.add_argument("--model", metavar="MODEL.py",
                   help="the model file (default: models/<the trace's model>.py)")
    p.add_argument("--world", metavar="W", help="world name or .json path (default: the "
                                                 "trace's world)")
    p.add_argument("--out", metavar="FILE.html", help="where to write (default: view.html "
                                                       "beside the trace)")
    p.set_defaults(func=_cmd_view)
