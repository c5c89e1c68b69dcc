"""The ``des-robot timing`` subcommand: sweep a scenario's timing study over a grid."""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

from des_robot.cli.common import EXIT_OK
from des_robot.cli.common import error as _error
from des_robot.errors import DesRobotError, ModelLoadError

__all__ = ["register"]

EPILOG = """\
examples:
  des-robot timing sim/timing.py --vary sensors=8,12,24,48 --vary processors=1,2,4 \\
      --vary io=serial,parallel --replications 5 --until 300 --out out/timing
  des-robot timing sim/timing.py --vary sensors=8,48 --vary scheme=distributed \\
      --replications 2 --until 60 --dask tcp://127.0.0.1:8786

--vary takes sensors (a multiple of 4; needs an evenly spaced ring and four logical sensors,
one per side; unvaried, the model's ring as declared), processors (0 = one per process),
scheme, io (serial: one link shared by every reader; parallel: one per transducer; the same
for both schemes), world, read_time, interpret_time (seconds per transducer) or any Timing
parameter (e.g. decision_time). Intervals are 95 % (Student's t); with one replication
the summary gives the means only and no verdict on the paper's claim. Run the same command
again after an interruption: the runs already in DIR/results.jsonl are skipped (Ctrl-C or
SIGTERM stops a sweep within a few seconds, dropping the runs under way, exit 130 / 143;
a damaged line of the file is named and its run made again). A DIR
holding runs made with other scenario, model or world files (or
another des-robot version) is refused; --force starts it afresh. Two sweeps cannot
write into one DIR at once.
"""


WARNINGS = 3
"""Damaged lines of a results file named one by one; the rest are counted in one line."""


def _progress(enabled: bool) -> tuple[Callable[[int, int], None], Callable[[], None]]:
    """A rich progress bar with an ETA on a terminal; no-ops otherwise."""
    if not enabled:
        return (lambda done, total: None), (lambda: None)
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    bar = Progress(TextColumn("runs"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   TextColumn("ETA"), TimeRemainingColumn(), transient=True,
                   console=Console(stderr=True))
    task = bar.add_task("sweep", total=None)
    bar.start()
    return (lambda done, total: bar.update(task, completed=done, total=total)), bar.stop


def _grid(args: argparse.Namespace) -> tuple[Any, Any]:
    """The study and the grid the arguments describe (raises ValueError/ModelLoadError).

    What the study cannot use (a number of sensors the model's ring cannot be re-spaced to,
    a world, what the model lacks) is one line naming the scenario file.
    """
    from des_robot.cli.timing_vary import parse_vary
    from des_robot.experiments.scenario import naming
    from des_robot.studies.timing.grid import Grid
    from des_robot.studies.timing.runner import (
        check_study,
        load_study,
        study_defaults,
        study_world,
    )
    from des_robot.studies.timing.sensing import with_sensors

    study = load_study(args.scenario)
    axes = parse_vary(args.vary or [], schemes=list(study.schemes))
    if args.world is not None:
        if "world" in axes:
            raise ValueError("give the world either with --world or with --vary world=..., "
                             "not both")
        axes["world"] = [args.world]
    axes.setdefault("scheme", list(study.schemes))
    with naming(study.scenario):
        ring_n, cpus = study_defaults(study)
        axes.setdefault("sensors", [ring_n])
        for n in axes["sensors"]:
            with_sensors(study.model, n)  # the model's ring as declared, or re-spaced
        axes.setdefault("processors", [cpus])
        for name in axes.get("world", []):
            study_world(study, name)
    replications = _number("--replications", args.replications, int, minimum=1)
    workers = None if args.workers is None else _number("--workers", args.workers, int,
                                                        minimum=1)
    if workers is not None and args.dask:
        raise ValueError("give either --workers (local processes) or --dask ADDRESS, not both")
    until = (study.scenario.until if args.until is None
             else _number("--until", args.until, float, minimum=0.0, strict=True))
    args.workers = workers
    grid = Grid(Path(args.scenario), axes, int(replications), float(until))
    check_study(grid.specs()[0])  # what the study lacks is bad input, before any run
    return study, grid


def _number(option: str, text: str, kind: type, *, minimum: float,
            strict: bool = False) -> float:
    """``text`` as an int or float no smaller than ``minimum`` (ValueError naming ``option``)."""
    try:
        value = kind(text)
    except ValueError:
        what = "a whole number" if kind is int else "a number"
        raise ValueError(f"{option}: {text!r} is not {what}") from None
    if value != value or value in (float("inf"), float("-inf")) or value < minimum or (
            strict and value == minimum):
        sign = ">" if strict else ">="
        raise ValueError(f"{option} must be {sign} {minimum:g}, got {text}")
    return float(value) if kind is float else int(value)


@contextlib.contextmanager
def _maybe_dask(address: str | None) -> Iterator[Executor | None]:
    if address is None:
        yield None
        return
    from des_robot.studies.timing.sweep import dask_executor

    with dask_executor(address) as ex:
        yield ex


def _cmd_timing(args: argparse.Namespace) -> int:
    from des_robot.runtime.watchdog import stop_on_signals

    # the run's own handlers, installed whatever the parent did with SIGINT (a script's
    # background job inherits it ignored): SIGINT and SIGTERM raise StopSignal here
    with stop_on_signals():
        return _timing(args)


def _timing(args: argparse.Namespace) -> int:
    from des_robot.cli.run import EXIT_STOPPED
    from des_robot.errors import StopSignal
    from des_robot.studies.timing.sweep import (
        ExecutorUnavailable,
        SweepError,
        SweepRefused,
        SweepStopped,
        sweep,
    )

    out = Path(args.out) if args.out else Path("out") / f"timing-{Path(args.scenario).stem}"
    kept = f"{out}/results.jsonl"
    try:
        study, grid = _grid(args)
    except ModelLoadError as exc:
        return _error(str(exc))
    except (ValueError, TypeError, DesRobotError) as exc:
        return _error(exc)
    except StopSignal as exc:
        return _error(f"{exc} before the sweep started; nothing was run",
                      EXIT_STOPPED.get(exc.reason, 1))
    tick, stop = _progress(sys.stderr.isatty())

    skipped: list[str] = []

    def damaged(message: str) -> None:  # the first few named, the rest counted
        skipped.append(message)
        if len(skipped) <= WARNINGS:
            print(f"warning: {message}", file=sys.stderr)

    try:
        with _maybe_dask(args.dask) as ex:
            result = sweep(grid, out, executor=ex, workers=args.workers, progress=tick,
                           force=args.force, damaged=damaged)
    except SweepRefused as exc:
        stop()
        return _error(str(exc))
    except ExecutorUnavailable as exc:
        stop()
        return _error(str(exc))
    except SweepStopped as exc:
        stop()
        return _error(f"{exc}; the runs under way were dropped, the {exc.done} finished "
                      f"runs are in {kept}; run the same command again to resume",
                      EXIT_STOPPED.get(exc.reason, 1))
    except SweepError as exc:
        stop()
        return _error(f"{exc}; the {exc.done} finished runs are in {kept}, run "
                      f"the same command again to resume", 1)
    except (StopSignal, KeyboardInterrupt) as exc:  # between two runs' worth of work
        stop()
        reason = exc.reason if isinstance(exc, StopSignal) else "SIGINT"
        return _error(f"sweep stopped by {reason}; the finished runs are in {kept}, run "
                      f"the same command again to resume", EXIT_STOPPED.get(reason, 1))
    except DesRobotError as exc:
        stop()
        return _error(str(exc))
    stop()
    if len(skipped) > WARNINGS:
        print(f"warning: {len(skipped) - WARNINGS} more damaged lines of {kept} skipped; "
              f"their runs were made again", file=sys.stderr)
    from des_robot.studies.timing.report import write_report

    try:
        paths = write_report(study, grid, result.rows, out)
    except StopSignal as exc:
        return _error(f"{exc} while the summary was written; all {len(result.rows)} runs "
                      f"are in {kept}; run the same command again to write it",
                      EXIT_STOPPED.get(exc.reason, 1))
    print(f"{result.ran} runs made, {result.skipped} already in {result.path}")
    print((out / "summary.md").read_text(encoding="utf-8"))
    print(f"outputs in {out}/: " + " ".join(p.name for p in [result.path, *paths]))
    return EXIT_OK


def register(sub: Any) -> None:
    """Add ``timing`` to the top-level parser."""
    p = sub.add_parser(
        "timing", help="sweep response time and reaction latency, centralized vs distributed",
        description="Run SCENARIO.py's timing study over a grid of parameters (one seed per "
                    "replication: seed = replication index), on local processes or a Dask "
                    "cluster, appending each finished run to DIR/results.jsonl, then write "
                    "DIR/summary.md, DIR/summary.json, DIR/response_time.png and "
                    "DIR/reaction_latency.png. Exit 0: done; 1: a run failed (finished "
                    "runs are kept); 2: the input could not be used; 130: SIGINT "
                    "(Ctrl-C); 143: SIGTERM (finished runs are kept).",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", help="path of a scenario file (e.g. sim/timing.py)")
    p.add_argument("--vary", action="append", metavar="NAME=V1,V2,...",
                   help="a parameter and its values; repeat for a grid")
    p.add_argument("--replications", default="3", metavar="N",
                   help="runs per grid point, seeds 0..N-1 (default 3)")
    p.add_argument("--until", metavar="S", help="simulated seconds per run (default: the "
                                               "scenario's)")
    p.add_argument("--world", help="world name or .json path (default: the scenario's)")
    p.add_argument("--workers", metavar="K", help="local worker processes (default: all CPUs)")
    p.add_argument("--dask", metavar="ADDRESS",
                   help="run on the Dask scheduler at ADDRESS (e.g. tcp://host:8786)")
    p.add_argument("--out", metavar="DIR", help="output directory (default: out/timing-<scenario>)")
    p.add_argument("--force", action="store_true",
                   help="start DIR afresh, deleting its results.jsonl (which is refused "
                        "when it holds runs of another scenario, model, world or version)")
    p.set_defaults(func=_cmd_timing)

