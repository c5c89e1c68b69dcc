"""The ``des-robot run`` subcommand: run a scenario file and write its outputs."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from des_robot.cli import error
from des_robot.errors import DesRobotError, SimulationError

__all__ = ["RunResult", "register", "run_scenario"]


@dataclass(frozen=True)
class RunResult:
    """What a run produced: its summary, the wall time, extra report files, the folder."""

    summary: dict[str, Any]
    wall_seconds: float
    extra: list[str]
    out: Path


def _progress(total: float, enabled: bool) -> tuple[Callable[[float], None], Callable[[], None]]:
    """A rich progress bar on a terminal; no-ops otherwise."""
    if not enabled:
        return (lambda t: None), (lambda: None)
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn("simulating"), BarColumn(),
                   TextColumn("{task.completed:.0f}/{task.total:.0f} s"), TimeRemainingColumn(),
                   transient=True)
    task = bar.add_task("run", total=total)
    bar.start()
    return (lambda t: bar.update(task, completed=t)), bar.stop


def run_scenario(path: str | Path, out: str | Path, *, world: str | None = None,
                 seed: int | None = None, until: float | None = None,
                 progress: bool = False, plots: bool = True) -> RunResult:
    """Run a scenario file and write ``trace.jsonl``, ``server.log``, ``summary.json`` and plots.

    Returns a :class:`RunResult`. The trace is streamed while the run goes, so a failing run keeps
    every record up to the failure.
    """
    from des_robot.report.summary import server_log, summarize
    from des_robot.runtime.trace import Trace
    from des_robot.scenario import load_scenario, prepare

    sc = load_scenario(path)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    trace = Trace(out / "trace.jsonl")
    try:
        prep = prepare(sc, world=world, seed=seed, trace=trace)
    except BaseException:
        trace.close()
        raise
    horizon = sc.until if until is None else until
    tick, done = _progress(horizon, progress)
    wall = time.perf_counter()
    try:
        prep.sim.run(horizon, progress=tick)
    finally:
        done()
        (out / "server.log").write_text(server_log(trace.records), encoding="utf-8")
    wall = time.perf_counter() - wall
    summary = summarize(trace.records, world=prep.world)
    summary = {"scenario": sc.name, **summary, "until": horizon}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    if plots:
        from des_robot.report.trajectory import plot_trajectory

        title = f"{sc.name} in {prep.world.name} (seed {summary['seed']})"
        plot_trajectory(prep.world, trace.records,
                        [out / "trajectory.png", out / "trajectory.svg"], title=title,
                        goal=prep.goal)
    extra = [str(p) for report in sc.reports for p in report(prep, out)]
    return RunResult(summary, wall, extra, out)


def _cmd_run(args: argparse.Namespace) -> int:
    out = args.out
    if out is None:
        stem = Path(args.scenario).stem
        out = Path("out") / (f"{stem}-{args.world}" if args.world else stem)
    try:
        result = run_scenario(args.scenario, out, world=args.world, seed=args.seed,
                              until=args.until, progress=sys.stderr.isatty())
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
    return 0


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
