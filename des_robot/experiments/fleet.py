"""Fleet scenarios: build every robot of a scenario's ``robots`` on one environment, run, write.

A fleet run writes into its output folder ``trace.jsonl`` (every robot's records, each naming
its robot, in the order they happen), ``summary.json`` (the fleet's totals and one summary
per robot), ``trajectory.png``/``.svg`` (every path) and, per robot, ``robots/<name>/``
holding its ``server.log`` and ``summary.json``. docs/fleet.md describes them.
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import simpy

from des_robot.core.model import Model
from des_robot.errors import DesRobotError, ModelLoadError, RunStopped, one_line
from des_robot.experiments.build import build_simulation
from des_robot.experiments.resolve import Overrides, Resolved, resolve, robot_seed
from des_robot.experiments.scenario import Member, Scenario, _shown
from des_robot.geometry import Pose, World, footprint, random_free_poses
from des_robot.geometry.robot import body_for
from des_robot.geometry.tiling import tile_origin, tiled
from des_robot.runtime.fleet import Fleet, stopped_unbuilt
from des_robot.runtime.system import Simulation
from des_robot.runtime.watchdog import StopSignal
from des_robot.trace import kinds
from des_robot.trace.fleet import fleet_summary, plot_fleet
from des_robot.trace.records import RobotTrace, Trace, read_trace
from des_robot.trace.summary import server_log, summarize
from des_robot.trace.view import write_view

__all__ = ["PreparedFleet", "lab_fleet", "prepare_fleet", "robot_seed", "run_fleet"]


@dataclass(frozen=True)
class PreparedFleet:
    """A fleet scenario made concrete: the world, the fleet and each robot's model."""

    scenario: Scenario
    world: World
    fleet: Fleet
    models: dict[str, Model]
    goals: dict[str, tuple[float, float] | None]
    run: Resolved | None = None
    """The resolved scenario the robots were built from."""

    @property
    def sims(self) -> dict[str, Simulation]:
        """Each robot's simulation, by name."""
        return dict(zip(self.fleet.names, self.fleet.sims, strict=True))


def prepare_fleet(sc: Scenario, *, world: str | None = None, seed: int | None = None,
                  trace: Trace | None = None,
                  supervisors: Sequence[str] | None = None) -> PreparedFleet:
    """Resolve every robot of ``sc.robots`` and build them on one environment (not run).

    Raises
    ------
    ModelLoadError
        Naming the scenario file (and the robot) when a robot cannot be built.
    """
    prep = _fleet_of(sc, world=world, seed=seed, trace=trace, supervisors=supervisors)
    _build_robots(prep)
    return prep


def _fleet_of(sc: Scenario, *, world: str | None, seed: int | None, trace: Trace | None,
              supervisors: Sequence[str] | None) -> PreparedFleet:
    """The resolved scenario and its fleet, with no robot built yet (:func:`_build_robots`)."""
    run = resolve(sc, Overrides(world=world, supervisors=supervisors), seed=seed)
    fleet = Fleet(run.world, env=simpy.Environment(), trace=trace or Trace())
    if sc.scripts and not run.world.movers:
        raise ModelLoadError(f"{_shown(sc.source) if sc.source else sc.name}: the scenario "
                             f"has {len(sc.scripts)} "
                             f"mover script(s) but world {run.world.name!r} has no movers")
    fleet.scripts.extend(sc.scripts)
    return PreparedFleet(sc, run.world, fleet, {}, {}, run)


def _build_robots(prep: PreparedFleet) -> None:
    """Build each resolved robot on the fleet's environment and add it to the fleet."""
    sc, fleet = prep.scenario, prep.fleet
    assert prep.run is not None
    for robot in prep.run.robots:
        name = str(robot.name)
        trace = RobotTrace(name, fleet.trace)
        try:
            sim = build_simulation(prep.run, robot, trace=trace, env=fleet.env)
            fleet.add(name, sim)
        except (StopSignal, KeyboardInterrupt) as exc:
            if trace.records:  # stopped half built: its records end too
                reason = exc.reason if isinstance(exc, StopSignal) else "SIGINT"
                trace.emit(fleet.env.now, kinds.END, reason=reason)
            raise
        except ModelLoadError:
            raise
        except (DesRobotError, ValueError, TypeError) as exc:
            raise _named(sc, name, exc) from exc
        prep.models[name] = robot.model
        prep.goals[name] = robot.goal


def _named(sc: Scenario, robot: str | None, exc: BaseException) -> BaseException:
    text = one_line(exc)
    where = _shown(sc.source) if sc.source is not None else f"scenario {sc.name}"
    return ModelLoadError(f"{where}: {text}")


def run_fleet(sc: Scenario, out: str | Path, *, world: str | None = None,
              seed: int | None = None, until: float | None = None,
              progress: Callable[[float, float], None] | None = None, plots: bool = True,
              wall_limit: float | None = None, stall: float | None = None,
              supervisors: Sequence[str] | None = None,
              view: bool = False) -> tuple[dict[str, Any], float]:
    """Run a fleet scenario and write its outputs; return (the fleet summary, wall seconds).

    ``view`` also writes ``view.html``, the trace's replay page (docs/view.md), from the
    world and models the robots were built from, for a run that finished.

    A run that does not finish (stopped from outside, during the build too, or failed: a
    client that raises, a full disk) still writes ``summary.json`` with ``stopped`` (the
    reason, or ``"error"``) and ``why`` (one line); its trace ends with ``end`` records
    when it was stopped; no plots are drawn for it (old ones are removed).

    Raises
    ------
    RunStopped
        When the run (or the build of its robots) was stopped from outside.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    shared = Trace(out / "trace.jsonl")
    horizon = sc.until if until is None else until
    prep: PreparedFleet | None = None
    try:
        prep = _fleet_of(sc, world=world, seed=seed, trace=shared, supervisors=supervisors)
        _build_robots(prep)
    except (StopSignal, KeyboardInterrupt) as exc:
        if prep is not None:
            error = prep.fleet.stopped(exc)
            write_fleet_outputs(prep, out, horizon, stopped=error.reason, why=str(error),
                                plots=False)
        else:  # stopped while resolving: no world, no robot yet
            error = stopped_unbuilt(shared, 0.0, exc)
            _write_json(out / "summary.json", {
                "scenario": sc.name, "robots": 0, "simulated_time": 0.0, "until": horizon,
                "stopped": error.reason, "why": str(error)})
            _remove_plots(out)
        shared.close()
        raise error from None
    except BaseException:
        shared.close()
        raise
    tick = None if progress is None else (lambda now: progress(now, horizon))
    wall = time.perf_counter()
    stopped: str | None = None
    why = ""
    try:
        prep.fleet.run(horizon, progress=tick, wall_limit=wall_limit, stall=stall)
    except RunStopped as exc:
        stopped, why = exc.reason, str(exc)
        raise
    except BaseException as exc:
        stopped, why = "error", one_line(exc)
        raise
    finally:
        wall = time.perf_counter() - wall
        if stopped is None:
            summary = write_fleet_outputs(prep, out, horizon, plots=plots)
            if view:
                write_view(out / "view.html", read_trace(out / "trace.jsonl"),
                           world=prep.world, models=prep.models,
                           title=f"{sc.name}: {len(prep.models)} robots in {prep.world.name}")
        else:  # the run's own error is the one to report, even if the disk is full
            with contextlib.suppress(OSError):
                write_fleet_outputs(prep, out, horizon, stopped=stopped, why=why,
                                    plots=False)
    return summary, wall


def _write_json(path: Path, data: dict[str, Any]) -> None:
    path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")


PLOTS = ("trajectory.png", "trajectory.svg")
"""The fleet's plots, drawn only for a run that finished."""


def _remove_plots(out: Path) -> None:
    """Remove an earlier run's plots: a stopped run's folder must not look finished."""
    for name in PLOTS:
        (out / name).unlink(missing_ok=True)


def write_fleet_outputs(prep: PreparedFleet, out: Path, horizon: float, *,
                        stopped: str | None = None, why: str = "",
                        plots: bool = True) -> dict[str, Any]:
    """``summary.json``, ``robots/<name>/{server.log,summary.json}`` and the plot.

    ``stopped`` (why the run did not finish: a stop reason or ``"error"``) and ``why`` (one
    line) go into ``summary.json``; a stopped run's summary gets no plot, and an earlier
    run's plots are removed.
    """
    per_robot: dict[str, dict[str, Any]] = {}
    records: dict[str, list[dict[str, Any]]] = {}
    for name, sim in prep.sims.items():
        recs = sim.trace.records
        records[name] = recs
        s = {"robot": name, "model": prep.models[name].name,
             **summarize(recs, body=body_for(prep.models[name]),
                         fault_states=prep.models[name].fault_states),
             "until": horizon}
        s["robot_robot"] = sum(1 for r in recs if r["kind"] == "collision" and "other" in r)
        s["robot_world"] = sum(1 for r in recs if r["kind"] == "collision"
                               and "other" not in r)
        per_robot[name] = s
        folder = out / "robots" / name
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "server.log").write_text(server_log(recs), encoding="utf-8")
        (folder / "summary.json").write_text(json.dumps(s, indent=2) + "\n",
                                             encoding="utf-8")
    total = {"scenario": prep.scenario.name, "world": prep.world.name,
             "seed": next(iter(per_robot.values()))["seed"] if per_robot else None,
             "simulated_time": prep.fleet.env.now, "until": horizon,
             **fleet_summary(per_robot, records),
             "disabled": sum(s["disabled"] for s in per_robot.values()),
             "per_robot": {n: {k: s[k] for k in ("distance", "robot_robot", "robot_world",
                                                   "stuck_time", "selections", "disabled",
                                                   "all_disabled")}
                           for n, s in per_robot.items()}}
    if stopped is not None:
        total["stopped"] = stopped
        total["why"] = why
    _write_json(out / "summary.json", total)
    if stopped is not None:
        _remove_plots(out)
    elif plots:
        plot_fleet(prep.world, records, [out / name for name in PLOTS],
                   title=f"{prep.scenario.name}: {len(records)} robots in "
                         f"{prep.world.name} (seed {total['seed']})")
    return total


LAB_DOORS = {"door_y": (4.5, 5.7), "door_x": (8.6, 9.8)}
"""Where the lab's walls can have a doorway (no furniture in the way, sim/worlds/lab.json)."""


START_CLEARANCE = 0.5
"""Metres between a drawn start's footprint and the lab's furniture and walls: a robot
started a centimetre from a table creeps into it (collision avoidance stops it, the
navigator starts it again, a few millimetres each time), which is the start's fault, not
the crowd's."""


START_DRAWS = 2000
"""Draws in a row that may find no room for a lab's next robot before :func:`lab_fleet`
gives up, saying how many fit (a crowded lab's tenth robot takes about a hundred; each
draw takes a millisecond or two)."""


def lab_fleet(lab: World, robots: int, *, per_lab: int = 1, seed: int = 0
              ) -> tuple[World, list[Member]]:
    """Tiled labs for ``robots`` robots, ``per_lab`` to a lab, and their members.

    The first robot of each lab starts at the lab's ``start`` pose; the others at poses of
    their lab drawn with ``seed`` (heading drawn too) whose footprints are at least
    :data:`START_CLEARANCE` from the furniture and walls and whose centres are more than
    two radii and 0.2 m from every other robot's.

    Raises
    ------
    ValueError
        If ``robots`` or ``per_lab`` is below 1, or a lab has no room for ``per_lab``
        robots: :data:`START_DRAWS` draws in a row found none for the next one (the message
        says how many fit).
    """
    if robots < 1 or per_lab < 1:
        raise ValueError(f"robots and per_lab must be >= 1, got {robots!r}, {per_lab!r}")
    labs = math.ceil(robots / per_lab)
    world, cols = tiled(lab, labs, door_y=LAB_DOORS["door_y"], door_x=LAB_DOORS["door_x"],
                        name=f"labs-x{labs}")
    rng = np.random.default_rng(seed)
    body_r = 0.54
    members: list[Member] = []
    for k in range(labs):
        dx, dy = tile_origin(lab, k, cols)
        poses: list[Pose] = []
        first = lab.pose("start")
        poses.append(first)
        want = min(per_lab, robots - k * per_lab)
        misses = 0
        while len(poses) < want:
            if misses >= START_DRAWS:
                raise ValueError(
                    f"per_lab={per_lab}: only {len(poses)} robots fit in lab {k} of "
                    f"{lab.name!r} ({START_CLEARANCE:g} m from its furniture and walls, "
                    f"centres {2 * body_r + 0.2:g} m apart): {START_DRAWS} draws in a row "
                    f"found no room for another; use per_lab <= {len(poses)}")
            cand = random_free_poses(lab, 1, rng)[0]
            apart = all(math.hypot(cand.x - p.x, cand.y - p.y) > 2 * body_r + 0.2
                        for p in poses)
            if apart and lab.clearance(footprint(cand)) >= START_CLEARANCE:
                poses.append(cand)
                misses = 0
            else:
                misses += 1
        for n, p in enumerate(poses):
            members.append(Member(f"r{k * per_lab + n:04d}",
                                  (p.x + dx, p.y + dy, math.degrees(p.heading))))
    return world, members

