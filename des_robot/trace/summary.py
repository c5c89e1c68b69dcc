"""Run summaries and the server log, computed from trace records alone."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

from des_robot.geometry import Body, Motion, Pose, World, footprint, swept

__all__ = ["min_clearance", "server_log", "summarize"]


def _arg(value: Any) -> str:
    return "" if value is None else f" {value:g}"


def server_log(records: Sequence[dict[str, Any]]) -> str:
    """Readable lines in the spirit of the paper's printout: one per server decision."""
    lines = [f"{'time (s)':>10}  {'selected':<18} {'sender':<20} {'prio':>4}  losers"]
    for r in records:
        if r["kind"] == "select":
            losers = ", ".join(f"{x['command']}{_arg(x['arg'])} ({x['client']}, {x['priority']})"
                               for x in r["losers"]) or "-"
            cmd = f"{r['command']}{_arg(r['arg'])}"
            lines.append(f"{r['t']:>10.3f}  {cmd:<18} {r['client']:<20} {r['priority']:>4}  "
                         f"{losers}")
        elif r["kind"] == "reject":
            lines.append(f"{r['t']:>10.3f}  REFUSED {r['command']} from {r['client']}: "
                         f"{r['reason']}")
        elif r["kind"] in ("emergency", "collision"):
            what = (f"EMERGENCY {r['command']} from {r['source']}" if r["kind"] == "emergency"
                    else f"COLLISION at ({r['x']:.3f}, {r['y']:.3f}), {r['side']}")
            lines.append(f"{r['t']:>10.3f}  {what}")
    return "\n".join(lines) + "\n"


def min_clearance(world: World, records: Sequence[dict[str, Any]],
                  body: Body | None = None) -> float:
    """Smallest distance between the robot's swept footprint and any obstacle over the run.

    ``body`` is the robot's :class:`~des_robot.geometry.Body` (the model's; the default
    geometry body when omitted).
    """
    shape = body if body is not None else Body()
    moves = [r for r in records if r["kind"] == "motion"]
    end = next((r["t"] for r in reversed(records) if r["kind"] == "end"), None)
    best = math.inf
    for i, r in enumerate(moves):
        t1 = moves[i + 1]["t"] if i + 1 < len(moves) else (end if end is not None else r["t"])
        pose = Pose(r["x"], r["y"], r["heading"])
        dur = max(0.0, t1 - r["t"])
        if (r["v"] == 0 and r["w"] == 0) or dur == 0:
            region = footprint(pose, shape)
        else:
            region = swept(pose, Motion(v=r["v"], w=r["w"]), dur, body=shape)
        best = min(best, world.clearance(region))
    return best


def summarize(records: Sequence[dict[str, Any]], *, world: World | None = None,
              body: Body | None = None, fault_states: Sequence[str] = ("FAULT",)) -> dict[str, Any]:
    """The summary of one run: time, distance, commands per client, selections, faults...

    ``body`` is the robot's footprint for the clearance, ``fault_states`` the automaton's
    fault states (entries into them are counted as faults).
    """
    start = next(r for r in records if r["kind"] == "start")
    end = next((r for r in reversed(records) if r["kind"] == "end"), records[-1])
    moves = [r for r in records if r["kind"] == "motion"]
    if "x" in end and end["kind"] == "end":
        moves.append(end)  # the stretch still under way when the run ended
    distance = sum(math.hypot(b["x"] - a["x"], b["y"] - a["y"])
                   for a, b in itertools.pairwise(moves))
    sent: dict[str, int] = {}
    selected: dict[str, int] = {}
    for r in records:
        if r["kind"] == "command":
            sent[r["client"]] = sent.get(r["client"], 0) + 1
        elif r["kind"] == "select":
            selected[r["client"]] = selected.get(r["client"], 0) + 1
    goal = next((r for r in records if r["kind"] == "goal"), None)
    faults = sum(1 for r in records if r["kind"] == "state" and r["to"] in fault_states)
    out: dict[str, Any] = {
        "seed": start["seed"],
        "world": start["world"],
        "simulated_time": end["t"],
        "distance": round(distance, 6),
        "commands_sent": dict(sorted(sent.items())),
        "commands_selected": dict(sorted(selected.items())),
        "selections": sum(selected.values()),
        "notices": sum(1 for r in records if r["kind"] == "notice"),
        "rejects": sum(1 for r in records if r["kind"] == "reject"),
        "collisions": sum(1 for r in records if r["kind"] == "collision"),
        "faults": faults,
        "deadlocks": sum(1 for r in records if r["kind"] == "deadlock"),
        "goal_reached": goal is not None,
        "goal_time": goal["t"] if goal is not None else None,
        "final_state": end.get("state"),
    }
    if world is not None:
        out["min_clearance"] = round(min_clearance(world, records, body), 6)
    return out
