"""One scenario run to its outputs: ``trace.jsonl``, ``server.log``, ``summary.json``, plots.

:func:`run_scenario` is what ``des-robot run`` and ``des-robot paper`` call; it streams the
trace while the run goes, so a run that fails keeps every record up to the failure.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from des_robot.errors import RunStopped, writing
from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario
from des_robot.geometry.robot import body_for
from des_robot.trace.records import Trace
from des_robot.trace.summary import server_log, summarize
from des_robot.trace.trajectory import plot_trajectory
from des_robot.trace.view import write_view

__all__ = ["RunResult", "run_scenario"]


@dataclass(frozen=True)
class RunResult:
    """What a run produced: its summary, the wall time, extra report files, the folder."""

    summary: dict[str, Any]
    wall_seconds: float
    extra: list[str]
    out: Path


def run_scenario(path: str | Path, out: str | Path, *, world: str | None = None,
                 seed: int | None = None, until: float | None = None,
                 progress: Callable[[float, float], None] | None = None,
                 plots: bool = True, wall_limit: float | None = None,
                 stall: float | None = None,
                 supervisors: Sequence[str] | None = None,
                 params: Mapping[str, Any] | None = None, view: bool = False) -> RunResult:
    """Run a scenario file and write ``trace.jsonl``, ``server.log``, ``summary.json`` and plots.

    The trace is streamed while the run goes, so a failing run keeps every record up to the
    failure. A fleet scenario (``robots=``) writes the fleet's outputs instead
    (docs/fleet.md).

    Parameters
    ----------
    path : str or pathlib.Path
        The scenario file.
    out : str or pathlib.Path
        The output folder, made if missing.
    world : str, optional
        A world name or file instead of the scenario's.
    seed : int, optional
        The run's seed instead of the scenario's.
    until : float, optional
        Simulated seconds instead of the scenario's ``until``.
    progress : callable, optional
        ``progress(now, horizon)``, called as the simulated clock advances (about every 5
        simulated seconds).
    plots : bool, default True
        Whether to draw the trajectory and timeline plots.
    wall_limit, stall : float, optional
        Wall-clock seconds for :meth:`~des_robot.runtime.system.Simulation.run`: the most
        the run may take, and the longest the simulated clock may stand still.
    supervisors : sequence of str, optional
        Names of the model's supervisors to enforce, instead of the scenario's own.
    params : mapping, optional
        A scenario function's declared parameters (Python values).
    view : bool, default False
        Also write ``view.html``, the trace's replay page (docs/view.md), when the run
        ends at its horizon or goal.

    Returns
    -------
    RunResult
        The summary, the wall time, the extra report files and the output folder.

    Raises
    ------
    RunStopped
        When the run was stopped from outside (watchdog, wall clock, SIGINT, SIGTERM):
        ``trace.jsonl`` ends with an ``end`` record giving the reason, and ``server.log``
        and ``summary.json`` (with ``"stopped"``: the reason) are written; no plots.
    """
    sc = load_scenario(path, params, seed=seed)
    if sc.robots:  # a fleet (docs/fleet.md)
        from des_robot.experiments.fleet import run_fleet

        summary, wall = run_fleet(sc, out, world=world, seed=seed, until=until,
                                  progress=progress, plots=plots, wall_limit=wall_limit,
                                  stall=stall, supervisors=supervisors, view=view)
        return RunResult(summary, wall, [], Path(out))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    trace = Trace(out / "trace.jsonl")
    try:
        prep = prepare(sc, world=world, seed=seed, trace=trace, supervisors=supervisors)
    except BaseException:
        trace.close()
        raise
    horizon = sc.until if until is None else until
    tick = None if progress is None else (lambda now: progress(now, horizon))
    wall = time.perf_counter()
    try:
        prep.sim.run(horizon, progress=tick, wall_limit=wall_limit, stall=stall)
    except RunStopped as exc:
        _write_summary(out, sc.name, trace, prep, horizon, stopped=exc.reason)
        raise
    finally:
        with writing(out / "server.log"):
            (out / "server.log").write_text(server_log(trace.records), encoding="utf-8")
    wall = time.perf_counter() - wall
    summary = _write_summary(out, sc.name, trace, prep, horizon)
    if plots:
        title = f"{sc.name} in {prep.world.name} (seed {summary['seed']})"
        plot_trajectory(prep.world, trace.records,
                        [out / "trajectory.png", out / "trajectory.svg"], title=title,
                        goal=prep.goal, body=body_for(prep.model))
    if view:
        write_view(out / "view.html", trace.records, world=prep.world, models=prep.model,
                   title=f"{sc.name} in {prep.world.name} (seed {summary['seed']})")
    extra = [str(p) for report in sc.reports for p in report(prep, out)]
    return RunResult(summary, wall, extra, out)


def _write_summary(out: Path, name: str, trace: Trace, prep: Any, horizon: float, *,
                   stopped: str | None = None) -> dict[str, Any]:
    """Compute ``summary.json`` from the records, write it and return it."""
    summary = {"scenario": name,
               **summarize(trace.records, world=prep.world, body=body_for(prep.model),
                           fault_states=prep.model.fault_states),
               "until": horizon}
    if stopped is not None:
        summary["stopped"] = stopped
    with writing(out / "summary.json"):
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n",
                                          encoding="utf-8")
    return summary
