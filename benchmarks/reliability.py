"""The paper's modularity claim measured: experiment 1 with a failing navigator and lossy links.

Run from the repository root: ``python benchmarks/reliability.py [--seeds 10] [--worlds lab
hallway]``. It prints the Markdown tables of ``docs/reliability.md``:

(a) Experiment 1 as the paper runs it (collision avoidance, priority 1; simple navigator,
    priority 9), over the seeds: the reference.
(b) The same, with the navigator raising at a random time (drawn per seed, uniform in
    [10, 590] s of the 600 s run) and the server told to isolate a client that raises
    (``FaultOptions(on_client_error="isolate")``): does collision avoidance keep the robot
    safe, and what is lost? And the counter-test: collision avoidance failing instead.
(c) The same as (a) with every client link losing messages (probability ``--loss``, 10 %)
    and delaying them by U(0, ``--jitter``) more (0-20 ms): collisions and what degrades;
    with the jitter alone; with the server re-broadcasting the state every
    ``--state-every`` seconds (``FaultOptions(state_every=...)``, 0.5 s); with that and
    collision avoidance waiting at most ``--reply-timeout`` (0.25 s, not 2 s) for the
    server's answer; and with the faults on the navigator's two links only, without and
    with the re-broadcast.
(d) A loss sweep (0 to 40 %, same jitter) in the first world, as the paper's clients are
    and with both mends of (c) (the re-broadcast and the short reply timeout), to see where
    it breaks.

Every run is seeded: the same command prints the same tables.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math
import random
import statistics
import sys
from collections.abc import Callable, Generator, Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import simpy  # noqa: E402

from des_robot.experiments.build import prepare  # noqa: E402
from des_robot.experiments.recipes import ClientRecipe, Frame  # noqa: E402
from des_robot.experiments.scenario import Scenario, load_scenario  # noqa: E402
from des_robot.runtime import FaultOptions  # noqa: E402
from des_robot.runtime.context import ClientContext  # noqa: E402
from des_robot.trace.records import Trace  # noqa: E402
from des_robot.trace.summary import summarize  # noqa: E402

EXPERIMENT1 = ROOT / "sim" / "experiment1.py"


def fail_time(seed: int, until: float) -> float:
    """When the navigator fails in the run of ``seed`` (seeded, uniform inside the run)."""
    return round(random.Random(f"navigator-fails:{seed}").uniform(10.0, until - 10.0), 3)


def failing(recipe: ClientRecipe, at: float) -> ClientRecipe:
    """``recipe``'s client, made to raise ``RuntimeError`` at simulated time ``at``."""

    def make(frame: Frame) -> Callable[[ClientContext], Generator[simpy.Event, Any, None]]:
        inner = recipe.make(frame)

        def process(ctx: ClientContext) -> Generator[simpy.Event, Any, None]:
            gen = inner(ctx)
            event = next(gen)
            while True:
                deadline = ctx.env.timeout(max(0.0, at - ctx.env.now))
                yield ctx.env.any_of([event, deadline])
                if ctx.env.now >= at:
                    raise RuntimeError(f"{ctx.name} failed at t={at:g} s")
                event = gen.send(event.value)

        return process

    return dataclasses.replace(recipe, make=make)


def distance_after(recs: list[dict[str, Any]], t0: float) -> float:
    """Metres the robot travelled after ``t0`` (the stretch under way then included)."""
    moves = [r for r in recs if r["kind"] == "motion"] + [recs[-1]]  # the end record last
    total = 0.0
    for a, b in itertools.pairwise(moves):
        if b["t"] <= t0:
            continue
        x, y = a["x"], a["y"]
        if a["t"] < t0:  # the stretch under way at t0: from the pose then (straight lines)
            x += a["v"] * (t0 - a["t"]) * math.cos(a["heading"])
            y += a["v"] * (t0 - a["t"]) * math.sin(a["heading"])
        total += math.hypot(b["x"] - x, b["y"] - y)
    return total


def run(sc: Scenario, world: str, seed: int) -> dict[str, Any]:
    """One run in memory; its summary plus the figures the tables need."""
    trace = Trace()
    prep = prepare(sc, world=world, seed=seed, trace=trace)
    prep.sim.run(sc.until)
    recs = trace.records
    s = summarize(recs, world=prep.world, fault_states=prep.model.fault_states)
    failed = next((r["t"] for r in recs if r["kind"] == "client_failed"), None)
    after = 0.0 if failed is None else distance_after(recs, failed)
    dropped = [r for r in recs if r["kind"] == "dropped"]
    avoid = s["clients"].get("collision-avoidance", {})
    hit = next((r["t"] for r in recs if r["kind"] == "collision"), None)
    before = sorted({f"{r['channel']} {r['message']}" for r in dropped
                     if "collision-avoidance" in r["channel"] and hit is not None
                     and hit - 3.0 <= r["t"] <= hit})
    return {**s, "failed_at": failed, "distance_after": after,
            "dropped_commands": sum(1 for r in dropped if r["message"] == "CommandMsg"),
            "dropped_broadcasts": sum(1 for r in dropped if r["message"] == "Broadcast"),
            "avoid_sent": avoid.get("sent", 0), "avoid_dropped": avoid.get("dropped", 0),
            "first_collision": hit, "dropped_before": before}


def median(values: Sequence[float]) -> float:
    return statistics.median(values) if values else math.nan


def table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def summary_row(label: str, runs: list[dict[str, Any]]) -> list[Any]:
    return [label, len(runs), sum(r["collisions"] for r in runs),
            sum(1 for r in runs if r["collisions"]),
            f"{min(r['min_clearance'] for r in runs):.3f}",
            f"{median([r['distance'] for r in runs]):.1f}",
            f"{median([r['selections'] for r in runs]):.0f}",
            sum(r["deadlocks"] for r in runs)]


SUMMARY = ["runs", "what", "collisions", "runs with a collision", "min clearance (m)",
           "median distance (m)", "median selections", "deadlocks"]


def main() -> int:
    """Run the studies and print their tables."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--worlds", nargs="+", default=["lab", "hallway"])
    parser.add_argument("--loss", type=float, default=0.1)
    parser.add_argument("--jitter", type=float, default=0.02)
    parser.add_argument("--state-every", type=float, default=0.5)
    parser.add_argument("--reply-timeout", type=float, default=0.25)
    parser.add_argument("--no-sweep", action="store_true", help="skip the loss sweep (d)")
    args = parser.parse_args()
    base = load_scenario(EXPERIMENT1)
    seeds = range(args.seeds)
    rows, fail_rows, loss_rows = [], [], []
    for world in args.worlds:
        plain = [run(base, world, s) for s in seeds]
        rows.append(summary_row(f"{world}: experiment 1", plain))
        fails = []
        for s in seeds:
            at = fail_time(s, base.until)
            clients = [failing(c, at) if c.name == "navigator" else c for c in base.clients]
            sc = dataclasses.replace(base, clients=clients,
                                     faults=FaultOptions(on_client_error="isolate"))
            r = run(sc, world, s)
            fails.append(r)
            fail_rows.append([world, s, r["failed_at"], r["collisions"],
                              f"{r['min_clearance']:.3f}", f"{r['distance']:.1f}",
                              f"{r['distance_after']:.2f}", r["final_state"]])
        rows.append(summary_row(f"{world}: navigator fails, isolated", fails))
        avoid_fails = []
        for s in seeds:  # the counter-test: the safety client itself fails
            at = fail_time(s, base.until)
            clients = [failing(c, at) if c.name == "collision-avoidance" else c
                       for c in base.clients]
            avoid_fails.append(run(dataclasses.replace(
                base, clients=clients, faults=FaultOptions(on_client_error="isolate")),
                world, s))
        rows.append(summary_row(f"{world}: collision avoidance fails, isolated", avoid_fails))
        jittery = dataclasses.replace(base, faults=FaultOptions(jitter=args.jitter))
        rows.append(summary_row(f"{world}: 0-{args.jitter * 1e3:g} ms jitter",
                                [run(jittery, world, s) for s in seeds]))
        lossy = dataclasses.replace(base, faults=FaultOptions(loss=args.loss,
                                                              jitter=args.jitter))
        lost = [run(lossy, world, s) for s in seeds]
        rows.append(summary_row(f"{world}: {args.loss:.0%} loss, 0-{args.jitter * 1e3:g} ms "
                                f"jitter", lost))
        beat = dataclasses.replace(base, faults=FaultOptions(
            loss=args.loss, jitter=args.jitter, state_every=args.state_every))
        rows.append(summary_row(f"{world}: the same, state re-broadcast every "
                                f"{args.state_every:g} s", [run(beat, world, s) for s in seeds]))
        quick = dataclasses.replace(beat, clients=[
            c.with_args(reply_timeout=args.reply_timeout)
            if c.name == "collision-avoidance" else c for c in base.clients])
        rows.append(summary_row(f"{world}: the same, and avoidance waits at most "
                                f"{args.reply_timeout:g} s for an answer",
                                [run(quick, world, s) for s in seeds]))
        pair = (args.loss, args.jitter)
        nav = dataclasses.replace(base, faults=FaultOptions(channels={
            "navigator->server": pair, "server->navigator": pair}))
        rows.append(summary_row(f"{world}: {args.loss:.0%} loss, 0-{args.jitter * 1e3:g} ms "
                                f"jitter on the navigator's links only",
                                [run(nav, world, s) for s in seeds]))
        nav_beat = dataclasses.replace(nav, faults=dataclasses.replace(
            nav.faults, state_every=args.state_every))
        rows.append(summary_row(f"{world}: the same, state re-broadcast every "
                                f"{args.state_every:g} s",
                                [run(nav_beat, world, s) for s in seeds]))
        for s, r in zip(seeds, lost, strict=True):
            hit = r["first_collision"]
            loss_rows.append([world, s, r["collisions"], f"{r['min_clearance']:.3f}",
                              f"{r['distance']:.1f}", r["selections"], r["avoid_sent"],
                              r["avoid_dropped"], r["dropped_broadcasts"],
                              "-" if hit is None else f"{hit:.1f}",
                              ", ".join(r["dropped_before"]) or "-"])
    print(f"## Summary over seeds 0-{args.seeds - 1}\n")
    print(table(["runs", "n", *SUMMARY[2:]], rows))
    print("\n## (b) navigator fails at a random time, isolated\n")
    print(table(["world", "seed", "fails (client_failed) at (s)", "collisions",
                 "min clearance (m)", "distance (m)", "distance after the failure (m)",
                 "final state"], fail_rows))
    print(f"\n## (c) {args.loss:.0%} loss and 0-{args.jitter * 1e3:g} ms jitter on every "
          f"client link\n")
    print(table(["world", "seed", "collisions", "min clearance (m)", "distance (m)",
                 "selections", "avoidance commands sent", "of them dropped",
                 "broadcasts dropped", "first collision (s)",
                 "dropped on avoidance links in the 3 s before it"], loss_rows))
    if not args.no_sweep:
        world = args.worlds[0]
        sweep = []
        mended = [c.with_args(reply_timeout=args.reply_timeout)
                  if c.name == "collision-avoidance" else c for c in base.clients]
        for mend in (False, True):
            for loss in (0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.4):
                sc = dataclasses.replace(base, faults=FaultOptions(
                    loss=loss, jitter=args.jitter,
                    state_every=args.state_every if mend else None),
                    clients=mended if mend else base.clients)
                label = f"{world}: {loss:.0%} loss" + (
                    f", state every {args.state_every:g} s, reply timeout "
                    f"{args.reply_timeout:g} s" if mend else "")
                sweep.append(summary_row(label, [run(sc, world, s) for s in seeds]))
        print(f"\n## (d) loss sweep in {world}, 0-{args.jitter * 1e3:g} ms jitter\n")
        print(table(["runs", "n", *SUMMARY[2:]], sweep))
    return 0


if __name__ == "__main__":
    sys.exit(main())
