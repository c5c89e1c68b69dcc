"""The crowding study: one fleet run's contacts, deadlocks, stuck robots and travel (docs/fleet.md).

``benchmarks/fleet_crowding.py`` runs it over seeds with ten robots to a lab (``sim/fleet.py``),
with or without a sensor-event supervisor (``sim/hold_stop.py``) and collision avoidance's
``at_rest`` option; ``tests/test_crowding.py`` holds one seed of it.
"""

from __future__ import annotations

import collections
import dataclasses
import time
from collections.abc import Sequence
from typing import Any

from des_robot.experiments.fleet import prepare_fleet
from des_robot.experiments.recipes import collision_avoidance
from des_robot.experiments.scenario import Scenario
from des_robot.trace import Trace
from des_robot.trace.summary import cells_visited, stuck_episodes, travelled

__all__ = ["crowd", "with_at_rest"]


def with_at_rest(sc: Scenario, state: str | None) -> Scenario:
    """``sc`` with ``at_rest=state`` given to its collision-avoidance clients (``None``: as is).

    Examples
    --------
    >>> from des_robot import Scenario, collision_avoidance, navigator
    >>> sc = Scenario(name="s", model="models/labmate.py",
    ...               clients=[collision_avoidance(), navigator()])
    >>> [c.args.get("at_rest") for c in with_at_rest(sc, "FORWARD").clients]
    ['FORWARD', None]
    """
    if state is None:
        return sc
    return dataclasses.replace(sc, clients=[
        c.with_args(at_rest=state) if c.factory is collision_avoidance else c
        for c in sc.clients])


def crowd(sc: Scenario, until: float, *, supervisors: Sequence[Any] | None = None
          ) -> dict[str, Any]:
    """Run the fleet scenario ``sc`` for ``until`` s and count what the crowding study reports.

    Parameters
    ----------
    sc : Scenario
        A fleet scenario (``sim/fleet.py`` with ``robots`` and ``per_lab``).
    until : float
        Simulated seconds.
    supervisors : sequence, optional
        Supervisors every robot's server enforces instead of the scenario's.

    Returns
    -------
    dict
        ``robot_robot`` (contacts between robots, each once), ``pairs`` (distinct pairs
        that touched), ``sides`` (the two sides of each robot-robot contact),
        ``robot_world``, ``deadlocks`` (``deadlock`` records), ``disabled``, ``stuck``
        (robots with a stuck episode) and ``stuck_time`` (s), ``distance`` (m, all robots),
        ``cells`` (cells visited, summed over the robots), ``wall`` (s of the run).
    """
    if supervisors is not None:
        sc = dataclasses.replace(sc, supervisors=list(supervisors))
    prep = prepare_fleet(sc, trace=Trace())
    t0 = time.perf_counter()
    prep.fleet.run(until)
    wall = time.perf_counter() - t0
    sides: collections.Counter[str] = collections.Counter()
    world_hits = deadlocks = stuck = disabled = cells = 0
    pairs: set[tuple[str, str]] = set()
    stuck_time = distance = 0.0
    for name, sim in prep.sims.items():
        recs = sim.trace.records
        distance += travelled(recs)
        cells += cells_visited(recs)
        for r in recs:
            if r["kind"] == "collision":
                other = r.get("other")
                if other is None:
                    world_hits += 1
                elif name < other:
                    pairs.add((name, other))
                    theirs = next(q for q in prep.sims[other].trace.records
                                  if q["kind"] == "collision" and q.get("other") == name
                                  and q["t"] == r["t"])
                    sides["-".join(sorted((r["side"], theirs["side"])))] += 1
            elif r["kind"] == "deadlock":
                deadlocks += 1
            elif r["kind"] == "disabled":
                disabled += 1
        episodes = stuck_episodes(recs)
        if episodes:
            stuck += 1
            stuck_time += sum(b - a for a, b in episodes)
    return {"robot_robot": prep.fleet.contacts, "pairs": len(pairs),
            "sides": dict(sorted(sides.items())),
            "robot_world": world_hits, "deadlocks": deadlocks, "stuck": stuck,
            "disabled": disabled,
            "stuck_time": round(stuck_time, 1), "distance": round(distance, 1),
            "cells": cells, "wall": wall}
