"""The paper's scheme under crowding: experiment 1 with many robots to a lab, over seeds.

Run from the repository root: ``python benchmarks/fleet_crowding.py [--robots 10 100]
[--per-lab 10] [--seeds 0-9] [--until 600]``.

Each run is ``sim/fleet.py`` with ``robots=N`` and ``per_lab`` robots in each lab (the first
at the lab's start, the others at free poses drawn with the seed). Printed per run and in
total: robot-robot contacts (each once) with the sides that touched and the number of
pairs of robots that touched (a pinned pair touches again at every command), robot-world contacts,
the collision-avoidance client's ``deadlock`` records (all sides close: the paper's
deadlock), robots counted stuck (docs/simulation.md's rule) and their stuck time.
``--supervise hold-stop`` (or ``hold-deadlock``) enforces that sensor-event supervisor of
``sim/hold_stop.py`` on every robot (issue 23). docs/fleet.md reports and explains the figures.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from des_robot import collision_avoidance  # noqa: E402
from des_robot.core.loader import load_file  # noqa: E402
from des_robot.experiments.fleet import prepare_fleet  # noqa: E402
from des_robot.experiments.scenario import load_scenario  # noqa: E402
from des_robot.trace import Trace  # noqa: E402
from des_robot.trace.summary import cells_visited, stuck_episodes, travelled  # noqa: E402


def _seeds(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def crowd(n: int, per_lab: int, seed: int, until: float, supervise: str | None = None,
          at_rest: str | None = None) -> dict[str, object]:
    """One crowded run: its contacts, deadlocks and stuck robots (``supervise``: the name of a
    supervisor of ``sim/hold_stop.py`` every robot's server enforces; ``at_rest``: collision
    avoidance's ``at_rest`` state, :func:`des_robot.collision_avoidance`)."""
    sc = load_scenario(ROOT / "sim" / "fleet.py", {"robots": n, "per_lab": per_lab, "seed": seed})
    if supervise is not None:
        held = load_file(ROOT / "sim" / "hold_stop.py")
        sup = {s.name: s for s in held.SUPERVISORS}[supervise]
        sc = dataclasses.replace(sc, supervisors=[sup])
    if at_rest is not None:
        sc = dataclasses.replace(sc, clients=[
            c.with_args(at_rest=at_rest) if c.factory is collision_avoidance else c
            for c in sc.clients])
    prep = prepare_fleet(sc, trace=Trace())
    t0 = time.perf_counter()
    prep.fleet.run(until)
    wall = time.perf_counter() - t0
    sides: collections.Counter[str] = collections.Counter()
    world_hits = deadlocks = stuck = disabled = 0
    pairs: set[tuple[str, str]] = set()
    stuck_time = distance = 0.0
    cells = 0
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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[10, 100])
    parser.add_argument("--per-lab", type=int, default=10)
    parser.add_argument("--seeds", type=_seeds, default=list(range(10)))
    parser.add_argument("--until", type=float, default=600.0)
    parser.add_argument("--supervise", choices=["hold-stop", "hold-ahead", "hold-deadlock"],
                        default=None)
    parser.add_argument("--at-rest", default=None, metavar="STATE",
                        help="collision avoidance answers STATE's rows at rest while its "
                             "look-ahead reads close (e.g. FORWARD)")
    args = parser.parse_args()
    for n in args.robots:
        total: collections.Counter[str] = collections.Counter()
        sides: collections.Counter[str] = collections.Counter()
        for seed in args.seeds:
            r = crowd(n, args.per_lab, seed, args.until, args.supervise, args.at_rest)
            for key in ("robot_robot", "pairs", "robot_world", "deadlocks", "stuck", "cells",
                        "disabled"):
                total[key] += int(r[key])  # type: ignore[call-overload]
            sides.update(r["sides"])  # type: ignore[arg-type]
            print(f"N={n} per_lab={args.per_lab} seed={seed}: {r['robot_robot']} robot-robot "
                  f"{r['sides']} between {r['pairs']} pairs, {r['robot_world']} robot-world, "
                  f"{r['deadlocks']} deadlock "
                  f"records, {r['disabled']} disabled, {r['stuck']} robots stuck "
                  f"({r['stuck_time']} s), {r['distance']} m travelled, {r['cells']} cells, "
                  f"wall {r['wall']:.1f} s", flush=True)
        print(f"N={n}, {len(args.seeds)} seeds, {args.until:g} s: {total['robot_robot']} "
              f"robot-robot contacts between {total['pairs']} pairs of robots (sides "
              f"{dict(sorted(sides.items()))}), "
              f"{total['robot_world']} robot-world, {total['deadlocks']} deadlock records, "
              f"{total['disabled']} disabled, {total['stuck']} robot-runs stuck, "
              f"{total['cells']} cells", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
