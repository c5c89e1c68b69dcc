"""The outputs of a live run, written by rank 0 from the records of every process.

``trace.jsonl`` holds the records of all processes merged by time (stable: at equal times,
the server's first, then in the order they arrived), up to the ``end`` record; times are
wall-clock seconds since the common start, times ``--speed``. ``server.log``, the
trajectory plots and ``summary.json`` are made from it as for a simulated run, and the
summary adds a ``live`` section: the message latencies per channel, the transport's own
latency (round trips between rank 0 and rank 1 before the start), each process's
real-time slip and CPU seconds, and the reaction latency and response time distributions.
A live run is not reproducible byte for byte: its times are measured.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from des_robot.geometry.robot import body_for
from des_robot.live.clock import stats
from des_robot.live.outcome import LiveOutcome
from des_robot.trace import kinds
from des_robot.trace.distribution import distribution
from des_robot.trace.metrics import broadcast_intervals, scan_to_broadcast
from des_robot.trace.records import Trace
from des_robot.trace.summary import server_log, summarize
from des_robot.trace.trajectory import plot_trajectory

__all__ = ["merge", "write_outputs"]


def merge(records: list[dict[str, Any]]) -> tuple[list[dict[str, Any]], int]:
    """The records in time order up to the last ``end``; and how many came after it."""
    ordered = sorted(records, key=lambda r: r["t"])
    end = next((i for i in range(len(ordered) - 1, -1, -1)
                if ordered[i]["kind"] == "end"), None)
    if end is None:
        return ordered, 0
    t_end = ordered[end]["t"]
    before = [r for r in ordered if r["t"] <= t_end and r["kind"] != "end"]
    after = len(ordered) - len(before) - 1
    return [*before, ordered[end]], after


def write_outputs(result: LiveOutcome, out: Path, *, plots: bool = True) -> dict[str, Any]:
    """Write trace, log, summary and plots into ``out``; return the summary."""
    setup = result.setup
    out.mkdir(parents=True, exist_ok=True)
    records, late = merge(result.records)
    trace = Trace(out / "trace.jsonl", keep=False)
    for r in records:
        if r["kind"] == "scan":
            trace.write_raw(r["t"], kinds.SCAN, "ranges", r["ranges"])
        else:
            trace.emit(r["t"], r["kind"], **{k: v for k, v in r.items()
                                             if k not in ("t", "kind")})
    trace.close()
    (out / "server.log").write_text(server_log(records), encoding="utf-8")
    aut = setup.model.automaton
    summary: dict[str, Any] = {
        "scenario": setup.sc.name,
        **summarize(records, world=setup.world, body=body_for(setup.model),
                    fault_states=tuple(n for n, st in aut.states.items() if st.fault)),
        "until": result.until}
    if result.reason not in ("until", "goal"):
        summary["stopped"] = result.reason
    summary["live"] = live_section(result, records, late)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    if plots:
        title = f"{setup.sc.name} in {setup.world.name} (live, speed {result.speed:g})"
        plot_trajectory(setup.world, records, [out / "trajectory.png", out / "trajectory.svg"],
                        title=title, goal=setup.goal, body=body_for(setup.model))
    return summary


def live_section(result: LiveOutcome, records: list[dict[str, Any]], late: int
                 ) -> dict[str, Any]:
    """The ``live`` part of ``summary.json`` (see the module's docstring)."""
    setup = result.setup
    latency: dict[str, Any] = {}
    processes = {}
    for rank, st in sorted(result.stats.items()):
        latency.update(st["latency"])  # each channel is measured by its receiver only
        processes[st["name"]] = {"rank": rank, "host": st["host"], "slip": st["slip"],
                                 "passes": st["passes"], "cpu_seconds": round(st["cpu"], 3)}
    clients = setup.names[2:]
    return {
        "transport": result.transport,
        "speed": result.speed,
        "ranks": len(setup.names),
        "hosts": result.hosts,
        "wall_seconds": result.wall,
        "records_after_end": late,
        "transport_one_way": stats(result.baseline),
        "latency": dict(sorted(latency.items())),
        "processes": processes,
        "failed": {setup.names[r]: e for r, e in sorted(result.failed.items())},
        "reaction_latency": {c: distribution(scan_to_broadcast(records, c)) for c in clients},
        "response_time": distribution(broadcast_intervals(records)),
    }
