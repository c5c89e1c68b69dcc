"""The report's dynamic priorities: experiment 2 with the goal client raised near the goal.

:func:`priority_entries` runs ``sim/priorities.py`` (the goal-directed client at priority 1
within 1.5 m of the goal, 5 farther away) once to its files, for the trajectory and the
server's printout around its first raised command, and over seeds 0-9 in the lab and the
hallway beside experiment 2, through the seeds runner; docs/ablations.md reads the table.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from des_robot.experiments.run import run_scenario
from des_robot.experiments.seeds import run_many
from des_robot.paper.arbitration import total_wins
from des_robot.paper.entry import Entry
from des_robot.paper.inputs import input_file
from des_robot.trace.records import read_trace

__all__ = ["priority_entries"]

NAMES = ("experiment2", "priorities")
WORLDS = ("lab", "hallway")
GOAL, AVOID = "goal-directed", "collision-avoidance"


def _row(label: str, world: str, rows: Sequence[dict[str, Any]]) -> str:
    n = len(rows)
    times = [r["goal_time"] for r in rows if r["goal_time"] is not None]
    won, held = total_wins(rows), total_wins(rows, "held_wins")
    mean = f"{sum(times) / len(times):.0f} ({min(times):.0f}-{max(times):.0f})" if times else "-"
    return (f"| {label} | {world} | {sum(r['collisions'] > 0 for r in rows)} of {n} | "
            f"{sum(bool(r['goal_reached']) for r in rows)} of {n} | {mean} | "
            f"{won.get((GOAL, AVOID), 0)} | {won.get((AVOID, GOAL), 0)} | "
            f"{held.get((AVOID, GOAL), 0)} |")


def priority_entries(out: Path, progress: Callable[[str], None] = lambda step: None, *,
                     seeds: Sequence[int] = tuple(range(10)), shown_seed: int = 1,
                     workers: int | None = None, until: float | None = None) -> list[Entry]:
    """The dynamic-priorities entry: one run's printout and the table over ``seeds``.

    Parameters
    ----------
    out : Path
        The report's folder (the shown run goes to ``out/priorities-lab``).
    progress : callable
        Told what runs next.
    seeds : sequence of int
        The table's seeds (the report: 0-9).
    shown_seed : int
        The seed of the run whose trajectory and printout are shown (seed 1 raises the goal
        client's priority in a window collision avoidance's reaction held at 5).
    workers : int, optional
        Processes for the table's runs (default: up to two, as the CPUs allow).
    until : float, optional
        Simulated seconds per run; ``None``: the scenarios' own (600 s).
    """
    if workers is None:
        workers = min(2, os.cpu_count() or 1)
    progress("dynamic priorities (sim/priorities.py)")
    folder = out / "priorities-lab"
    run_scenario(input_file("sim", "priorities.py"), folder, world="lab", seed=shown_seed,
                 until=until, view=False)
    records = read_trace(folder / "trace.jsonl")
    first = next((r["t"] for r in records if r["kind"] == "command" and r["client"] == GOAL
                  and r["priority"] == 1), None)
    log = (folder / "server.log").read_text(encoding="utf-8").splitlines()
    if first is None:
        shown = log[:12]
    else:  # from the goal client's previous command (12 s before) to just after
        shown = log[:1] + [ln for ln in log[1:]
                           if first - 13.0 <= (_t(ln) or -1.0) <= first + 1.0]
    jobs = [(input_file("sim", f"{n}.py"), w, s, None) for n in NAMES for w in WORLDS
            for s in seeds]
    rows = run_many(jobs, until=until, workers=workers)
    k = len(seeds)
    by = {(n, w): rows[i * k:(i + 1) * k]
          for i, (n, w) in enumerate((n, w) for n in NAMES for w in WORLDS)}
    table = ["| scenario | world | runs with a collision | goal reached | time to goal, mean "
             "(min-max) s | windows the goal client won against collision avoidance | "
             "lost by selection | held off by its running reaction |",
             "|---|---|---|---|---|---|---|---|"]
    labels = {"experiment2": "experiment 2 (goal client at 5)",
              "priorities": "raised to 1 within 1.5 m of the goal"}
    table += [_row(labels[n], w, by[(n, w)]) for w in WORLDS for n in NAMES]
    span = f"seeds {seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else f"seed {seeds[0]}"
    held = {n: sum(total_wins(by[(n, w)], "held_wins").get((AVOID, GOAL), 0) for w in WORLDS)
            for n in NAMES}
    return [Entry(
        "Dynamic priorities: the goal client raised near the goal", "Section 5.3",
        f"The paper lets each client set its priority with each command. In "
        f"sim/priorities.py the goal-directed client sends at priority 5 farther than 1.5 m "
        f"from the goal and at 1, collision avoidance's, within it: there its turns replace a "
        f"running reaction instead of being held off, and tie with collision avoidance in a "
        f"window (the seeded draw decides). Over {span}, collision avoidance's running "
        f"reactions held the goal client off in {held['experiment2']} windows in experiment 2 "
        f"and {held['priorities']} with the raise (lab and hallway together). The printout "
        f"is seed {shown_seed}'s in the lab around the first raised command "
        + (f"({first:.3f} s; the prio column shows 5, then 1):" if first is not None
           else "(none was sent in this run):"),
        images=[f"{folder.name}/trajectory.png"],
        markdown="\n".join(table) + "\n\n```\n" + "\n".join(shown) + "\n```\n")]


def _t(line: str) -> float | None:
    """The time a server-log line begins with, or ``None``."""
    head = line.split(maxsplit=1)
    try:
        return float(head[0]) if head else None
    except ValueError:
        return None
