"""Fleet speed: real-time factors and cost per robot-second for N robots (docs/fleet.md).

Run from the repository root: ``python benchmarks/bench_fleet.py [--counts 1 10 100 1000]``.

For each N, ``sim/fleet.py`` with ``robots=N``: N LABMATEs with experiment 1's clients, one to
a lab, in N tiled labs joined by doorways (600 simulated s; 60 s at N >= 1000,
``--until``/``--until-big`` change them), the trace written nowhere (its records are kept in
memory, as a run keeps them for its summaries). Printed per N: the wall seconds of the
build and of the run, the real-time factor (simulated s per wall s of the run), the cost
per robot-second (wall s of the run / (N x simulated s)) and its ratio to the cost at the
smallest N above 1 (the issue's target: within 2x from 10 to 1,000), robot-robot and
robot-world contacts; at the largest N, the peak resident memory of the process.
Each N runs ``--repeat`` times (median factor).

When ``ir-sim`` is installed (``pip install -e .[bench]``), IR-SIM runs the same tiled labs
with the same number of robots (``--irsim-counts``, default 1 10 100): a diff-drive circle of
0.3 m at 0.3 m/s and 45 deg/s, a 24-beam ``lidar2d`` (0.15-10.7 m), ``collision_mode: stop``,
steps of 0.1 s, and a simple avoider (turn away from the nearest beam ahead under 0.8 m,
else go forward), through its public ``irsim.make``/``env.step``/``get_lidar_scan``; our
factor over its factor is printed. Its runs are shorter (``--irsim-until``, 60 s) since its
cost per step is what is measured.
"""

from __future__ import annotations

import argparse
import math
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from des_robot.experiments.fleet import LAB_DOORS, prepare_fleet  # noqa: E402
from des_robot.experiments.scenario import load_scenario  # noqa: E402
from des_robot.geometry import World, load_world  # noqa: E402
from des_robot.geometry.tiling import tile_origin, tiled  # noqa: E402
from des_robot.trace import Trace  # noqa: E402


def ours(n: int, until: float) -> dict[str, float]:
    """One run of ``sim/fleet.py`` with ``robots=n``: build and run seconds, contacts."""
    sc = load_scenario(ROOT / "sim" / "fleet.py", {"robots": n})
    t0 = time.perf_counter()
    prep = prepare_fleet(sc, trace=Trace())
    t1 = time.perf_counter()
    prep.fleet.run(until)
    t2 = time.perf_counter()
    world_hits = sum(1 for s in prep.fleet.sims for r in s.trace.records
                     if r["kind"] == "collision" and "other" not in r)
    return {"build": t1 - t0, "run": t2 - t1, "factor": until / (t2 - t1),
            "cost": (t2 - t1) / (n * until), "robot_robot": prep.fleet.contacts,
            "robot_world": world_hits}


def _irsim_yaml(world: World, starts: list[tuple[float, float, float]], path: Path) -> None:
    x0, y0, x1, y1 = world.bounds
    lines = ["world:", f"  height: {y1 - y0}", f"  width: {x1 - x0}", "  step_time: 0.1",
             "  sample_time: 0.1", "  offset: [0, 0]", "  collision_mode: 'stop'",
             "  control_mode: 'auto'", "", "robot:"]
    beams = 24
    for x, y, h in starts:
        lines += ["  - kinematics: {name: 'diff'}",
                  "    shape: {name: 'circle', radius: 0.3}",
                  f"    state: [{x}, {y}, {h}]",
                  "    vel_min: [-0.3, -0.785]", "    vel_max: [0.3, 0.785]",
                  "    sensors:", "      - type: 'lidar2d'", "        range_min: 0.15",
                  "        range_max: 10.7", f"        angle_range: {2 * math.pi * 23 / 24}",
                  f"        number: {beams}", "        noise: False"]
    lines += ["", "obstacle:"]
    ring = [list(c) for c in world.boundary.exterior.coords]
    lines += ["  - shape: {name: 'linestring', vertices: " + str(ring) + "}",
              "    state: [0, 0, 0]"]
    for ob in world.obstacles:
        pts = [list(c) for c in ob.polygon.exterior.coords[:-1]]
        lines += ["  - shape: {name: 'polygon', vertices: " + str(pts) + "}",
                  "    state: [0, 0, 0]"]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def irsim(n: int, until: float) -> dict[str, float] | str:
    """IR-SIM on the same tiled labs with ``n`` robots: run seconds and factor, or why not."""
    try:
        import irsim as ir
        import numpy as np
    except ImportError:
        return "not installed (pip install -e .[bench])"
    lab = load_world(ROOT / "sim" / "worlds" / "lab.json")
    world, cols = tiled(lab, n, door_y=LAB_DOORS["door_y"], door_x=LAB_DOORS["door_x"])
    start = lab.pose("start")
    starts = []
    for k in range(n):
        dx, dy = tile_origin(lab, k, cols)
        starts.append((start.x + dx, start.y + dy, start.heading))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "labs.yaml"
        _irsim_yaml(world, starts, path)
        try:
            env = ir.make(str(path), headless=True)
        except Exception as exc:  # report, do not hide, why it could not run
            return f"could not build its world: {type(exc).__name__}: {exc}"
        steps = round(until / 0.1)
        ids = list(range(n))
        t0 = time.perf_counter()
        for _ in range(steps):
            actions = []
            for i in ids:
                scan = env.get_lidar_scan(i)
                r = np.asarray(scan["ranges"])
                a = np.linspace(scan["angle_min"], scan["angle_max"], len(r))
                ahead = np.abs(a) < math.radians(50)
                near = r[ahead].min() if ahead.any() else math.inf
                if near < 0.8:
                    left = r[a > 0].mean() > r[a < 0].mean()
                    actions.append(np.array([[0.0], [0.785 if left else -0.785]]))
                else:
                    actions.append(np.array([[0.3], [0.0]]))
            env.step(actions, action_id=ids)
        t1 = time.perf_counter()
        env.end(0)
    return {"run": t1 - t0, "factor": until / (t1 - t0)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="+", default=[1, 10, 100, 1000])
    parser.add_argument("--until", type=float, default=600.0)
    parser.add_argument("--until-big", type=float, default=60.0,
                        help="simulated seconds at N >= 1000")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--irsim-counts", type=int, nargs="*", default=[1, 10, 100])
    parser.add_argument("--irsim-until", type=float, default=60.0)
    args = parser.parse_args()
    rows: dict[int, dict[str, float]] = {}
    for n in args.counts:
        until = args.until_big if n >= 1000 else args.until
        runs = [ours(n, until) for _ in range(args.repeat)]
        best = sorted(runs, key=lambda r: r["factor"])[len(runs) // 2]
        rows[n] = {**best, "until": until,
                   "factor": statistics.median(r["factor"] for r in runs)}
        print(f"N={n:5d}: {until:g} s simulated, build {best['build']:.1f} s, run "
              f"{best['run']:.1f} s: {rows[n]['factor']:,.1f}x real time, "
              f"{best['cost'] * 1e3:.3f} ms per robot-second, "
              f"{best['robot_robot']:.0f} robot-robot and {best['robot_world']:.0f} "
              f"robot-world contacts", flush=True)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
    print(f"peak resident memory of the process: {peak:,.0f} MiB (target at N=1000: "
          f"< 4096 MiB)")
    many = [n for n in rows if n > 1]
    if many:
        base = min(many)
        for n in sorted(many):
            print(f"cost per robot-second at N={n}: {rows[n]['cost'] / rows[base]['cost']:.2f}x "
                  f"that at N={base}")
    for n, target in ((100, 50.0), (1000, 1.0)):
        if n in rows:
            verdict = "met" if rows[n]["factor"] >= target else "NOT met"
            print(f"target N={n} >= {target:g}x real time: {verdict} "
                  f"({rows[n]['factor']:.2f}x)")
    for n in args.irsim_counts:
        result = irsim(n, args.irsim_until)
        if isinstance(result, str):
            print(f"IR-SIM N={n}: {result}")
            continue
        line = f"IR-SIM N={n}: {args.irsim_until:g} s in {result['run']:.1f} s: " \
               f"{result['factor']:.2f}x real time"
        if n in rows:
            line += f"; ours / IR-SIM = {rows[n]['factor'] / result['factor']:.1f}"
        print(line, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
