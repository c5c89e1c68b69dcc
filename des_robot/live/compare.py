"""Reaction latency and response time from a trace, live or simulated alike.

Both are read from the records every run writes (``docs/trace.md``), so a live run and
the simulated run of the same scenario are measured by the same code:

* the *reaction latency* of a client: from the scan a command of it answers (the last
  ``scan`` record before its ``command`` record) to the ``broadcast`` of that command,
  i.e. sensing, deciding, the message to the server, the window, the controller and the
  broadcast back;
* the *response time*: the time between two consecutive broadcasts of executed commands
  (the paper's "time between two consecutive commands").
"""

from __future__ import annotations

import bisect
import itertools
from collections.abc import Sequence
from typing import Any

__all__ = ["distribution", "reaction_latencies", "response_times"]


def reaction_latencies(records: Sequence[dict[str, Any]], client: str) -> list[float]:
    """Seconds from the scan each executed command of ``client`` answered to its broadcast.

    >>> recs = [{"t": 0.0, "kind": "scan"}, {"t": 0.06, "kind": "command", "client": "ca",
    ...         "command": "STOP", "arg": None}, {"t": 0.1, "kind": "broadcast",
    ...         "sender": "ca", "command": "STOP", "arg": None}]
    >>> reaction_latencies(recs, "ca")
    [0.1]
    """
    scans = [r["t"] for r in records if r["kind"] == "scan"]
    sent: dict[tuple[str, Any], list[float]] = {}
    out = []
    for r in records:
        if r["kind"] == "command" and r.get("client") == client:
            sent.setdefault((r["command"], r.get("arg")), []).append(r["t"])
        elif r["kind"] == "broadcast" and r.get("sender") == client:
            times = sent.get((r["command"], r.get("arg")))
            if not times:
                continue
            t_cmd = times.pop()  # the latest such command before the broadcast
            times.clear()  # older ones were cleared or repeated
            k = bisect.bisect_right(scans, t_cmd) - 1
            if k >= 0:
                out.append(round(r["t"] - scans[k], 9))
    return out


def response_times(records: Sequence[dict[str, Any]]) -> list[float]:
    """Seconds between consecutive broadcasts of commands the clients sent."""
    ts = [r["t"] for r in records if r["kind"] == "broadcast"
          and r.get("sender") not in ("robot", "server")]
    return [round(b - a, 9) for a, b in itertools.pairwise(ts)]


def distribution(values: Sequence[float]) -> dict[str, Any]:
    """``n``, median, 90th and 99th percentiles and max, in milliseconds."""
    if not values:
        return {"n": 0, "median": None, "p90": None, "p99": None, "max": None}
    s = sorted(values)
    n = len(s)

    def q(p: float) -> float:
        return round(1000.0 * s[min(n - 1, max(0, int(p * n + 0.999999) - 1))], 3)

    mid = s[(n - 1) // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])
    return {"n": n, "median": round(1000.0 * mid, 3), "p90": q(0.9), "p99": q(0.99),
            "max": round(1000.0 * s[-1], 3)}
