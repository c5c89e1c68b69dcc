"""Run summaries and the server log, computed from trace records alone."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

from des_robot.geometry import LABMATE, Body, Motion, Pose, World, footprint, swept

__all__ = [
    "CELL",
    "all_disabled",
    "cells_visited",
    "centre_offsets",
    "client_diagnostics",
    "min_clearance",
    "path_points",
    "server_log",
    "stuck_episodes",
    "summarize",
]

DIAGNOSTICS = ("sent", "won", "lost", "stale", "masked", "disabled", "refused", "dropped")
"""The per-client counters of :func:`client_diagnostics`, besides ``last_seen`` and
``failed``."""
CELL = 0.5
"""Side (m) of the square cells that ``cells_visited`` counts."""
PATH_STEP = 0.05
"""Spacing (m) of the points :func:`path_points` puts along each straight stretch."""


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
        elif r["kind"] == "held":
            losers = ", ".join(f"{x['command']}{_arg(x['arg'])} ({x['client']}, {x['priority']})"
                               for x in r["losers"])
            cmd = f"{r['command']}{_arg(r['arg'])}"
            lines.append(f"{r['t']:>10.3f}  {'(running) ' + cmd:<18} {r['client']:<20} "
                         f"{r['priority']:>4}  {losers}")
        elif r["kind"] == "stuck":
            lines.append(f"{r['t']:>10.3f}  STUCK since {r['since']:.3f} s in a box of "
                         f"{r['diagonal']:.2f} m diagonal")
        elif r["kind"] == "reject":
            lines.append(f"{r['t']:>10.3f}  REFUSED {r['command']} from {r['client']}: "
                         f"{r['reason']}")
        elif r["kind"] in ("emergency", "collision"):
            what = (f"EMERGENCY {r['command']} from {r['source']}" if r["kind"] == "emergency"
                    else f"COLLISION at ({r['x']:.3f}, {r['y']:.3f}), {r['side']}")
            lines.append(f"{r['t']:>10.3f}  {what}")
        elif r["kind"] == "disabled":
            lines.append(f"{r['t']:>10.3f}  DISABLED {r['command']} from {r['client']}: "
                         f"supervisor {r['supervisor']} in state {r['state']}")
        elif r["kind"] in _FAULT_LINES:
            lines.append(f"{r['t']:>10.3f}  {_FAULT_LINES[r['kind']](r)}")
    lines += ["", "clients (sent, won, lost in a window, stale, masked by a lock, disabled by "
                  "a supervisor, refused, dropped on the way; last command seen)"]
    diagnostics = client_diagnostics(records)
    for name, d in diagnostics.items():
        counts = "  ".join(f"{k} {d[k]}" for k in DIAGNOSTICS)
        seen = "never" if d["last_seen"] is None else f"{d['last_seen']:.3f}"
        failed = "" if d["failed"] is None else f"  FAILED at {d['failed']:.3f}"
        lines.append(f"  {name:<20} {counts}  last seen {seen}{failed}")
    for name in all_disabled(diagnostics):
        lines.append(f"  every command {name} sent was disabled by a supervisor "
                     f"({diagnostics[name]['sent']} of {diagnostics[name]['sent']})")
    return "\n".join(lines) + "\n"


_FAULT_LINES = {
    "stale": lambda r: f"STALE {r['command']}{_arg(r['arg'])} from {r['client']} "
                       f"(age {r['age']:.3f} s)",
    "masked": lambda r: f"MASKED {r['command']}{_arg(r['arg'])} from {r['client']} "
                        f"(lock {r['lock']})",
    "lock": lambda r: f"LOCK {r['lock']} {'taken' if r['held'] else 'released'} by "
                      f"{r['client']}",
    "client_failed": lambda r: f"CLIENT FAILED {r['client']}: isolated",
}


def client_diagnostics(records: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per client, as a multiplexer's diagnostics list its inputs (ROS ``twist_mux``).

    ``sent`` commands, ``won`` selections, ``lost`` (notices: another command was executed
    instead), ``stale`` and ``masked`` (dropped by the server's fault options), ``disabled``
    (by a supervisor the server enforces), ``refused`` (by the controller, or by the server
    for staleness, a lock or a supervisor), ``dropped`` (commands
    lost on the way to the server), ``last_seen`` (time of its last command) and
    ``failed`` (time it was isolated, or ``None``). Clients are sorted by name.
    """
    out: dict[str, dict[str, Any]] = {}

    def of(name: str) -> dict[str, Any]:
        d = out.get(name)
        if d is None:
            d = out[name] = {**dict.fromkeys(DIAGNOSTICS, 0), "last_seen": None,
                             "failed": None}
        return d

    for r in records:
        kind = r["kind"]
        if kind == "command":
            d = of(r["client"])
            d["sent"] += 1
            d["last_seen"] = r["t"]
        elif kind == "select":
            of(r["client"])["won"] += 1
        elif kind == "notice":
            of(r["client"])["lost"] += 1
        elif kind in ("stale", "masked", "disabled"):
            d = of(r["client"])
            d[kind] += 1
            d["refused"] += 1
        elif kind == "reject":
            of(r["client"])["refused"] += 1
        elif kind == "dropped" and r["channel"].endswith("->server") \
                and r["message"] == "CommandMsg":
            of(r["channel"][:-len("->server")])["dropped"] += 1
        elif kind == "client_failed":
            of(r["client"])["failed"] = r["t"]
    return dict(sorted(out.items()))


def all_disabled(diagnostics: dict[str, dict[str, Any]]) -> list[str]:
    """The clients that sent commands and had every one disabled by a supervisor.

    Examples
    --------
    >>> all_disabled({"a": {"sent": 3, "disabled": 3}, "b": {"sent": 3, "disabled": 1},
    ...               "c": {"sent": 0, "disabled": 0}})
    ['a']
    """
    return [n for n, d in diagnostics.items() if d["sent"] and d["disabled"] == d["sent"]]


def min_clearance(world: World, records: Sequence[dict[str, Any]],
                  body: Body | None = None) -> float:
    """Smallest distance between the robot's swept footprint and any obstacle over the run.

    ``body`` is the robot's :class:`~des_robot.core.robot.Body` (the model's; the LABMATE's
    square when omitted).
    """
    shape = body if body is not None else LABMATE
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


def _stretches(records: Sequence[dict[str, Any]]
               ) -> list[tuple[dict[str, Any], float]]:
    """Each motion record with how long it lasted (until the next one, or the run's end)."""
    moves = [r for r in records if r["kind"] == "motion"]
    end = next((r["t"] for r in reversed(records) if r["kind"] in ("end", "goal")), None)
    out = []
    for i, r in enumerate(moves):
        t1 = moves[i + 1]["t"] if i + 1 < len(moves) else (end if end is not None else r["t"])
        out.append((r, max(0.0, t1 - r["t"])))
    return out


def path_points(records: Sequence[dict[str, Any]], *, step: float = PATH_STEP,
                straight_only: bool = False) -> list[tuple[float, float, float]]:
    """Points ``(x, y, heading)`` of the centre's path, ``step`` metres apart on translations.

    Turns in place add their start point only. With ``straight_only`` only the points of
    translations are given.
    """
    pts: list[tuple[float, float, float]] = []
    for r, dur in _stretches(records):
        x, y, h, v = r["x"], r["y"], r["heading"], r["v"]
        if v == 0 or r["w"] != 0:
            if not straight_only:
                pts.append((x, y, h))
            continue
        length = abs(v) * dur
        n = max(1, int(length / step))
        c, s_ = math.cos(h) * math.copysign(1.0, v), math.sin(h) * math.copysign(1.0, v)
        pts += [(x + c * length * k / n, y + s_ * length * k / n, h) for k in range(n + 1)]
    return pts


def cells_visited(records: Sequence[dict[str, Any]], *, cell: float = CELL) -> int:
    """How many distinct ``cell``-metre squares the robot's centre passed through."""
    return len({(math.floor(x / cell), math.floor(y / cell)) for x, y, _ in
                path_points(records, step=cell / 5)})


def stuck_episodes(records: Sequence[dict[str, Any]]) -> list[tuple[float, float]]:
    """``(since, until)`` of each ``stuck`` episode (``until`` the run's end if never left)."""
    end = next((r["t"] for r in reversed(records) if r["kind"] in ("end", "goal")),
               records[-1]["t"] if records else 0.0)
    out: list[tuple[float, float]] = []
    since: float | None = None
    for r in records:
        if r["kind"] == "stuck":
            since = r["since"]
        elif r["kind"] == "unstuck" and since is not None:
            out.append((since, r["t"]))
            since = None
    if since is not None:
        out.append((since, end))
    return out


def centre_offsets(world: World, records: Sequence[dict[str, Any]], *,
                   reach: float = 2.0, step: float = 0.25) -> list[float]:
    """Distances (m) from the middle of the free span across the robot, on straight runs.

    At points ``step`` metres apart on every translation, the free span through the centre
    perpendicular to the heading is measured; where both of its ends lie within ``reach``
    metres (a passage, not open floor) the offset is half the difference of the two sides.
    """
    import shapely

    out: list[float] = []
    for x, y, h in path_points(records, step=step, straight_only=True):
        nx, ny = -math.sin(h), math.cos(h)
        line = shapely.LineString([(x - nx * reach, y - ny * reach),
                                   (x + nx * reach, y + ny * reach)])
        span = line.intersection(world.free)
        centre = shapely.Point(x, y)
        parts = getattr(span, "geoms", [span])
        piece = next((g for g in parts if g.distance(centre) < 1e-9), None)
        if piece is None or piece.is_empty:
            continue
        ends = list(piece.coords)
        d = sorted(((px - x) * nx + (py - y) * ny) for px, py in (ends[0], ends[-1]))
        left, right = d[1], -d[0]
        if left < reach - 1e-9 and right < reach - 1e-9:
            out.append(abs(left - right) / 2)
    return out


def travelled(records: Sequence[dict[str, Any]]) -> float:
    """Metres the robot's centre moved: between its ``motion`` records and to its ``end``."""
    end = next((r for r in reversed(records) if r["kind"] == "end"), None)
    moves = [r for r in records if r["kind"] == "motion"]
    if end is not None and "x" in end:
        moves.append(end)  # the stretch still under way when the run ended
    return sum(math.hypot(b["x"] - a["x"], b["y"] - a["y"])
               for a, b in itertools.pairwise(moves))


def summarize(records: Sequence[dict[str, Any]], *, world: World | None = None,
              body: Body | None = None, fault_states: Sequence[str]) -> dict[str, Any]:
    """The summary of one run: time, distance, commands per client, selections, faults...

    ``body`` is the robot's footprint for the clearance, ``fault_states`` the automaton's
    fault states (entries into them are counted as faults).
    """
    start = next(r for r in records if r["kind"] == "start")
    end = next((r for r in reversed(records) if r["kind"] == "end"), records[-1])
    distance = travelled(records)
    sent: dict[str, int] = {}
    selected: dict[str, int] = {}
    for r in records:
        if r["kind"] == "command":
            sent[r["client"]] = sent.get(r["client"], 0) + 1
        elif r["kind"] == "select":
            selected[r["client"]] = selected.get(r["client"], 0) + 1
    goal = next((r for r in records if r["kind"] == "goal"), None)
    diagnostics = client_diagnostics(records)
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
        "clients": diagnostics,
        "disabled": sum(d["disabled"] for d in diagnostics.values()),
        "all_disabled": all_disabled(diagnostics),
        "contested": sum(1 for r in records if r["kind"] == "select" and r["losers"]),
        "held_windows": sum(1 for r in records if r["kind"] == "held"),
        "held_off": sum(len(r["losers"]) for r in records if r["kind"] == "held"),
        "cells_visited": cells_visited(records),
    }
    xs = [p[0] for p in path_points(records)]
    ys = [p[1] for p in path_points(records)]
    out["extent"] = {"x": [round(min(xs), 3), round(max(xs), 3)],
                     "y": [round(min(ys), 3), round(max(ys), 3)]} if xs else None
    episodes = stuck_episodes(records)
    out["stuck"] = len(episodes)
    out["stuck_time"] = round(sum(b - a for a, b in episodes), 3)
    if world is not None:
        out["min_clearance"] = round(min_clearance(world, records, body), 6)
        offsets = centre_offsets(world, records)
        out["centre_offset"] = round(sum(offsets) / len(offsets), 4) if offsets else None
    return out
