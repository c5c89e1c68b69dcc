"""The report's results over seeds and its ablations: experiments 1 and 2 over ten seeds.

:func:`seed_entries` runs every experiment in both worlds over seeds 0-9, and the ablations
of :func:`des_robot.experiments.seeds.ablation` over the same seeds, and returns the report's
entries: one table per experiment and world (mean, minimum and maximum of each figure,
beside the seed-0 trajectory that :func:`des_robot.paper.entries.run_entries` draws), then
one small table per ablation. Every caption is written from the numbers, failures included.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from des_robot.experiments.seeds import run_many, spread
from des_robot.paper.arbitration import wins_markdown
from des_robot.paper.entries import Entry
from des_robot.paper.inputs import input_file

__all__ = ["SEEDS", "seed_entries"]

SEEDS = tuple(range(10))
"""The seeds of the report's tables (the free figures were tuned on seeds 100-139)."""
WORLDS = ("lab", "hallway")
RUNS = [("Figure 17", "experiment1", "lab"), ("Figure 18", "experiment1", "hallway"),
        ("Figure 19", "experiment2", "lab"), ("Figure 19 (hallway)", "experiment2", "hallway")]
ABLATION_RUNS = [("experiment2", "equal-priorities"), ("experiment2", "no-hold"),
                 ("experiment2", "reaction-hold"), ("experiment2", "no-avoidance"),
                 ("experiment1", "printed-table"), ("experiment2", "printed-table")]
ROWS = [("collisions", "collisions", "{:.1f}"), ("goal_time", "time to goal (s)", "{:.0f}"),
        ("cells_visited", "0.5 m cells visited", "{:.0f}"),
        ("y_max", "largest y of the centre (m)", "{:.1f}"),
        ("centre_offset", "offset from a passage's middle on straight runs (m)", "{:.2f}"),
        ("contested", "contested windows (two commands or more)", "{:.1f}"),
        ("held_windows", "windows held off by a running motion", "{:.0f}"),
        ("stuck", "stuck episodes (120 s in a 2 m box)", "{:.1f}"),
        ("stuck_time", "time stuck (s)", "{:.0f}"), ("distance", "distance (m)", "{:.0f}")]


def _table(rows: Sequence[Mapping[str, Any]]) -> str:
    out = ["| figure | mean | min | max |", "|---|---|---|---|"]
    reached = sum(bool(r["goal_reached"]) for r in rows)
    out.append(f"| goal reached | {reached} of {len(rows)} | | |")
    for key, label, fmt in ROWS:
        s = spread(rows, key)
        if s is None:
            out.append(f"| {label} | - | - | - |")
        else:
            out.append(f"| {label} | " + " | ".join(fmt.format(v) for v in s) + " |")
    return "\n".join(out) + "\n"


def _counts(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    n = len(rows)
    times = [r["goal_time"] for r in rows if r["goal_time"] is not None]
    return {"n": n, "collided": sum(r["collisions"] > 0 for r in rows),
            "reached": sum(bool(r["goal_reached"]) for r in rows),
            "time": (f"{sum(times) / len(times):.0f} ({min(times):.0f}-{max(times):.0f})"
                     if times else "-"),
            "cells": sum(r["cells_visited"] for r in rows) / n,
            "contested": sum(r["contested"] for r in rows) / n,
            "held": sum(r["held_windows"] for r in rows) / n,
            "stuck": sum(r["stuck"] > 0 for r in rows)}


def _ablation_table(cases: Sequence[tuple[str, str, Sequence[Mapping[str, Any]]]]) -> str:
    out = ["| variant | world | runs with a collision | goal reached | time to goal, mean "
           "(min-max) s | cells visited | contested windows | held windows | runs stuck |",
           "|---|---|---|---|---|---|---|---|---|"]
    for label, world, rows in cases:
        c = _counts(rows)
        out.append(f"| {label} | {world} | {c['collided']} of {c['n']} | {c['reached']} of "
                   f"{c['n']} | {c['time']} | {c['cells']:.0f} | {c['contested']:.1f} | "
                   f"{c['held']:.0f} | {c['stuck']} |")
    return "\n".join(out) + "\n"


def _noise(name: str) -> str:
    """How the scenario's sonar noise reads in a caption."""
    from des_robot.experiments.scenario import load_scenario

    models = load_scenario(input_file("sim", f"{name}.py")).noise
    return ("with " + " and ".join(repr(m) for m in models)) if models else "without noise"


def _clients(name: str) -> list[str]:
    """The names of the scenario's clients, in its order."""
    from des_robot.experiments.scenario import load_scenario

    return [c.name for c in load_scenario(input_file("sim", f"{name}.py")).clients]


def _say(counts: dict[str, Any], world: str) -> str:
    return (f"in the {world} {counts['collided']} of {counts['n']} runs collide and "
            f"{counts['reached']} reach the goal")


def seed_entries(progress: Callable[[str], None] = lambda step: None, *,
                 seeds: Sequence[int] = SEEDS, workers: int | None = None,
                 trajectory_seed: int = 0) -> list[Entry]:
    """The results over ``seeds`` and the ablations, as report entries.

    The runs go to ``workers`` processes (default: up to two, as the CPUs allow). The
    trajectories shown are those :func:`~des_robot.paper.entries.run_entries` drew, of
    ``trajectory_seed``.
    """
    if workers is None:
        workers = min(2, os.cpu_count() or 1)
    jobs: list[tuple[Any, str, int, str | None]] = []
    keys: list[tuple[str, str, str]] = []
    for _, name, world in RUNS:
        jobs += [(input_file("sim", f"{name}.py"), world, s, None) for s in seeds]
        keys += [(name, world, "paper")] * len(seeds)
    for name, variant in ABLATION_RUNS:
        for world in WORLDS:
            jobs += [(input_file("sim", f"{name}.py"), world, s, variant) for s in seeds]
            keys += [(name, world, variant)] * len(seeds)
    progress(f"experiments 1 and 2 over {len(seeds)} seeds and their ablations "
             f"({len(jobs)} runs)")
    results = run_many(jobs, workers=workers)
    by: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for key, row in zip(keys, results, strict=True):
        by.setdefault(key, []).append(row)
    span = f"seeds {seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else f"seed {seeds[0]}"
    entries = []
    for fig, name, world in RUNS:
        rows = by[(name, world, "paper")]
        c = _counts(rows)
        stuck = sum(r["stuck"] > 0 for r in rows)
        failed = []
        if c["collided"]:
            failed.append(f"{c['collided']} of {c['n']} runs collided")
        if name == "experiment2" and c["reached"] < c["n"]:
            failed.append(f"{c['n'] - c['reached']} of {c['n']} runs did not reach the goal "
                          f"in 600 s")
        if stuck:
            failed.append(f"{stuck} of {c['n']} runs were stuck (a stuck record) at some "
                          f"point")
        if name == "experiment1":
            few = [r["seed"] for r in rows if r["contested"] < 3]
            if few:
                failed.append(f"{len(few)} of {c['n']} runs had fewer than 3 contested "
                              f"windows (seed{'s' if len(few) > 1 else ''} "
                              f"{', '.join(map(str, few))})")
            if world == "lab":
                low = [r["seed"] for r in rows if r["cells_visited"] < 80]
                if low:
                    failed.append(f"{len(low)} of {c['n']} runs visited fewer than 80 cells")
            else:
                short = [r["seed"] for r in rows if (r["y_max"] or 0.0) < 8.0]
                if short:
                    failed.append(f"{len(short)} of {c['n']} runs never reached the second "
                                  f"leg (y >= 8 m)")
        entries.append(Entry(
            f"{fig} over {len(rows)} seeds: {name} in the {world}", "Section 5.4",
            f"The figures of {name} in the {world} over {span}, 600 simulated s each (a run "
            f"ends early at the goal), the sonar read {_noise(name)}; the trajectory is seed "
            f"{trajectory_seed}'s. "
            + ("What failed: " + "; ".join(failed) + "." if failed else
               "No run collided or got stuck" + (" and every run reached the goal."
                                                  if name == "experiment2" else
                                                  "; every run met the issue's travel and "
                                                  "arbitration targets."))
            + " Contested windows held two commands or more; held windows are those where "
            "the server cleared a lower-priority command because a higher-priority motion "
            "was running (docs/simulation.md). Below the figures: in how many windows each "
            "client beat each other one, summed over the seeds (by selection, + by the hold; "
            "docs/ablations.md).",
            images=[f"{name}-{world}/trajectory.png"],
            markdown=_table(rows) + "\n" + wins_markdown(rows, _clients(name))))
    e2 = {w: by[("experiment2", w, "paper")] for w in WORLDS}
    cases = [("priorities 1, 5, 9, held while a motion runs (the paper's)", w, e2[w])
             for w in WORLDS]
    cases += [("all at priority 5", w, by[("experiment2", w, "equal-priorities")])
              for w in WORLDS]
    cases += [("priorities 1, 5, 9, nothing held", w, by[("experiment2", w, "no-hold")])
              for w in WORLDS]
    cases += [("priorities 1, 5, 9, only collision avoidance's motions held", w,
               by[("experiment2", w, "reaction-hold")]) for w in WORLDS]
    eq = {w: _counts(by[("experiment2", w, "equal-priorities")]) for w in WORLDS}
    nh = {w: _counts(by[("experiment2", w, "no-hold")]) for w in WORLDS}
    rh = {w: _counts(by[("experiment2", w, "reaction-hold")]) for w in WORLDS}
    entries.append(Entry(
        "Ablation: the priority order", "Section 5.3",
        f"Experiment 2 over {span} with the paper's priorities against every client at "
        f"priority 5 (ties drawn by the seeded generator; nothing outranks a running "
        f"motion) and against the paper's order with nothing held (a later command of any "
        f"priority replaces the running one). With equal priorities "
        + "; ".join(_say(eq[w], w) for w in WORLDS) + ". With nothing held "
        + "; ".join(_say(nh[w], w) for w in WORLDS) + ". Holding only collision "
        "avoidance's motions (the goal client's turns may be cut short by the navigator) "
        + "; ".join(_say(rh[w], w) for w in WORLDS) + ". Times to goal: "
        + "; ".join(f"{w} {c['time']} s with the paper's hold, {nh[w]['time']} s with none, "
                    f"{rh[w]['time']} s holding reactions only"
                    for w, c in ((w, _counts(e2[w])) for w in WORLDS)) + ".",
        markdown=_ablation_table(cases)))
    na = {w: _counts(by[("experiment2", w, "no-avoidance")]) for w in WORLDS}
    cases = [("with collision avoidance", w, e2[w]) for w in WORLDS]
    cases += [("goal-directed client and navigator only", w,
               by[("experiment2", w, "no-avoidance")]) for w in WORLDS]
    entries.append(Entry(
        "Ablation: experiment 2 without collision avoidance", "Section 5.4",
        f"The goal-directed client never reads the sonar: it only turns towards the goal. "
        f"Without the collision-avoidance client (over {span}) "
        + "; ".join(_say(na[w], w) for w in WORLDS)
        + ": avoiding the obstacles is the burden collision avoidance lifts from it.",
        markdown=_ablation_table(cases)))
    cases = []
    for name in ("experiment1", "experiment2"):
        cases += [(f"{name}, mirrored (turn away from the close side)", w,
                   by[(name, w, "paper")]) for w in WORLDS]
        cases += [(f"{name}, as printed (turn towards it)", w,
                   by[(name, w, "printed-table")]) for w in WORLDS]
    pr = {(n, w): _counts(by[(n, w, "printed-table")]) for n in ("experiment1", "experiment2")
          for w in WORLDS}
    entries.append(Entry(
        "Ablation: Table 1 as printed against mirrored", "Section 5.2",
        f"Read literally, Table 1 turns towards the close side (docs/model.md). With the "
        f"printed turns, over {span}: experiment 1 "
        + ", ".join(f"{pr[('experiment1', w)]['collided']} of {pr[('experiment1', w)]['n']} "
                    f"runs collide in the {w}" for w in WORLDS)
        + "; experiment 2 " + "; ".join(_say(pr[("experiment2", w)], w) for w in WORLDS)
        + ".", markdown=_ablation_table(cases)))
    entries.append(_closing(by, span))
    return entries


def _closing(by: Mapping[tuple[str, str, str], Sequence[Mapping[str, Any]]], span: str
             ) -> Entry:
    """The closing note: the numbers of the seed tables and the ablations in one place."""

    def rng(rows: Sequence[Mapping[str, Any]], key: str, fmt: str = "{:.0f}") -> str:
        s = spread(rows, key)
        return "-" if s is None else (f"{fmt.format(s[0])} ({fmt.format(s[1])}-"
                                      f"{fmt.format(s[2])})")

    lab = list(by[("experiment1", "lab", "paper")])
    hall = list(by[("experiment1", "hallway", "paper")])
    parts = [
        f"Over {span}, with sonar noise: experiment 1 visits {rng(lab, 'cells_visited')} "
        f"0.5 m cells of the lab; in the hallway the centre's largest y is "
        f"{rng(hall, 'y_max', '{:.1f}')} m ({sum((r['y_max'] or 0) >= 8 for r in hall)} of "
        f"{len(hall)} runs reach the second leg) and its mean offset from the passage's middle "
        f"on straight runs {rng(hall, 'centre_offset', '{:.2f}')} m; contested windows per run "
        f"{rng(lab, 'contested', '{:.1f}')} in the lab and {rng(hall, 'contested', '{:.1f}')} "
        f"in the hallway; collisions {sum(r['collisions'] > 0 for r in lab + hall)} of "
        f"{len(lab) + len(hall)} runs, stuck {sum(r['stuck'] > 0 for r in lab + hall)}."]
    for world in WORLDS:
        c = _counts(by[("experiment2", world, "paper")])
        parts.append(f"Experiment 2 in the {world}: goal reached in {c['reached']} of {c['n']} "
                     f"runs, in {c['time']} s, {c['collided']} with a collision.")
    names = {"equal-priorities": "all at priority 5", "no-hold": "nothing held",
             "reaction-hold": "only collision avoidance's motions held",
             "no-avoidance": "without collision avoidance"}
    for variant, label in names.items():
        cs = {w: _counts(by[("experiment2", w, variant)]) for w in WORLDS}
        parts.append(f"Experiment 2, {label}: " + "; ".join(
            f"{w} {cs[w]['collided']} of {cs[w]['n']} collide, {cs[w]['reached']} reach the goal"
            f" ({cs[w]['time']} s)" for w in WORLDS) + ".")
    pr = [(n, w, _counts(by[(n, w, "printed-table")])) for n in ("experiment1", "experiment2")
          for w in WORLDS]
    parts.append("Table 1 as printed: " + "; ".join(
        f"{n} {w} {c['collided']} of {c['n']} collide" for n, w, c in pr) + ".")
    return Entry("Results over seeds in numbers", "Section 5.4", " ".join(parts))
