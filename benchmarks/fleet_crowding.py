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
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from des_robot.core.loader import load_file  # noqa: E402
from des_robot.experiments.scenario import load_scenario  # noqa: E402
from des_robot.studies.crowding import crowd as run_crowd  # noqa: E402
from des_robot.studies.crowding import with_at_rest  # noqa: E402


def _seeds(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def crowd(n: int, per_lab: int, seed: int, until: float, supervise: str | None = None,
          at_rest: str | None = None) -> dict[str, object]:
    """One crowded run (``des_robot.studies.crowding.crowd``): ``supervise`` names a supervisor
    of ``sim/hold_stop.py`` every robot's server enforces, ``at_rest`` collision avoidance's
    ``at_rest`` state (:func:`des_robot.collision_avoidance`)."""
    sc = load_scenario(ROOT / "sim" / "fleet.py", {"robots": n, "per_lab": per_lab, "seed": seed})
    sups = None
    if supervise is not None:
        held = load_file(ROOT / "sim" / "hold_stop.py")
        sups = [{s.name: s for s in held.SUPERVISORS}[supervise]]
    return run_crowd(with_at_rest(sc, at_rest), until, supervisors=sups)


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
