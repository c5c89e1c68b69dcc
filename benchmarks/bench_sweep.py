"""Sweep throughput: runs per wall second with 2 local worker processes against 1.

Run from the repository root: ``python benchmarks/bench_sweep.py [--repeat 3] [--until 120]``.

The same grid (the timing study's two schemes at 8, 24 and 48 transducers, 2 replications:
12 runs) is swept into a fresh folder with ``workers=1`` and with ``workers=2``, alternately,
``--repeat`` times each. Each sweep's throughput is its runs over its wall time, pool start-up
included; the script prints the median of each and their ratio (the issue's target on a
2-core machine: >= 1.8x).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from des_robot.studies.timing.grid import Grid  # noqa: E402
from des_robot.studies.timing.sweep import sweep  # noqa: E402


def throughput(grid: Grid, workers: int) -> float:
    """Runs per wall second of one sweep of ``grid`` into an empty folder."""
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        result = sweep(grid, Path(tmp), workers=workers)
        wall = time.perf_counter() - t0
    assert result.ran == len(grid.specs()), result.ran
    return result.ran / wall


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--until", type=float, default=120.0)
    args = parser.parse_args()
    grid = Grid(ROOT / "sim" / "timing.py",
                {"scheme": ["centralized", "distributed"], "sensors": [8, 24, 48],
                 "processors": [2]}, 2, args.until)
    one: list[float] = []
    two: list[float] = []
    for _ in range(args.repeat):
        one.append(throughput(grid, 1))
        two.append(throughput(grid, 2))
    m1, m2 = statistics.median(one), statistics.median(two)
    print(f"{len(grid.specs())} runs of {args.until:g} simulated s, {os.cpu_count()} CPUs, "
          f"median of {args.repeat}")
    print(f"  1 worker : {m1:6.2f} runs/s  ({', '.join(f'{x:.2f}' for x in one)})")
    print(f"  2 workers: {m2:6.2f} runs/s  ({', '.join(f'{x:.2f}' for x in two)})")
    print(f"  ratio 2/1: {m2 / m1:.2f}x (target >= 1.8x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
