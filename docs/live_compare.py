"""Live against simulated: reaction latency and response time of one scenario, side by side.

    python docs/live_compare.py [--scenario sim/experiment1.py] [--until 120] [--speed 1]
                                [--transport mpi|local] [--out out/live-compare]

Runs the scenario in the simulator and live (``des-robot live``), reads both traces with
the same code (:mod:`des_robot.trace.metrics`), prints a Markdown table and draws
``docs/live-compare.png``. At ``--speed 1`` the live trace's times are wall-clock seconds;
at another speed they are wall seconds times the speed (so are the latencies read from them).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from des_robot.experiments.run import run_scenario
from des_robot.trace import read_trace
from des_robot.trace.distribution import distribution
from des_robot.trace.metrics import broadcast_intervals, scan_to_broadcast

HERE = Path(__file__).resolve().parent


def measures(out: Path) -> dict[str, list[float]]:
    recs = list(read_trace(out / "trace.jsonl"))
    return {"reaction latency (collision-avoidance)":
            scan_to_broadcast(recs, "collision-avoidance"),
            "response time": broadcast_intervals(recs)}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default=str(HERE.parent / "sim" / "experiment1.py"))
    p.add_argument("--until", type=float, default=120.0)
    p.add_argument("--speed", type=float, default=1.0)
    p.add_argument("--transport", default="mpi")
    p.add_argument("--out", default="out/live-compare")
    p.add_argument("--figure", default=str(HERE / "live-compare.png"))
    a = p.parse_args()
    out = Path(a.out)
    run_scenario(a.scenario, out / "sim", until=a.until, plots=False)
    live = subprocess.run([sys.executable, "-m", "des_robot.cli", "live", a.scenario,
                           "--transport", a.transport, "--until", str(a.until), "--speed",
                           str(a.speed), "--out", str(out / "live")], check=False)
    if live.returncode != 0:
        print(f"error: the live run failed (exit {live.returncode})", file=sys.stderr)
        return 1
    sim, liv = measures(out / "sim"), measures(out / "live")
    summary = json.loads((out / "live" / "summary.json").read_text())
    print("| measure (ms) | run | n | median | p90 | p99 | max |\n|---|---|---|---|---|---|---|")
    for key in sim:
        for name, m in (("simulated", sim), ("live", liv)):
            d = distribution(m[key])
            print(f"| {key} | {name} | {d['n']} | {d['median']} | {d['p90']} | {d['p99']} | "
                  f"{d['max']} |")
    print()
    print("live message latencies (wall ms):")
    for ch, st in summary["live"]["latency"].items():
        print(f"  {ch}: median {st['median']} p99 {st['p99']} max {st['max']} (n {st['n']})")
    print(f"transport one-way (ping-pong / 2): {summary['live']['transport_one_way']}")
    for name, pr in summary["live"]["processes"].items():
        print(f"  slip of {name}: {pr['slip']}  cpu {pr['cpu_seconds']} s")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, key in zip(axes, sim, strict=True):
        for name, m, style in (("simulated", sim, "-"), ("live", liv, "--")):
            xs = sorted(1000.0 * v for v in m[key])
            ys = [(i + 1) / len(xs) for i in range(len(xs))]
            ax.step(xs, ys, style, where="post", label=f"{name} (n={len(xs)})")
        ax.set_xlabel(f"{key} (ms)")
        ax.set_ylabel("fraction of events")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right")
    fig.suptitle(f"{Path(a.scenario).stem}, {a.until:g} s, live over {a.transport} at speed "
                 f"{a.speed:g} vs the simulator")
    fig.tight_layout()
    fig.savefig(a.figure, dpi=110)
    print(f"figure: {a.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
