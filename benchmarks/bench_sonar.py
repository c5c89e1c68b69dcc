"""Sonar scan speed: the ring's kernels against the plain-shapely reference, same poses, same run.

Run from the repository root: ``python benchmarks/bench_sonar.py [--poses 200] [--seed 1]``.
For each world, every pose is scanned ``--repeat`` times with the kernel in use (compiled with
Numba where installed, see ``des_robot.geometry.sonar.cone_jit``), the same with the
vectorised numpy kernel, and ``--repeat-reference`` times with the shapely reference
(timing a block amortises the timer); the figure per pose is the block time over the
repeats, and the medians over poses are printed, with the ratios to the reference and the
largest disagreement with it.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from des_robot.geometry import (  # noqa: E402
    SonarRing,
    cone_jit,
    load_world,
    random_free_poses,
    ranges_reference,
)


def per_call(fn, args: tuple, repeat: int) -> float:
    start = time.perf_counter()
    for _ in range(repeat):
        fn(*args)
    return (time.perf_counter() - start) / repeat


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=200)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=20, help="vectorised scans per pose")
    parser.add_argument("--repeat-reference", type=int, default=2, help="reference scans per pose")
    args = parser.parse_args()

    ring = SonarRing()
    kernels = cone_jit.compiled()
    print(f"{ring.n} transducers, theta = {ring.theta_deg:g} deg, y_max = {ring.y_max} m; "
          f"{args.poses} random free poses per world (seed {args.seed}); medians over poses; "
          f"kernel in use: {cone_jit.backend()}")
    print(f"{'world':<9} {'segments':>8} {'in use':>10} {'numpy':>10} {'reference':>10} "
          f"{'ratio':>7} {'numpy ratio':>11} {'max |diff| (m)':>15}")
    ok = True
    for name in ("lab", "hallway"):
        world = load_world(name, ROOT / "sim" / "worlds")
        poses = random_free_poses(world, args.poses, np.random.default_rng(args.seed))
        ring.ranges(world, poses[0])  # load the kernel and build the per-world table first
        fast_t, numpy_t, slow_t, worst = [], [], [], 0.0
        for pose in poses:
            fast_t.append(per_call(ring.ranges, (world, pose), args.repeat))
            cone_jit._STATE["kernels"] = None  # the numpy kernel, for this block only
            numpy_t.append(per_call(ring.ranges, (world, pose), args.repeat))
            cone_jit._STATE["kernels"] = kernels
            slow_t.append(per_call(ranges_reference, (world, pose, ring), args.repeat_reference))
            diff = np.abs(ring.ranges(world, pose) - ranges_reference(world, pose, ring)).max()
            worst = max(worst, float(diff))
        fast, vec, slow = (statistics.median(t) for t in (fast_t, numpy_t, slow_t))
        ratio = slow / fast
        ok &= ratio >= 20 and worst < 1e-9
        print(f"{name:<9} {len(world.segments):>8} {fast * 1e6:>7.1f} us {vec * 1e6:>7.1f} us "
              f"{slow * 1e6:>7.0f} us {ratio:>6.1f}x {slow / vec:>10.1f}x {worst:>15.2e}")
    print("targets (ratio >= 20x, max diff < 1e-9 m):", "met" if ok else "NOT met")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
