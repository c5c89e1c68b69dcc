"""Experiments 1 and 2 under sonar noise: the figures of issue 11's item 2 over seeds.

Runs ``sim/experiment1.py`` and ``sim/experiment2.py`` (sonar noise on, as the scenarios
declare it) in both worlds over seeds, 600 s each, and prints per experiment and world:
runs with a collision, runs stuck, cells visited, contested windows (min, mean), hallway
runs short of y = 8 m and the largest offset from a passage's middle (experiment 1), goal
reached and its time (experiment 2). Options vary one figure at a time, for the tuning and
the sensitivity table of docs/simulation.md::

    python benchmarks/noise_study.py                       # seeds 0-9, the defaults
    python benchmarks/noise_study.py --seeds 500-519       # never used for tuning
    python benchmarks/noise_study.py --set ahead_angle=30  # a collision-avoidance argument
    python benchmarks/noise_study.py --nav 0.6 --window 0.03 --noise g=0.02,d=0.05
    python benchmarks/noise_study.py --hold none --exps 2  # the hold's goal-time cost

``--noise`` takes ``g=K`` (ProportionalGaussian), ``d=P`` (Dropout) and ``s=DEG/P``
(SpecularMiss beyond DEG degrees of incidence, with probability P), comma-separated;
``none`` for no noise. Runs go to ``--workers`` processes (2 by default).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from des_robot.core.sensors import ClientKind
from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario
from des_robot.geometry.sonar.noise import Dropout, ProportionalGaussian, SpecularMiss
from des_robot.trace.records import Trace
from des_robot.trace.summary import centre_offsets, summarize

ROOT = Path(__file__).resolve().parent.parent


def noise_of(spec: str) -> tuple[Any, ...]:
    """Noise models from ``g=K,d=P,s=DEG/P`` (``none``: no noise)."""
    out: list[Any] = []
    for part in spec.split(","):
        if part in ("", "none"):
            continue
        key, _, value = part.partition("=")
        if key == "g":
            out.append(ProportionalGaussian(float(value)))
        elif key == "d":
            out.append(Dropout(float(value)))
        elif key == "s":
            deg, _, p = value.partition("/")
            out.append(SpecularMiss(math.radians(float(deg)), float(p or 1.0)))
        else:
            raise SystemExit(f"error: --noise: unknown model {key!r} (g, d or s)")
    return tuple(out)


def one(job: tuple[int, str, int, dict[str, Any]]) -> dict[str, Any]:
    """One run's figures: ``(experiment, world, seed, changes)``."""
    exp, world, seed, ch = job
    sc = load_scenario(ROOT / "sim" / f"experiment{exp}.py")
    clients = []
    for c in sc.clients:
        if c.kind is ClientKind.COMMANDING_SENSOR and ch["ca"]:
            c = c.with_args(**ch["ca"])
        elif c.name == "navigator" and ch["nav"] is not None:
            c = c.with_args(period=ch["nav"])
        elif c.name == "goal-directed" and ch["goal"]:
            c = c.with_args(**ch["goal"])
        clients.append(c)
    timing = dict(sc.timing)
    if ch["window"] is not None:
        timing["server_window"] = ch["window"]
    sc = dataclasses.replace(sc, clients=clients, timing=timing,
                             noise=sc.noise if ch["noise"] is None else noise_of(ch["noise"]),
                             hold=ch["hold"] or sc.hold)
    trace = Trace()
    prep = prepare(sc, world=world, seed=seed, trace=trace)
    prep.sim.run(600.0)
    s = summarize(trace.records, fault_states=prep.model.fault_states)
    off = centre_offsets(prep.world, trace.records) if world == "hallway" else []
    return {"exp": exp, "world": world, "seed": seed, "collisions": s["collisions"],
            "cells": s["cells_visited"], "y_max": s["extent"]["y"][1] if s["extent"] else 0.0,
            "contested": s["contested"], "stuck": s["stuck"], "goal": s["goal_reached"],
            "goal_time": s["goal_time"], "offset": sum(off) / len(off) if off else None}


def lines(rows: Sequence[dict[str, Any]], exps: Sequence[int], worlds: Sequence[str]
          ) -> list[str]:
    """One line per experiment and world."""
    out = []
    for e in exps:
        for w in worlds:
            rs = [r for r in rows if r["exp"] == e and r["world"] == w]
            n = len(rs)
            con = [r["contested"] for r in rs]
            text = (f"experiment {e} {w:8s} collided {sum(r['collisions'] > 0 for r in rs)}/{n}"
                    f" stuck {sum(r['stuck'] > 0 for r in rs)}/{n}"
                    f" cells {min(r['cells'] for r in rs)}-{max(r['cells'] for r in rs)}"
                    f" contested min {min(con)} mean {sum(con) / n:.1f}")
            if e == 1 and w == "hallway":
                offs = [r["offset"] for r in rs if r["offset"] is not None]
                text += (f" short of y=8 {sum(r['y_max'] < 8 for r in rs)}/{n}"
                         f" y_max {min(r['y_max'] for r in rs):.2f}-"
                         f"{max(r['y_max'] for r in rs):.2f}"
                         f" offset mean {sum(offs) / len(offs):.2f} max {max(offs):.2f}")
            if e == 2:
                t = [r["goal_time"] for r in rs if r["goal_time"] is not None]
                text += f" goal {sum(bool(r['goal']) for r in rs)}/{n}"
                if t:
                    text += f" time {sum(t) / len(t):.0f} ({min(t):.0f}-{max(t):.0f}) s"
            out.append(text)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the study and print its lines."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-9", help="FIRST-LAST (default 0-9)")
    ap.add_argument("--exps", default="1,2")
    ap.add_argument("--worlds", default="lab,hallway")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a collision_avoidance argument (JSON value), repeatable")
    ap.add_argument("--goal", action="append", default=[], metavar="KEY=VALUE",
                    help="a goal_directed argument (JSON value), repeatable")
    ap.add_argument("--nav", type=float, help="the navigator's period (s)")
    ap.add_argument("--window", type=float, help="the server's selection window (s)")
    ap.add_argument("--noise", help="g=K,d=P,s=DEG/P or none (default: the scenarios')")
    ap.add_argument("--hold", choices=["motion", "reaction", "none"])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--runs", action="store_true", help="print every run's figures too")
    a = ap.parse_args(argv)
    first, _, last = a.seeds.partition("-")
    seeds = range(int(first), int(last or first) + 1)

    def pairs(items: list[str]) -> dict[str, Any]:
        return {k: json.loads(v) for k, _, v in (i.partition("=") for i in items)}

    ch = {"ca": pairs(a.set), "goal": pairs(a.goal), "nav": a.nav, "window": a.window,
          "noise": a.noise, "hold": a.hold}
    exps = [int(e) for e in a.exps.split(",")]
    worlds = a.worlds.split(",")
    jobs = [(e, w, s, ch) for e in exps for w in worlds for s in seeds]
    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        rows = list(pool.map(one, jobs))
    print(f"seeds {seeds.start}-{seeds.stop - 1}, 600 s; changes {json.dumps(ch)}")
    for line in lines(rows, exps, worlds):
        print(line)
    if a.runs:
        for r in rows:
            print(json.dumps(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
