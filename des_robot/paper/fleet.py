"""The report's fleet section: experiment 1 crowded, ten robots in one lab (docs/fleet.md)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from des_robot.experiments.run import run_scenario
from des_robot.paper.entry import Entry
from des_robot.paper.inputs import input_file

__all__ = ["FLEET_ROBOTS", "FLEET_UNTIL", "fleet_entries", "idle_robots"]

FLEET_ROBOTS = 10
"""Robots of the report's fleet run, all in one lab (kept small: the report stays cheap)."""
FLEET_UNTIL = 120.0
"""Simulated seconds of the report's fleet run."""


def idle_robots(trace: Path, since: float, until: float, *, below: float = 0.1
                ) -> dict[str, str]:
    """Robots that drove less than ``below`` m from ``since`` to ``until``, with their end state.

    Read from a fleet's ``trace.jsonl``: each ``motion`` record starts a segment at speed
    ``v`` that lasts until the robot's next ``motion`` record (or ``until``); the state is
    the last ``state`` record's ``to``. Turning in place counts as no distance.
    """
    segments: dict[str, list[tuple[float, float]]] = {}
    state: dict[str, str] = {}
    with trace.open(encoding="utf-8") as fh:
        for line in fh:
            r = json.loads(line)
            name = r.get("robot")
            if name is None:
                continue
            if r["kind"] == "motion":
                segments.setdefault(name, []).append((r["t"], abs(r["v"])))
            elif r["kind"] == "state":
                state[name] = r["to"]
    idle = {}
    for name, segs in segments.items():
        ends = [t for t, _ in segs[1:]] + [until]
        driven = sum(v * max(0.0, min(b, until) - max(a, since))
                     for (a, v), b in zip(segs, ends, strict=True))
        if driven < below:
            idle[name] = state.get(name, "?")
    return idle


def fleet_entries(out: Path, seed: int, progress: Callable[[str], None]) -> list[Entry]:
    """Ten LABMATEs with experiment 1's clients in one lab: the plot and the contacts."""
    progress(f"fleet ({FLEET_ROBOTS} robots in one lab)")
    folder = out / "fleet"
    result = run_scenario(input_file("sim", "fleet.py"), folder, seed=seed,
                          params={"robots": FLEET_ROBOTS, "per_lab": FLEET_ROBOTS,
                                  "until": FLEET_UNTIL})
    s = result.summary
    rows = "\n".join(
        f"| {name} | {r['distance']:.1f} | {r['robot_robot']} | {r['robot_world']} | "
        f"{r['stuck_time']:g} | {r['selections']} |" for name, r in s["per_robot"].items())
    pairs = ", ".join(f"{p['robots'][0]}-{p['robots'][1]} at {p['t']:.1f} s"
                      for p in s["pairs"][:12]) or "none"
    idle = idle_robots(folder / "trace.jsonl", FLEET_UNTIL / 2, FLEET_UNTIL)
    still = ", ".join(f"{name} ({st})" for name, st in sorted(idle.items())) or "none"
    text = (f"Ours (the paper has one robot): {FLEET_ROBOTS} LABMATEs in one lab, each with "
            f"its own server, controller, collision avoidance (Table 1) and simple navigator, "
            f"in one SimPy environment for {FLEET_UNTIL:g} simulated s (seed {seed}). Every "
            f"sonar firing sees the other robots' outlines at its instant; a contact between "
            f"two robots stops both and names both. Totals: {s['robot_robot']} robot-robot "
            f"contacts ({pairs}), {s['robot_world']} robot-world contacts, "
            f"{s['stuck_robots']} robots stuck, {s['distance']:.1f} m driven, "
            f"{result.wall_seconds:.1f} s of wall time. Robots that drove less than 0.1 m in "
            f"the last {FLEET_UNTIL / 2:g} s (state at the end): {still}; a robot in FAULT "
            f"has met another with a bumper (no stock client sends RESET), and one touched "
            f"on a side, where the LABMATE has no bumper, can stay pinned against it (the "
            f"simulator stops robots at contact and never lets them slide). docs/fleet.md "
            f"explains the contacts "
            f"(a robot touched on a side without a bumper, and two robots meeting head on, "
            f"the paper's all-sides-close deadlock) and has the ten-seed figures.")
    table = ("| robot | distance (m) | robot-robot | robot-world | stuck (s) | selections |\n"
             "|---|---|---|---|---|---|\n" + rows + "\n")
    return [Entry("A fleet: experiment 1 with ten robots in one lab", "Section 5.4 (ours)",
                  text, images=["fleet/trajectory.png"], markdown=table)]
