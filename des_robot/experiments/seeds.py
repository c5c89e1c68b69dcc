"""Runs over seeds: the figures of experiments 1 and 2 over ten seeds, and their ablations.

:func:`run_seeds` runs one scenario file in one world over several seeds, in memory, with
optional replacement clients or server policy, and returns one row of :data:`FIGURES` per
seed; :func:`spread` gives the mean, minimum and maximum of each figure. The suite's checks
on experiments 1 and 2 and the report's seed tables and ablations are made with them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from des_robot.experiments.recipes import ClientRecipe
from des_robot.experiments.scenario import load_scenario, prepare
from des_robot.trace.records import Trace
from des_robot.trace.summary import summarize

__all__ = ["FIGURES", "Variant", "run_seeds", "spread"]

FIGURES = ("collisions", "goal_reached", "goal_time", "cells_visited", "y_max", "contested",
           "held_windows", "stuck", "stuck_time", "centre_offset", "distance")
"""The figures of one run that the seed tables and ablations show (see :func:`figures`)."""


@dataclass(frozen=True)
class Variant:
    """A scenario changed for an ablation: other clients, or another server hold policy."""

    label: str
    clients: Sequence[ClientRecipe] | None = None
    """Replacement clients (``None``: the scenario's own)."""
    hold: str | None = None
    """Replacement hold policy (``None``: the scenario's own)."""


def figures(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The :data:`FIGURES` of one run's summary (``y_max``: the centre's largest y)."""
    extent = summary.get("extent")
    return {"collisions": summary["collisions"], "goal_reached": summary["goal_reached"],
            "goal_time": summary["goal_time"], "cells_visited": summary["cells_visited"],
            "y_max": extent["y"][1] if extent else None,
            "contested": summary["contested"], "held_windows": summary["held_windows"],
            "stuck": summary["stuck"], "stuck_time": summary["stuck_time"],
            "centre_offset": summary.get("centre_offset"),
            "distance": summary["distance"]}


def run_seeds(path: str | Path, world: str, seeds: Iterable[int], *,
              variant: Variant | None = None, until: float | None = None
              ) -> list[dict[str, Any]]:
    """Run the scenario file ``path`` in ``world`` once per seed; one row of figures each.

    Each row holds ``seed`` and the :data:`FIGURES`. Nothing is written to disk.
    """
    sc = load_scenario(path)
    if variant is not None:
        sc = replace(sc, clients=sc.clients if variant.clients is None else variant.clients,
                     hold=sc.hold if variant.hold is None else variant.hold)
    rows = []
    for seed in seeds:
        trace = Trace()
        prep = prepare(sc, world=world, seed=seed, trace=trace)
        prep.sim.run(sc.until if until is None else until)
        rows.append({"seed": seed, **figures(summarize(trace.records, world=prep.world))})
    return rows


def spread(rows: Sequence[Mapping[str, Any]], name: str
           ) -> tuple[float, float, float] | None:
    """Mean, minimum and maximum of figure ``name`` over the rows that have it (booleans as 0/1)."""
    values = [float(r[name]) for r in rows if r.get(name) is not None]
    if not values:
        return None
    return (sum(values) / len(values), min(values), max(values))
