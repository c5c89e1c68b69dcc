"""The report's ablation of the tuned extras: Table 1 alone, then each extra added back.

Collision avoidance in experiments 1 and 2 is Table 1 plus figures of ours
(``sim/tuned.py``: ``EXPERIMENTS_1_2``). :func:`ablation_entries` runs both experiments in
the lab and the hallway over seeds 0-9 with the table alone (every option of
:func:`~des_robot.experiments.recipes.collision_avoidance` at its default, the model's
mirrored Table 1), with each group of ``sim/tuned.py``'s ``EXTRAS`` added back on its own,
and with all of them (the scenarios as they are), through the seeds runner
(:func:`des_robot.experiments.seeds.run_many`, the ``only:`` variants of
:func:`~des_robot.experiments.seeds.ablation`). docs/ablations.md reads the table.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from des_robot.core.loader import load_file
from des_robot.experiments.seeds import run_many, spread
from des_robot.paper.entry import Entry
from des_robot.paper.inputs import input_file

__all__ = ["EXPERIMENTS", "ablation_entries", "ablation_table", "variants"]

EXPERIMENTS = ("experiment1", "experiment2")
WORLDS = ("lab", "hallway")


def variants() -> list[tuple[str, str]]:
    """``(label, ablation name)`` of every row: the table alone, each extra, all of them.

    Examples
    --------
    >>> v = variants()
    >>> v[0], v[-1]
    (('Table 1 alone', 'only:'), ('all extras (the scenario)', 'paper'))
    >>> ('+ straight moves bounded to 20 inches', 'only:straight') in v
    True
    """
    extras: Mapping[str, Sequence[str]] = load_file(input_file("sim", "tuned.py")).EXTRAS
    return ([("Table 1 alone", "only:")]
            + [(f"+ {label}", "only:" + ",".join(keys)) for label, keys in extras.items()]
            + [("all extras (the scenario)", "paper")])


def _cell(rows: Sequence[Mapping[str, Any]], key: str, fmt: str) -> str:
    s = spread(rows, key)
    return "-" if s is None else (f"{fmt.format(s[0])} ({fmt.format(s[1])}-"
                                  f"{fmt.format(s[2])})")


def ablation_table(cases: Sequence[tuple[str, str, str, Sequence[Mapping[str, Any]]]]
                   ) -> str:
    """The Markdown table of ``(label, experiment, world, rows)`` cases.

    Collisions: runs with one and the mean per run; cells: 0.5 m cells visited, mean (min-max);
    hallway progress: the centre's largest y in metres (the second leg starts at 8 m); goal:
    runs that reached it (experiment 2).

    Examples
    --------
    >>> rows = [{"collisions": 0, "cells_visited": 90, "y_max": 2.0, "goal_reached": False},
    ...         {"collisions": 2, "cells_visited": 70, "y_max": 3.0, "goal_reached": False}]
    >>> print(ablation_table([("alone", "experiment1", "lab", rows)]).splitlines()[2])
    | alone | experiment1 | lab | 1 of 2 | 1.0 | 80 (70-90) | - | - |
    """
    out = ["| variant | experiment | world | runs with a collision | collisions per run | "
           "cells visited | hallway progress, largest y (m) | goal reached |",
           "|---|---|---|---|---|---|---|---|"]
    for label, name, world, rows in cases:
        n = len(rows)
        hit = sum(r["collisions"] > 0 for r in rows)
        mean = sum(r["collisions"] for r in rows) / n if n else 0.0
        progress = _cell(rows, "y_max", "{:.1f}") if world == "hallway" else "-"
        goal = (f"{sum(bool(r['goal_reached']) for r in rows)} of {n}"
                if name == "experiment2" else "-")
        out.append(f"| {label} | {name} | {world} | {hit} of {n} | {mean:.1f} | "
                   f"{_cell(rows, 'cells_visited', '{:.0f}')} | {progress} | {goal} |")
    return "\n".join(out) + "\n"


def ablation_entries(progress: Callable[[str], None] = lambda step: None, *,
                     seeds: Sequence[int] = tuple(range(10)), workers: int | None = None,
                     until: float | None = None) -> list[Entry]:
    """The ablation of the tuned extras over ``seeds``, as one report entry.

    Parameters
    ----------
    progress : callable
        Told what runs next.
    seeds : sequence of int
        The seeds of every case (the report: 0-9).
    workers : int, optional
        Processes for the runs (default: up to two, as the CPUs allow).
    until : float, optional
        Simulated seconds per run; ``None``: the scenarios' own (600 s).

    Returns
    -------
    list of Entry
        One entry: the table and a caption written from its numbers.
    """
    if workers is None:
        workers = min(2, os.cpu_count() or 1)
    rows_of = variants()
    jobs = []
    keys = []
    for label, variant in rows_of:
        for name in EXPERIMENTS:
            for world in WORLDS:
                jobs += [(input_file("sim", f"{name}.py"), world, s, variant) for s in seeds]
                keys += [(label, name, world)] * len(seeds)
    progress(f"ablation of the tuned extras ({len(jobs)} runs)")
    by: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for key, row in zip(keys, run_many(jobs, until=until, workers=workers), strict=True):
        by.setdefault(key, []).append(row)
    cases = [(label, name, world, by[(label, name, world)])
             for name in EXPERIMENTS for world in WORLDS for label, _ in rows_of]
    span = f"seeds {seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else f"seed {seeds[0]}"

    def hits(label: str) -> int:
        return sum(r["collisions"] > 0 for name in EXPERIMENTS for world in WORLDS
                   for r in by[(label, name, world)])

    total = len(EXPERIMENTS) * len(WORLDS) * len(seeds)
    alone, full = rows_of[0][0], rows_of[-1][0]
    extra = sorted(((hits(label), label[2:]) for label, _ in rows_of[1:-1]))
    return [Entry(
        "Ablation: Table 1 alone and each tuned extra", "Sections 5.2 and 5.4",
        f"Collision avoidance as Table 1 alone (the model's table, mirrored, with its own "
        f"45-degree turns, unbounded straight moves, every row answered after every scan, "
        f"TURN-L/R drawn at random, the model's 0.6 m close band), then with each extra of "
        f"sim/tuned.py added back on its own, then with all of them (experiments 1 and 2 as "
        f"they are), over {span}, "
        f"{'the scenarios’ 600' if until is None else f'{until:g}'} simulated s per run, "
        f"sonar noise as in the scenarios. Runs with a collision, of {total}: Table 1 alone "
        f"{hits(alone)}, all extras {hits(full)}; one extra at a time: "
        + ", ".join(f"{label} {n}" for n, label in extra)
        + ". Hallway progress is the centre's largest y (the second leg begins at 8 m); "
        "docs/ablations.md reads the table.",
        markdown=ablation_table(cases))]
