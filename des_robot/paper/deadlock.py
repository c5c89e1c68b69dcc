"""The report's deadlock section (issue 23): the paper's all-sides-close deadlock, held.

"When the distance is c in all sides, the robot will not be able to move anywhere ... a
deadlock which requires external help by moving at least one of the obstacles." The robot of
``sim/deadlock.py`` starts boxed in on all four sides. Without a supervisor, Table 1's STOP
does not last (in IDLE the table is not consulted, the navigator's GO-FRWD creeps the robot
a few centimetres a period) and it creeps into the crate ahead; with the sensor-event
supervisor ``hold-deadlock`` (``sim/hold_stop.py``) it stays where it stopped. The crowding
figures with and without the supervisor are those of ``benchmarks/fleet_crowding.py``
(docs/fleet.md), too slow to re-run for the report.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from des_robot.experiments.build import prepare
from des_robot.experiments.run import run_scenario
from des_robot.experiments.scenario import load_scenario
from des_robot.geometry import load_world
from des_robot.paper.entry import Entry
from des_robot.paper.inputs import input_file

__all__ = ["DEADLOCK_SEEDS", "DEADLOCK_UNTIL", "HELPER", "deadlock_entries", "deadlock_run",
           "displacement", "help_time"]

HELPER = "helper"
"""The mover of ``sim/worlds/deadlock.json`` pushed out of the way: the external help."""

DEADLOCK_SEEDS = range(10)
"""The seeds of the section's table (the suite's ten)."""
DEADLOCK_UNTIL = 60.0
"""Simulated seconds of each of the table's runs (the creep reaches the crate in about 5 s;
the helper sets off at 30 s)."""


def displacement(records: Iterable[Mapping[str, Any]], since: float = 0.0,
                 until: float | None = None) -> tuple[float, tuple[float, float] | None]:
    """How far the robot's centre got from where it was at ``since``: ``(metres, origin)``.

    Read from a run's ``motion`` records (each starts a straight or turning stretch at its
    pose) and its ``end`` record; the distance from a point is largest at a stretch's ends,
    so those poses suffice, and the pose at ``until`` (the end of the span looked at; by
    default the run's end). ``origin`` is the pose at ``since`` (``None``: no record).

    Examples
    --------
    >>> recs = [{"t": 0.0, "kind": "motion", "x": 0.0, "y": 0.0, "v": 0.3},
    ...         {"t": 1.0, "kind": "motion", "x": 0.3, "y": 0.0, "v": 0.0},
    ...         {"t": 9.0, "kind": "end", "x": 0.3, "y": 0.0}]
    >>> displacement(recs)
    (0.3, (0.0, 0.0))
    >>> displacement(recs, since=2.0)
    (0.0, (0.3, 0.0))
    >>> displacement(recs, until=0.5)
    (0.15, (0.0, 0.0))
    """
    poses = [(r["t"], r["x"], r["y"], r.get("v", 0.0)) for r in records
             if r["kind"] in ("motion", "end")]
    origin = _centre_at(poses, since)
    if origin is None:
        return 0.0, None
    span = [(x, y) for t, x, y, _ in poses if t > since and (until is None or t <= until)]
    if until is not None and until > since:
        last = _centre_at(poses, until)
        if last is not None:
            span.append(last)
    far = max((math.hypot(x - origin[0], y - origin[1]) for x, y in span), default=0.0)
    return round(far, 6), origin


def _centre_at(poses: Sequence[tuple[float, float, float, float]], at: float
               ) -> tuple[float, float] | None:
    """The centre at time ``at`` from ``(t, x, y, v)`` stretch starts (``None``: none yet)."""
    prev = None
    for p in poses:
        if p[0] > at:
            break
        prev = p
    if prev is None:
        return None
    t0, x0, y0, v0 = prev
    later = next((p for p in poses if p[0] > at), None)
    if v0 and later is not None and later[0] > t0:
        # on a straight stretch that began before ``at``, the centre moved on since then
        f = (at - t0) / (later[0] - t0)
        return (x0 + f * (later[1] - x0), y0 + f * (later[2] - y0))
    return (x0, y0)


def help_time() -> float:
    """When the helper (``sim/deadlock.py``'s ``HELPER``) sets off: its ``start`` in the world."""
    world = load_world(input_file("sim", "worlds", "deadlock.json"))
    return next(m.start for m in world.movers if m.name == HELPER)


def deadlock_run(seed: int, supervised: bool, until: float = DEADLOCK_UNTIL) -> dict[str, Any]:
    """One run of ``sim/deadlock.py``: the creep, the contacts, and how still it stayed.

    ``crept`` is the farthest the centre got from the start before the help came; ``held``
    the farthest it got from where it was at the first ``deadlock`` record until the helper
    set off (``None`` without one); ``travelled`` the farthest it got after that, from where
    it was when the helper set off.
    """
    sc = load_scenario(input_file("sim", "deadlock.py"),
                       {"supervised": supervised, "until": until, "seed": seed})
    p = prepare(sc, seed=seed)
    p.sim.run(until)
    recs = p.sim.trace.records
    deadlocks = [r for r in recs if r["kind"] == "deadlock"]
    contacts = [r for r in recs if r["kind"] == "collision"]
    help_at = help_time()
    crept, _ = displacement(recs, until=help_at)
    held = displacement(recs, deadlocks[0]["t"], until=help_at)[0] if deadlocks else None
    travelled, _ = displacement(recs, since=help_at)
    return {"seed": seed, "supervised": supervised, "crept": crept, "held": held,
            "travelled": travelled, "help_at": help_at,
            "contacts": len(contacts),
            "first_contact": contacts[0]["t"] if contacts else None,
            "deadlocks": len(deadlocks),
            "first_deadlock": deadlocks[0]["t"] if deadlocks else None,
            "disabled": sum(1 for r in recs if r["kind"] == "disabled"),
            "sensor_events": sum(1 for r in recs if r["kind"] == "sensor"),
            "end_state": recs[-1].get("state")}


def _table(rows: Sequence[Mapping[str, Any]]) -> str:
    lines = ["| seed | supervisor | crept (cm) | contacts | first contact (s) | `deadlock` "
             "records | moved after the first, until the help (cm) | travelled after the help "
             "(m) | `disabled` | end state |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        first = f"{r['first_contact']:.1f}" if r["first_contact"] is not None else "-"
        held = f"{100 * r['held']:.2f}" if r["held"] is not None else "-"
        lines.append(f"| {r['seed']} | {'hold-deadlock' if r['supervised'] else 'none'} | "
                     f"{100 * r['crept']:.1f} | {r['contacts']} | {first} | {r['deadlocks']} "
                     f"| {held} | {r['travelled']:.2f} | {r['disabled']} | {r['end_state']} |")
    return "\n".join(lines) + "\n"


def _excerpt(log: Sequence[str], *, head: int = 4, tail: int = 8) -> list[str]:
    """The printout's header and first lines, then the last refusals and what followed them.

    A held deadlock's printout is one ``DISABLED`` line per navigator period until the help
    comes; the lines that matter are its first ones and those where the robot goes on.
    """
    last = max((i for i, line in enumerate(log) if "DISABLED" in line), default=-1)
    if last < head + 1 + 3:
        return list(log[:1 + head + tail])
    skipped = last - 2 - (1 + head)
    return [*log[:1 + head], f"    ... {skipped} more lines ...",
            *log[last - 2:last + 1 + tail]]


def deadlock_entries(out: Path, seed: int, progress: Callable[[str], None],
                     *, seeds: Iterable[int] = DEADLOCK_SEEDS) -> list[Entry]:
    """The deadlock boxed in, with and without the supervisor: trajectories, printouts, table."""
    progress("the paper's deadlock (with and without the sensor-event supervisor)")
    path = input_file("sim", "deadlock.py")
    shown = []
    for supervised in (True, False):
        folder = out / ("deadlock" if supervised else "deadlock-unsupervised")
        result = run_scenario(path, folder, seed=seed, params={"supervised": supervised})
        log = (folder / "server.log").read_text(encoding="utf-8").splitlines()
        shown.append((folder, result.summary, log))
    rows = [deadlock_run(s, sup) for sup in (False, True) for s in seeds]
    free = [r for r in rows if not r["supervised"]]
    held = [r for r in rows if r["supervised"]]
    n = len(held)
    text = (
        "The paper's deadlock (Section 5.2): the robot boxed in by four crates, every side "
        "reading close, with experiment 1's clients (sim/deadlock.py, sim/worlds/deadlock.json"
        "). Without a supervisor, Table 1's all-close STOP does not last: in IDLE the table is "
        "not consulted and the navigator's GO-FRWD creeps the robot forward "
        f"{min(100 * r['crept'] for r in free):.1f}-{max(100 * r['crept'] for r in free):.1f} "
        f"cm, into the crate ahead ({sum(r['contacts'] for r in free)} contacts in "
        f"{len(free)} runs, the first after "
        f"{min(r['first_contact'] or math.inf for r in free):.1f} s). With the sensor-event "
        "supervisor hold-deadlock (the four logical sensors' band changes are uncontrollable "
        "events of the plant; no GO-FRWD or GO-BKWD while all four read close, synthesised "
        "with supcon and enforced by the server: `disabled` records) the robot stays where "
        f"it stopped: in {n} runs it moved at most "
        f"{max(100 * (r['held'] or 0.0) for r in held):.2f} cm after the `deadlock` record, "
        f"with {sum(r['contacts'] for r in held)} contacts, until the external help: at "
        f"{held[0]['help_at'] if held else help_time():g} s the crate ahead (`helper`, a "
        "mover) is pushed out of the way and the robot travels on, "
        f"{min((r['travelled'] for r in held), default=0.0):.2f}-"
        f"{max((r['travelled'] for r in held), default=0.0):.2f} m in the rest of the run. "
        f"Seeds {min(seeds, default=0)}-{max(seeds, default=0)}, {DEADLOCK_UNTIL:g} "
        "simulated s each. "
        "In the crowding study (ten robots to a lab, "
        "600 s, seeds 0-9; benchmarks/fleet_crowding.py, docs/fleet.md) the same supervisor "
        "is measured against the robot-world contacts of the creep; it does not bring them "
        "to zero there, because most creeps there happen with one side open; hold-stop (no "
        "GO-FRWD while the front reads close) with collision avoidance answering at rest "
        "(`at_rest`) does (docs/fleet.md has the figures). The supervised run's "
        "server printout, its first lines and those where the robot goes on (the "
        "unsupervised one's below the table):")
    (sfolder, _, slog), (ufolder, _, ulog) = shown
    md = ("```\n" + "\n".join(_excerpt(slog)) + "\n```\n\n" + _table(rows)
          + "\nWithout the supervisor, the server printout begins:\n\n```\n"
          + "\n".join(ulog[:12]) + "\n```\n")
    return [Entry("The paper's deadlock, held by a supervisor on sensor events",
                  "Section 5.2 (ours: supervisory control)", text,
                  images=[f"{sfolder.name}/trajectory.png", f"{ufolder.name}/trajectory.png"],
                  markdown=md)]
