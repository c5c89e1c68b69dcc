"""Runs over seeds: the figures of experiments 1 and 2 over ten seeds, and their ablations.

:func:`run_seeds` runs one scenario file in one world over several seeds, in memory, with
optional replacement clients or server policy, and returns one row of :data:`FIGURES` per
seed; :func:`spread` gives the mean, minimum and maximum of each figure. The suite's checks
on experiments 1 and 2 and the report's seed tables and ablations are made with them.
"""

from __future__ import annotations

import inspect
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from des_robot.core.sensors import ClientKind
from des_robot.errors import one_of
from des_robot.experiments.build import prepare
from des_robot.experiments.recipes import ClientRecipe
from des_robot.experiments.scenario import load_scenario
from des_robot.trace.metrics import window_wins
from des_robot.trace.records import Trace
from des_robot.trace.summary import centre_offsets, summarize

__all__ = ["ABLATIONS", "FIGURES", "Variant", "ablation", "run_many", "run_seeds", "spread"]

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


ABLATIONS = ("paper", "equal-priorities", "no-hold", "reaction-hold", "no-avoidance",
             "printed-table", "only:OPTIONS")
"""The named variants of :func:`ablation` (``only:`` takes a comma-separated list)."""
STRUCTURAL = ("table", "mirror", "sides", "ahead", "name", "priority", "reply_timeout")
"""Collision avoidance's arguments that an ``only:`` variant keeps: which table, read how
(mirrored or not), and who the client is; every other argument is a tuned option."""


def ablation(name: str, clients: Sequence[ClientRecipe]) -> Variant:
    """A named variant of a scenario whose clients are ``clients`` (experiment 1 or 2).

    ``paper``: the scenario as it is (priorities 1, 5, 9, the running motion's priority
    held). ``equal-priorities``: every client at priority 5, so that the server picks by
    the seeded draw and holds nothing against anyone. ``no-hold``: the paper's order, but a
    later lower-priority command replaces a running one (``hold="none"``).
    ``reaction-hold``: only collision avoidance's running motions are held
    (``hold="reaction"``). ``no-avoidance``: without the collision-avoidance client.
    ``printed-table``: Table 1's turns as printed (towards the close side) instead of
    mirrored. ``only:OPTIONS`` (say ``only:straight`` or ``only:angle,ahead_angle``;
    ``only:`` alone): collision avoidance with every tuned option set back to its default
    (the table as the model writes it:
    :func:`~des_robot.experiments.recipes.collision_avoidance`) except the comma-separated
    ``OPTIONS``, which keep the scenario's figures; the :data:`STRUCTURAL` arguments are
    always kept. The variants change the scenario's own recipes
    (:meth:`ClientRecipe.with_args`), so every other figure (turn angles, close band,
    periods) stays the scenario's.

    Raises
    ------
    ValueError
        For an unknown name.
    """
    avoid = [c for c in clients if c.kind is ClientKind.COMMANDING_SENSOR]
    if name == "paper":
        return Variant(name)
    if name == "equal-priorities":
        return Variant(name, [c.with_args(priority=5) for c in clients])
    if name == "no-hold":
        return Variant(name, hold="none")
    if name == "reaction-hold":
        return Variant(name, hold="reaction")
    if name == "no-avoidance":
        return Variant(name, [c for c in clients if c not in avoid])
    if name == "printed-table":
        return Variant(name, [c.with_args(mirror=False) if c in avoid else c for c in clients])
    if name.startswith("only:"):
        keep = [k for k in name[len("only:"):].split(",") if k]
        return Variant(name, [_only(c, keep) if c in avoid else c for c in clients])
    raise ValueError(one_of("ablation", name, ABLATIONS))


def _only(recipe: ClientRecipe, keep: Sequence[str]) -> ClientRecipe:
    """``recipe`` with its tuned options back at their defaults, except those in ``keep``."""
    options = sorted(k for k in recipe.args if k not in STRUCTURAL)
    unknown = [k for k in keep if k not in options]
    if unknown:
        raise ValueError(f"ablation 'only:': {', '.join(unknown)} "
                         f"{'is not an option' if len(unknown) == 1 else 'are not options'} "
                         f"of client {recipe.name!r}; its options are {options!r}")
    assert recipe.factory is not None  # args are only set by stock recipes
    params = inspect.signature(recipe.factory).parameters
    return recipe.with_args(**{k: params[k].default for k in options if k not in keep})


def _one(job: tuple[str, str, int, str | None, float | None]) -> dict[str, Any]:
    path, world, seed, name, until = job
    variant = None if name is None else ablation(name, load_scenario(path).clients)
    return run_seeds(path, world, [seed], variant=variant, until=until)[0]


def run_many(jobs: Sequence[tuple[str | Path, str, int, str | None]], *,
             until: float | None = None, workers: int = 1) -> list[dict[str, Any]]:
    """Rows of figures for ``(scenario path, world, seed, ablation name or None)`` jobs.

    With ``workers`` > 1 the runs go to that many processes; each run is seeded, so the
    rows are the same either way, in the order of ``jobs``.
    """
    plain = [(str(p), w, s, n, until) for p, w, s, n in jobs]
    if workers <= 1 or len(plain) < 2:
        return [_one(j) for j in plain]
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(_one, plain, chunksize=max(1, len(plain) // (4 * workers))))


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

    Each row holds ``seed``, the :data:`FIGURES`, and ``wins`` and ``held_wins``: the
    windows in which each client beat each other one by selection and by the hold, keyed
    ``"winner>loser"`` (:func:`~des_robot.trace.metrics.window_wins`). Nothing is written
    to disk.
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
        # without the world: no clearance (slow, unused)
        summary = summarize(trace.records, fault_states=prep.model.fault_states)
        offsets = centre_offsets(prep.world, trace.records)
        summary["centre_offset"] = round(sum(offsets) / len(offsets), 4) if offsets else None
        wins = {f"{w}>{lo}": n for (w, lo), n in window_wins(trace.records).items()}
        held = {f"{w}>{lo}": n for (w, lo), n in window_wins(trace.records, "held").items()}
        rows.append({"seed": seed, **figures(summary), "wins": wins, "held_wins": held})
    return rows


def spread(rows: Sequence[Mapping[str, Any]], name: str
           ) -> tuple[float, float, float] | None:
    """Mean, minimum and maximum of figure ``name`` over the rows that have it (booleans as 0/1)."""
    values = [float(r[name]) for r in rows if r.get(name) is not None]
    if not values:
        return None
    return (sum(values) / len(values), min(values), max(values))
