"""The outputs of a live run, written by rank 0 from the records of every process.

``trace.jsonl`` holds the records of all processes merged by time (stable: at equal times,
the server's first, then in the order they arrived), up to the ``end`` record; times are
wall-clock seconds since the common start, times ``--speed``. ``server.log``, the
trajectory plots and ``summary.json`` are made from it as for a simulated run, and the
summary adds a ``live`` section: the message latencies per channel, the transport's own
latency (round trips between rank 0 and rank 1 before the start), each process's
real-time slip and CPU seconds, and the reaction latency and response time distributions.
A live run is not reproducible byte for byte: its times are measured.

During the run rank 0 streams the trace to ``trace.jsonl`` (:class:`TraceStream`): the
records older than ``roles.HOLD`` wall seconds, in time order, flushed as they are written,
so a run killed outright (SIGKILL of rank 0, a crash of its host) keeps all but its last
second or so. At the end :func:`write_outputs` writes the whole merged trace in its place
(through a temporary file renamed over it), with the records that came too late for the
stream and the ``end`` record.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from des_robot.errors import writing
from des_robot.geometry.robot import body_for
from des_robot.live.clock import stats
from des_robot.live.outcome import LiveOutcome
from des_robot.trace import kinds
from des_robot.trace.distribution import distribution
from des_robot.trace.metrics import broadcast_intervals, scan_to_broadcast
from des_robot.trace.records import Trace
from des_robot.trace.summary import server_log, summarize
from des_robot.trace.trajectory import plot_trajectory
from des_robot.trace.view import write_view

__all__ = ["TraceStream", "merge", "write_outputs"]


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


def _write(trace: Trace, r: dict[str, Any]) -> None:
    """Write one received record (a plain dict) to ``trace`` as the simulator writes it."""
    if r["kind"] == "scan":
        trace.write_raw(r["t"], kinds.SCAN, "ranges", r["ranges"])
    else:
        trace.emit(r["t"], r["kind"], **{k: v for k, v in r.items() if k not in ("t", "kind")})


class TraceStream:
    """Rank 0's trace on disk during the run: records in time order, as they become final.

    Parameters
    ----------
    path : Path
        The run's ``trace.jsonl``.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "trace.jsonl"
    >>> stream = TraceStream(path)
    >>> stream.add([{"t": 2.0, "kind": "b"}, {"t": 0.5, "kind": "a"}])
    >>> stream.write_upto(1.0)
    >>> [json.loads(line)["kind"] for line in path.read_text().splitlines()]
    ['a']
    >>> stream.add([{"t": 0.3, "kind": "late"}])  # older than what is on disk: left out
    >>> stream.write_upto(3.0); stream.late
    1
    >>> stream.close()
    """

    def __init__(self, path: Path) -> None:
        self.trace = Trace(path, keep=False, flush_every=math.inf)
        self.pending: list[dict[str, Any]] = []
        self.last = -math.inf
        """The time of the last record written."""
        self.late = 0
        """Records that came after a later one was written (left for the final trace)."""

    def add(self, records: list[dict[str, Any]]) -> None:
        """Take records (any order) to write once they are old enough."""
        self.pending.extend(records)

    def write_upto(self, t: float) -> None:
        """Write, in time order, the records taken so far up to simulated time ``t``; flush."""
        ready = sorted((r for r in self.pending if r["t"] <= t), key=lambda r: r["t"])
        if not ready:
            return
        self.pending = [r for r in self.pending if r["t"] > t]
        for r in ready:
            if r["t"] < self.last:
                self.late += 1
                continue
            _write(self.trace, r)
            self.last = r["t"]
        self.trace.flush()

    def close(self) -> None:
        """Close the file (what is pending is not written: the final trace has it)."""
        self.trace.close()


def write_outputs(result: LiveOutcome, out: Path, *, plots: bool = True,
                  view: bool = False) -> dict[str, Any]:
    """Write trace, log, summary and plots into ``out``; return the summary.

    ``view`` also writes ``view.html``, the trace's replay page (docs/view.md), as
    ``des-robot run`` does.

    The trace goes to a temporary file renamed over ``trace.jsonl`` (the streamed one) once
    complete, so a stop while it is written leaves the streamed trace.
    """
    setup = result.setup
    out.mkdir(parents=True, exist_ok=True)
    records, late = merge(result.records)
    part = out / "trace.jsonl.part"
    trace = Trace(part, keep=False)
    for r in records:
        _write(trace, r)
    trace.close()
    with writing(out / "trace.jsonl"):
        os.replace(part, out / "trace.jsonl")
    with writing(out / "server.log"):
        (out / "server.log").write_text(server_log(records), encoding="utf-8")
    aut = setup.model.automaton
    summary: dict[str, Any] = {
        "scenario": setup.sc.name,
        **summarize(records, world=setup.world, body=body_for(setup.model),
                    fault_states=tuple(n for n, st in aut.states.items() if st.fault)),
        "until": result.until}
    if result.reason not in ("until", "goal"):
        summary["stopped"] = result.reason
        if result.message:
            summary["stop_message"] = result.message
    summary["live"] = live_section(result, records, late)
    with writing(out / "summary.json"):
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n",
                                          encoding="utf-8")
    if plots:
        title = f"{setup.sc.name} in {setup.world.name} (live, speed {result.speed:g})"
        plot_trajectory(setup.world, records, [out / "trajectory.png", out / "trajectory.svg"],
                        title=title, goal=setup.goal, body=body_for(setup.model))
    if view:
        write_view(out / "view.html", records, world=setup.world, models=setup.model,
                   title=f"{setup.sc.name} in {setup.world.name} (live, speed "
                         f"{result.speed:g})")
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
