"""The report's emergency-exit experiment: a cart runs into the LABMATE's back bumper.

``sim/emergency.py`` runs experiment 1's clients and a recovery client in the workshop
aisle, where a cart (a mover, ``sim/worlds/workshop.json``) overtakes the robot from behind.
The entry shows one run's trajectory and the server's printout around the bump, and counts,
on seeds 0-9, the runs in which the bumper fired, its STOP bypassed the server (no selection
window chose it), the robot entered its fault state and a RESET brought it back to moving.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from des_robot.experiments.run import run_scenario
from des_robot.paper.entry import Entry
from des_robot.paper.inputs import input_file
from des_robot.trace.records import read_trace

__all__ = ["EMERGENCY_SEEDS", "bump_and_reset", "emergency_entries"]

EMERGENCY_SEEDS = tuple(range(10))
"""The seeds the entry counts (and tests/test_emergency.py checks)."""

SECTION = "Section 5.2 (emergency exits; ours: the paper's experiments never fire one)"


def bump_and_reset(records: Iterable[dict[str, Any]]) -> dict[str, Any] | None:
    """What a run's first bumper contact did, read from its trace; ``None`` if none fired.

    Returns ``t`` (the contact), ``other`` (what touched the robot), ``bumper``, ``command``
    (the emergency's), ``selected`` (whether any selection window chose that command at the
    contact's instant or after it until the recovery: it should not), ``fault`` (the state
    the bump led to), ``reset`` (when the fault state was left, or ``None``), ``by`` (the
    command that left it) and ``moved`` (whether the robot moved again after it).
    """
    records = list(records)  # a trace read from its file is read once
    hit = next((r for r in records if r["kind"] == "collision" and r.get("bumper")), None)
    if hit is None:
        return None
    t = hit["t"]
    emergency = next((r for r in records if r["kind"] == "emergency" and r["t"] == t), None)
    fault = next((r for r in records if r["kind"] == "state" and r["t"] == t), None)
    leave = next((r for r in records if r["kind"] == "state" and fault is not None
                  and r["t"] > t and r["from"] == fault["to"]), None)
    until = leave["t"] if leave is not None else float("inf")
    command = emergency["command"] if emergency is not None else None
    selected = any(r["kind"] == "select" and r["command"] == command and t <= r["t"] <= until
                   for r in records)
    moved = leave is not None and any(r["kind"] == "motion" and r["t"] > leave["t"]
                                      and (r.get("v") or r.get("w")) for r in records)
    return {"t": t, "other": hit.get("other"), "bumper": hit["bumper"], "command": command,
            "selected": selected, "fault": fault["to"] if fault is not None else None,
            "reset": leave["t"] if leave is not None else None,
            "by": leave["cause"] if leave is not None else None, "moved": moved}


def emergency_entries(out: Path, seed: int,
                      progress: Callable[[str], None] = lambda step: None) -> list[Entry]:
    """The emergency-exit run at ``seed`` (trajectory, printout) and its count on ten seeds."""
    progress("the emergency exit")
    scenario = input_file("sim", "emergency.py")
    folder = out / "emergency"
    run_scenario(scenario, folder, seed=seed, view=True)
    shown = bump_and_reset(read_trace(folder / "trace.jsonl"))
    outcomes = []
    for s in EMERGENCY_SEEDS:
        if s == seed:
            outcomes.append(shown)
            continue
        sub = out / "emergency-seeds" / f"seed-{s}"
        run_scenario(scenario, sub, seed=s, plots=False)
        outcomes.append(bump_and_reset(read_trace(sub / "trace.jsonl")))
    good = sum(1 for o in outcomes if o is not None and not o["selected"]
               and o["reset"] is not None and o["moved"])
    log = (folder / "server.log").read_text(encoding="utf-8").splitlines()
    if shown is None:
        return [Entry("The emergency exit fires", SECTION,
                      missing=f"the run at seed {seed} had no bumper contact")]
    at = next((k for k, line in enumerate(log) if "EMERGENCY" in line), 0)
    excerpt = log[:1] + log[max(1, at - 3):at + 8]
    text = (
        f"A cart (a mover of the workshop world, setting off and walking at the time and "
        f"speed the seed draws) overtakes the LABMATE from behind "
        f"while experiment 1's clients drive it along the aisle, and touches its "
        f"{shown['bumper']} bumper at {shown['t']:.2f} s. The bumper's {shown['command']} "
        f"is the robot's own: no selection window chose it (the printout shows the "
        f"EMERGENCY line with no window before it), the automaton steps BUMP into "
        f"{shown['fault']}, where the navigator's commands are refused, and the recovery "
        f"client's {shown['by']} at {shown['reset']:.2f} s brings the robot back; the "
        f"navigator drives it on. The cart stops where it touched (its dashed path ends "
        f"in its outline). On seeds {EMERGENCY_SEEDS[0]}-{EMERGENCY_SEEDS[-1]} the bumper "
        f"fired, bypassed the server and was reset, the robot moving again, in {good} of "
        f"{len(EMERGENCY_SEEDS)} runs (seed {seed} drawn; docs/emergency.md). The server's "
        f"printout around the bump:")
    return [Entry("The emergency exit fires: a cart runs into the robot's back", SECTION,
                  text, images=["emergency/trajectory.png"],
                  links=[("replay: the emergency exit", "emergency/view.html")],
                  markdown="```\n" + "\n".join(excerpt) + "\n```\n")]
