"""Experiments 1 and 2 under sonar noise: do the issue-11 figures hold when seeds matter?

Without noise the scenarios' runs hardly depend on the seed (the readings decide almost
every turn), so ten seeds are close to one run repeated. This script runs both experiments
in both worlds over seeds 0-9 for 600 s with ``ProportionalGaussian(k)`` and
``Dropout(p)`` sonar noise, and prints the figures of issue 11's item 2 per run::

    python benchmarks/noise_study.py            # k = 0.01, p = 0.01
    python benchmarks/noise_study.py 0.02 0.05  # k, p

The measured figures are in docs/simulation.md ("Under sonar noise").
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from des_robot.experiments.scenario import load_scenario, prepare
from des_robot.geometry.sonar.noise import Dropout, ProportionalGaussian
from des_robot.trace.records import Trace
from des_robot.trace.summary import summarize

ROOT = Path(__file__).resolve().parent.parent


def main(k: float = 0.01, p: float = 0.01, seeds: range = range(10)) -> None:
    """Print one line per experiment and world: every seed's figures."""
    noise = (ProportionalGaussian(k), Dropout(p))
    print(f"sonar noise: ProportionalGaussian({k}), Dropout({p}); seeds {seeds.start}-"
          f"{seeds.stop - 1}; 600 s")
    for exp in (1, 2):
        sc = dataclasses.replace(load_scenario(ROOT / "sim" / f"experiment{exp}.py"),
                                 noise=noise)
        for world in ("lab", "hallway"):
            runs = []
            for seed in seeds:
                prep = prepare(sc, world=world, seed=seed, trace=Trace())
                prep.sim.run(600.0)
                runs.append(summarize(prep.sim.trace.records, world=prep.world))
            ymax = [r["extent"]["y"][1] if r["extent"] else None for r in runs]
            print(f"experiment {exp} {world:8s} collisions {[r['collisions'] for r in runs]} "
                  f"cells {[r['cells_visited'] for r in runs]} y_max {ymax} "
                  f"contested {[r['contested'] for r in runs]} "
                  f"stuck {[r['stuck'] for r in runs]} "
                  f"goal {sum(r['goal_reached'] for r in runs)}/{len(runs)}", flush=True)


if __name__ == "__main__":
    k = float(sys.argv[1]) if len(sys.argv) > 1 else 0.01
    p = float(sys.argv[2]) if len(sys.argv) > 2 else 0.01
    main(k, p)
