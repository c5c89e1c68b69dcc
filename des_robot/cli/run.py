"""The ``des-robot run`` subcommand: run a scenario file and write its outputs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from des_robot.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_OK,
    error,
    positive,
    progress_bar,
)
from des_robot.cli.settings import parse_set, scenario_settings
from des_robot.core.loader import LoadTimeout, loads_limited
from des_robot.errors import DesRobotError, RunStopped, SimulationError

__all__ = ["EXIT_STOPPED", "register"]

EXIT_STOPPED = {"SIGINT": 130, "SIGTERM": 143, "wall-limit": 124, "watchdog": EXIT_FAILED,
                "stall": EXIT_FAILED}
"""Exit code of a run stopped from outside, by reason: 128 + the signal's number for SIGINT
and SIGTERM (as a shell reports them), 124 for the wall-clock limit (as ``timeout(1)``), 1
for the watchdog and a stall (a client that keeps the run where it is has failed)."""

STALL = 10.0
"""Default ``--stall``: wall-clock seconds without simulated time advancing."""


_positive = positive("seconds")
"""An argparse type: a finite number of seconds > 0."""


def _cmd_run(args: argparse.Namespace) -> int:
    # imported here, as in every subcommand that simulates: `des-robot check` and `--help`
    # start without SimPy, numpy and shapely
    from des_robot.experiments.run import run_scenario
    from des_robot.runtime.watchdog import StopSignal, stop_on_signals

    out = args.out
    if out is None:
        stem = Path(args.scenario).stem
        out = Path("out") / (f"{stem}-{args.world}" if args.world else stem)
    stall = None if args.stall == 0 else args.stall
    try:
        texts = parse_set(args.set)
    except ValueError as exc:
        return error(str(exc))
    try:
        # --wall-limit bounds the loading of the files too (a scenario that loops at import)
        with loads_limited(args.wall_limit):
            params = scenario_settings(args.scenario, texts)
        with loads_limited(args.wall_limit), stop_on_signals(), \
                progress_bar("simulating", enabled=sys.stderr.isatty()) as bar:
            result = run_scenario(args.scenario, out, world=args.world, seed=args.seed,
                                  until=args.until, progress=bar, wall_limit=args.wall_limit,
                                  stall=stall, supervisors=args.supervise,
                                  params=params, view=not args.no_view)
    except RunStopped as exc:
        return error(f"run stopped at t={exc.t:.3f} s: {exc} (trace.jsonl, server.log and "
                     f"summary.json in {out})", EXIT_STOPPED.get(exc.reason, EXIT_FAILED))
    except StopSignal as exc:  # before the run started, or after it ended (plots, reports)
        return error(f"{exc} (outside the run; outputs so far in {out})",
                     EXIT_STOPPED.get(exc.reason, EXIT_FAILED))
    except SimulationError as exc:
        when = f"t={exc.t:.3f} s" if exc.t is not None else "an unknown time"
        return error(f"run stopped at {when}: {exc} (trace kept in {out})", 1)
    except LoadTimeout as exc:
        return error(exc, EXIT_STOPPED["wall-limit"] if exc.option else EXIT_BAD_INPUT)
    except (DesRobotError, ValueError, TypeError) as exc:
        return error(exc)
    wall, extra = result.wall_seconds, result.extra
    summary = result.summary
    if "per_robot" in summary:  # a fleet
        simulated = summary["simulated_time"]
        print(f"{summary['scenario']} in {summary['world']}: {summary['robots']} robots, "
              f"{simulated:.1f} s simulated in {wall:.2f} s "
              f"({simulated / wall if wall > 0 else float('inf'):.1f}x real time), "
              f"distance {summary['distance']:.1f} m, {summary['robot_robot']} robot-robot "
              f"and {summary['robot_world']} robot-world contacts, "
              f"{summary['stuck_robots']} robots stuck")
        view = "" if args.no_view else " view.html"
        print(f"outputs in {out}/: trace.jsonl summary.json trajectory.png trajectory.svg"
              f"{view} robots/<name>/server.log robots/<name>/summary.json")
        return EXIT_OK
    goal = (f"goal reached at {summary['goal_time']:.1f} s" if summary["goal_reached"]
            else "goal not reached")
    print(f"{summary['scenario']} in {summary['world']}: {summary['simulated_time']:.1f} s "
          f"simulated in {wall:.2f} s, distance {summary['distance']:.2f} m, "
          f"{summary['selections']} selections, {summary['collisions']} collisions, {goal}")
    print(f"outputs in {out}/: trace.jsonl server.log summary.json trajectory.png "
          f"trajectory.svg{'' if args.no_view else ' view.html'}")
    for path in extra:
        print(f"  and {path}")
    return EXIT_OK


def register(sub: Any) -> None:
    """Add ``run`` to the top-level parser."""
    p = sub.add_parser(
        "run", help="run a scenario file in the simulator and write trace, log, summary, plot",
        description="Run SCENARIO.py (a file defining scenario = Scenario(...)) and write "
                    "trace.jsonl, server.log, summary.json, trajectory.png, trajectory.svg "
                    "and view.html (the replay page; --no-view: not) into --out. Exit 0: "
                    "the run finished; 1: a client failed (the trace is "
                    "kept up to the failure) or kept the run where it was (watchdog, "
                    "--stall); 2: the input could not be used; 124: --wall-limit reached; "
                    "130: SIGINT (Ctrl-C); 143: SIGTERM. A stopped run's trace ends with an "
                    "end record giving the reason, and its summary is written.",
        epilog="examples:\n  des-robot run sim/experiment1.py\n"
               "  des-robot run sim/experiment1.py --world hallway --seed 3 --until 300 "
               "--out out/e1-hall\n  des-robot run sim/fleet.py --set robots=100",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", help="path of a scenario file")
    p.add_argument("--world", help="world name or .json path (default: the scenario's)")
    p.add_argument("--seed", type=int, help="seed (default: the scenario's)")
    p.add_argument("--until", type=float, help="simulated seconds (default: the scenario's)")
    p.add_argument("--out", help="output directory (default: out/<scenario>[-<world>])")
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="set a parameter the scenario declares (its scenario is a function "
                        "whose keyword parameters are the names; repeatable)")
    p.add_argument("--supervise", action="append", metavar="NAME",
                   help="enforce the model's supervisor NAME in the run (repeatable; replaces "
                        "the scenario's supervisors=)")
    p.add_argument("--wall-limit", type=_positive, metavar="SECONDS",
                   help="stop the run after this many wall-clock seconds (exit 124)")
    p.add_argument("--stall", type=lambda t: 0.0 if t in ("0", "off") else _positive(t),
                   default=STALL, metavar="SECONDS",
                   help=f"stop the run when simulated time has not advanced for this many "
                        f"wall-clock seconds, naming the client on the stack (default "
                        f"{STALL:g}; 0 or off: never)")
    p.add_argument("--no-view", action="store_true",
                   help="do not write view.html, the trace's replay page (docs/view.md)")
    p.set_defaults(func=_cmd_run)
