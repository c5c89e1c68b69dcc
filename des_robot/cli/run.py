"""The ``des-robot run`` subcommand: run a scenario file and write its outputs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from des_robot.cli.common import EXIT_OK, error, progress_bar
from des_robot.errors import DesRobotError, SimulationError

__all__ = ["register"]


def _cmd_run(args: argparse.Namespace) -> int:
    # imported here, as in every subcommand that simulates: `des-robot check` and `--help`
    # start without SimPy, numpy and shapely
    from des_robot.experiments.run import run_scenario

    out = args.out
    if out is None:
        stem = Path(args.scenario).stem
        out = Path("out") / (f"{stem}-{args.world}" if args.world else stem)
    try:
        with progress_bar("simulating", enabled=sys.stderr.isatty()) as bar:
            result = run_scenario(args.scenario, out, world=args.world, seed=args.seed,
                                  until=args.until, progress=bar)
    except SimulationError as exc:
        when = f"t={exc.t:.3f} s" if exc.t is not None else "an unknown time"
        return error(f"run stopped at {when}: {exc} (trace kept in {out})", 1)
    except (DesRobotError, ValueError, TypeError) as exc:
        return error(exc)
    wall, extra = result.wall_seconds, result.extra
    summary = result.summary
    goal = (f"goal reached at {summary['goal_time']:.1f} s" if summary["goal_reached"]
            else "goal not reached")
    print(f"{summary['scenario']} in {summary['world']}: {summary['simulated_time']:.1f} s "
          f"simulated in {wall:.2f} s, distance {summary['distance']:.2f} m, "
          f"{summary['selections']} selections, {summary['collisions']} collisions, {goal}")
    print(f"outputs in {out}/: trace.jsonl server.log summary.json trajectory.png "
          f"trajectory.svg")
    for path in extra:
        print(f"  and {path}")
    return EXIT_OK


def register(sub: Any) -> None:
    """Add ``run`` to the top-level parser."""
    p = sub.add_parser(
        "run", help="run a scenario file in the simulator and write trace, log, summary, plot",
        description="Run SCENARIO.py (a file defining scenario = Scenario(...)) and write "
                    "trace.jsonl, server.log, summary.json, trajectory.png and trajectory.svg "
                    "into --out. Exit 0: the run finished; 1: a client failed (the trace is "
                    "kept up to the failure); 2: the input could not be used.",
        epilog="examples:\n  des-robot run sim/experiment1.py\n"
               "  des-robot run sim/experiment1.py --world hallway --seed 3 --until 300 "
               "--out out/e1-hall",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", help="path of a scenario file")
    p.add_argument("--world", help="world name or .json path (default: the scenario's)")
    p.add_argument("--seed", type=int, help="seed (default: the scenario's)")
    p.add_argument("--until", type=float, help="simulated seconds (default: the scenario's)")
    p.add_argument("--out", help="output directory (default: out/<scenario>[-<world>])")
    p.set_defaults(func=_cmd_run)
