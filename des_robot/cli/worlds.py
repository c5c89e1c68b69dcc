"""``des-robot worlds``: the worlds a bare name finds, where each comes from, what it holds.

Each row gives the world's size, its obstacles and its movers (by name).
"""

from __future__ import annotations

import argparse
from typing import Any

from des_robot.cli.common import EXIT_OK, error, format_table

__all__ = ["register"]


def _cmd_worlds(args: argparse.Namespace) -> int:
    from pathlib import Path

    from des_robot.errors import InvalidWorld
    from des_robot.geometry.world_io import find_worlds, load_world, world_dirs

    scenario = args.scenario
    if scenario is not None and not Path(scenario).is_file():
        return error(f"{scenario}: no such scenario file")
    found = find_worlds(scenario=scenario)
    rows = []
    for name, path, origin in found:
        try:
            w = load_world(path)
            x0, y0, x1, y1 = w.bounds
            size, note = f"{x1 - x0:g} x {y1 - y0:g} m", f"{len(w.obstacles)} obstacles"
            if w.movers:
                note += (f", {len(w.movers)} movers "
                         f"({', '.join(m.name for m in w.movers)})")
        except (InvalidWorld, ValueError) as exc:
            size, note = "-", f"invalid: {str(exc).splitlines()[0]}"
        rows.append((name, origin, str(path), size, note))
    if rows:
        print(format_table(("name", "from", "file", "size", "notes"), rows))
    else:
        print("no worlds found")
    print("\nsearched, in order: " + ", ".join(str(d) for d, _ in world_dirs(scenario=scenario)))
    return EXIT_OK


def register(sub: Any) -> None:
    """Add ``worlds`` to the top-level parser."""
    p = sub.add_parser(
        "worlds", help="list the worlds found by name, and where",
        description="List every world a bare name (--world NAME, Scenario(world=NAME)) finds: "
                    "the scenario's folder and its worlds/, then the current folder (and its "
                    "worlds/ and sim/worlds/), then the worlds shipped with des-robot. A name "
                    "found twice loads from the first place.",
        epilog="example:\n  des-robot worlds\n  des-robot worlds --scenario sim/experiment1.py",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", metavar="SCENARIO.py",
                   help="search as for this scenario (its folder and worlds/ first)")
    p.set_defaults(func=_cmd_worlds)
