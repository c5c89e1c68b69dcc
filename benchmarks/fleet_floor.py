"""The floor under a fleet robot's cost: SimPy's own steps and the sonar kernel, measured.

Run from the repository root: ``python benchmarks/fleet_floor.py [--robots 100] [--until 30]``.

Issue 22 asks 0.2 ms of wall time per robot-second in a fleet of 100 (``sim/fleet.py``).
This prints, from one run of that fleet and measurements in the same process:

* the cost per robot-second of the run (wall s / (robots x simulated s));
* SimPy steps per robot-second (every event the environment processes, counted by wrapping
  the environment's public ``step``) and sonar firings per robot-second (calls of the
  robot's sightings hook, one per batch of firings, and the firings in them);
* a bare SimPy step's cost: a process that only yields ``env.timeout`` (the cheapest event
  there is), per step, median of 5;
* the compiled sonar kernel's cost per firing on the fleet's world: ``SonarRing.read_into``
  (walls only, no noise) on 2,000 of the run's own batches of firings (their poses and
  groups, as the run reads them: one call a batch), median of 5;
* the floor: steps x bare step + firings x sonar read, the cost of a robot whose every SimPy
  event and every firing did nothing but be scheduled and read its walls; and that floor
  against the target.

The step count is of the run as shipped: each event is an instant of the model's timing
(a firing's echo, a client's decision time, a message latency, the server's window, the
controller's delays), so merging two would change the model.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import simpy

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from des_robot.experiments.fleet import prepare_fleet  # noqa: E402
from des_robot.experiments.scenario import load_scenario  # noqa: E402
from des_robot.trace import Trace  # noqa: E402

TARGET_MS = 0.2


def bare_step(n: int = 200_000) -> float:
    """Seconds per SimPy step of a process that only yields timeouts."""
    env = simpy.Environment()

    def ticker(env: simpy.Environment):  # type: ignore[no-untyped-def]
        while True:
            yield env.timeout(1.0)

    env.process(ticker(env))
    t0 = time.perf_counter()
    env.run(until=float(n))
    return (time.perf_counter() - t0) / n


def main() -> None:
    """Run the fleet, count, measure the baselines, print the floor."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=100)
    parser.add_argument("--until", type=float, default=30.0)
    args = parser.parse_args()
    n, until = args.robots, args.until
    sc = load_scenario(ROOT / "sim" / "fleet.py", {"robots": n})
    prep = prepare_fleet(sc, trace=Trace())
    fleet = prep.fleet
    env = fleet.env
    counts = {"steps": 0, "calls": 0, "firings": 0}
    step = env.step

    def counted_step() -> None:
        counts["steps"] += 1
        step()

    env.step = counted_step  # type: ignore[method-assign]
    poses: list[list[tuple[Any, Any]]] = []
    for sim in fleet.sims:
        hook = sim.sightings

        def counted(firings, values, hook=hook):  # type: ignore[no-untyped-def]
            counts["calls"] += 1
            counts["firings"] += len(firings)
            if len(poses) < 4000:
                poses.append([(p, g) for _, p, g in firings])
            if hook is not None:
                hook(firings, values)

        sim.sightings = counted
    t0 = time.perf_counter()
    fleet.run(until)
    wall = time.perf_counter() - t0
    rs = n * until
    cost = wall / rs
    steps, firings = counts["steps"] / rs, counts["firings"] / rs
    bare = statistics.median(bare_step() for _ in range(5))
    ring, world = fleet.sims[0].ring, fleet.world
    sample = poses[:: max(1, len(poses) // 2000)][:2000]
    values = np.zeros(ring.n)
    kern = []
    for _ in range(5):
        t0 = time.perf_counter()
        for batch in sample:
            ring.read_into(world, batch, values)
        kern.append((time.perf_counter() - t0) / sum(len(b) for b in sample))
    kernel = statistics.median(kern)
    floor = steps * bare + firings * kernel
    print(f"fleet of {n}, {until:g} simulated s: {cost * 1e3:.3f} ms per robot-second "
          f"({wall:.1f} s wall)")
    print(f"  {steps:.1f} SimPy steps and {firings:.2f} sonar firings per robot-second "
          f"({counts['calls'] / rs:.2f} reading batches)")
    print(f"  bare SimPy step {bare * 1e6:.2f} us; sonar read per firing (walls, batched as "
          f"in the run) {kernel * 1e6:.2f} us")
    print(f"  floor = steps x bare step + firings x sonar read = {floor * 1e3:.3f} ms per "
          f"robot-second ({steps * bare * 1e3:.3f} + {firings * kernel * 1e3:.3f}); "
          f"the run costs {cost / floor:.1f}x its floor")
    verdict = "below" if floor < TARGET_MS * 1e-3 else "ABOVE"
    print(f"  target {TARGET_MS} ms per robot-second: the floor is {verdict} it "
          f"({floor * 1e3 / TARGET_MS:.2f}x the target); what is left for the model's own "
          f"Python: {max(0.0, TARGET_MS * 1e-3 - floor) / steps * 1e6:.2f} us per step")


if __name__ == "__main__":
    main()
