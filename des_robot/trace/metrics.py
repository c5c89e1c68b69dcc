"""Timing metrics of a run, computed from its trace records alone (live or simulated alike).

Two latencies, measured between different instants, and two ways of timing the commands:

* :func:`scan_to_broadcast`: for each executed command of a client, from the scan it
  answered (the last ``scan`` record before its ``command`` record) to the ``broadcast`` of
  that command: sensing, deciding, the message to the server, the window, the controller
  and the broadcast back (live's comparison with the simulator, ``docs/live.md``);
* :func:`onset_to_reaction`: from an obstacle entering the close band ahead of the robot
  (an :class:`Onset`, found by the timing study) to the execution of the avoiding command
  that answers it (the timing study's reaction latency, ``docs/timing.md``);
* :func:`broadcast_intervals`: the paper's response time, "the time between two
  consecutive commands", as the time between consecutive broadcasts of commands that
  clients sent;
* :func:`execution_intervals`: the same between the server's consecutive executed
  :class:`Decision` s (a decision is a ``select`` closed by its broadcast or refusal), with
  :func:`server_metrics`, the server's load.

* :func:`window_wins`: who beat whom in the server's windows, client by client.

Their summaries are made by :func:`des_robot.trace.distribution.distribution`.
"""

from __future__ import annotations

import bisect
import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from des_robot.errors import one_of
from des_robot.trace.distribution import SAMPLE_STATS, distribution
from des_robot.trace.records import initial_state

__all__ = [
    "Decision",
    "Onset",
    "broadcast_intervals",
    "decisions",
    "execution_intervals",
    "onset_to_reaction",
    "scan_to_broadcast",
    "server_metrics",
    "window_wins",
]

Record = Mapping[str, Any]


def scan_to_broadcast(records: Sequence[Record], client: str) -> list[float]:
    """Seconds from the scan each executed command of ``client`` answered to its broadcast.

    Examples
    --------
    >>> recs = [{"t": 0.0, "kind": "scan"}, {"t": 0.06, "kind": "command", "client": "ca",
    ...         "command": "STOP", "arg": None}, {"t": 0.1, "kind": "broadcast",
    ...         "sender": "ca", "command": "STOP", "arg": None}]
    >>> scan_to_broadcast(recs, "ca")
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


def broadcast_intervals(records: Sequence[Record]) -> list[float]:
    """Seconds between consecutive broadcasts of commands the clients sent.

    Broadcasts of the robot's events (``DONE``, ``BUMP``) and the server's own (the state
    heartbeat) are not commands of a client and are left out.
    """
    ts = [r["t"] for r in records if r["kind"] == "broadcast"
          and r.get("sender") not in ("robot", "server")]
    return [round(b - a, 9) for a, b in itertools.pairwise(ts)]


@dataclass(frozen=True)
class Decision:
    """One decision of the server, from its ``select`` record to its broadcast or refusal."""

    t_select: float
    client: str
    command: str
    state: str
    """The controller's state when the command was executed (or refused)."""
    changed: bool
    """Whether executing the command changed the controller's state."""
    queue: int
    """Commands that competed in the window (the winner and the losers)."""
    outcome: str
    """``"executed"``, ``"refused"`` or ``"pending"`` (the run ended first)."""
    t_end: float | None
    """Time of the ``broadcast`` (executed) or ``reject`` (refused) record."""


def decisions(records: Sequence[Record]) -> list[Decision]:
    """Every server decision of a trace, in order.

    The server decides one window at a time, so the ``broadcast`` (not from ``robot``) or
    ``reject`` record after a ``select`` closes that decision; ``state`` records caused by
    the command in between tell the state it was executed in.

    Examples
    --------
    >>> recs = [{"t": 0.0, "kind": "start"},
    ...         {"t": 0.5, "kind": "select", "client": "a", "command": "AHEAD",
    ...          "losers": []},
    ...         {"t": 0.505, "kind": "state", "from": "REST", "to": "MOVING",
    ...          "cause": "AHEAD"},
    ...         {"t": 0.51, "kind": "broadcast", "command": "AHEAD", "state": "MOVING",
    ...          "sender": "a"}]
    >>> d = decisions(recs)[0]
    >>> d.state, d.changed, d.outcome, d.t_end
    ('REST', True, 'executed', 0.51)
    """
    out: list[Decision] = []
    state = initial_state(records) or ""
    open_: dict[str, Any] | None = None
    for r in records:
        kind = r["kind"]
        if kind == "state":
            if open_ is not None and open_["exec"] is None and r["cause"] == open_["command"]:
                open_["exec"] = r["from"]
                open_["changed"] = True
            state = r["to"]
        elif kind == "select":
            open_ = {"t": r["t"], "client": r["client"], "command": r["command"],
                     "queue": 1 + len(r.get("losers", ())), "exec": None, "changed": False}
        elif open_ is not None and (kind == "reject" or (
                kind == "broadcast" and r["sender"] != "robot")):
            executed = kind == "broadcast"
            out.append(Decision(open_["t"], open_["client"], open_["command"],
                                open_["exec"] or r["state"], open_["changed"],
                                open_["queue"], "executed" if executed else "refused", r["t"]))
            open_ = None
    if open_ is not None:
        out.append(Decision(open_["t"], open_["client"], open_["command"],
                            open_["exec"] or state, open_["changed"], open_["queue"],
                            "pending", None))
    return out


def execution_intervals(decs: Sequence[Decision]) -> list[float]:
    """Seconds between consecutive executed decisions (their broadcasts)."""
    times = [d.t_end for d in decs if d.outcome == "executed" and d.t_end is not None]
    return [round(b - a, 9) for a, b in itertools.pairwise(times)]


class _ServerTiming(Protocol):
    """The time constants :func:`server_metrics` needs (a :class:`~des_robot.runtime.Timing`)."""

    @property
    def server_window(self) -> float: ...
    @property
    def server_latency(self) -> float: ...
    @property
    def message_latency(self) -> float: ...


def server_metrics(records: Sequence[Record], decs: Sequence[Decision],
                   timing: _ServerTiming, horizon: float) -> dict[str, Any]:
    """Selections per client, cleared commands, queue per window and utilisation.

    A decision keeps the server busy from its window's opening (``server_window`` plus
    ``server_latency`` before the ``select`` record) to its broadcast, or one message latency
    after a refusal (the answer's way back), or to the end of the run.
    """
    sel: dict[str, int] = {}
    sent: dict[str, int] = {}
    for r in records:
        if r["kind"] == "command":
            sent[r["client"]] = sent.get(r["client"], 0) + 1
    for d in decs:
        sel[d.client] = sel.get(d.client, 0) + 1
    busy = 0.0
    for d in decs:
        start = d.t_select - timing.server_latency - timing.server_window
        if d.t_end is None:
            end = horizon
        else:
            end = d.t_end + (0.0 if d.outcome == "executed" else timing.message_latency)
        busy += max(0.0, min(end, horizon) - max(start, 0.0))
    total = len(decs)
    queues = [d.queue for d in decs]
    return {
        "commands_sent": dict(sorted(sent.items())),
        "selections": total,
        "selected_share": {k: round(v / total, 6) for k, v in sorted(sel.items())},
        "cleared": sum(q - 1 for q in queues),
        "refused": sum(d.outcome == "refused" for d in decs),
        "queue_mean": round(sum(queues) / total, 6) if total else None,
        "queue_max": max(queues, default=0),
        "utilisation": round(busy / horizon, 6) if horizon > 0 else None,
    }


@dataclass(frozen=True)
class Onset:
    """The close condition ahead began at ``t`` and ended at ``end`` (``None``: still on)."""

    t: float
    end: float | None
    state: str


def onset_to_reaction(onsets: Sequence[Onset], reactions: Sequence[Decision],
                      horizon: float) -> dict[str, Any]:
    """Pair each close onset with the first avoiding command executed at or after it.

    An onset is *answered* when that command was selected before the close condition ended
    (its execution is what ends it); otherwise it *lapsed*: the obstacle left the band, or
    the state changed, for another reason (a collision counts here too). The *exposure* of
    an onset is how long it waited: to the reaction, to the lapse, or to the end of the run;
    the analytic bound must cover every exposure. The answered onsets' latencies are
    summarised in seconds (:data:`~des_robot.trace.distribution.SAMPLE_STATS`).
    """
    ends = [d.t_end for d in reactions if d.t_end is not None]
    lat: list[float] = []
    lapsed = 0
    exposure = 0.0
    worst: dict[str, Any] | None = None
    for o in onsets:
        i = bisect.bisect_left(ends, o.t - 1e-9)
        r = reactions[i] if i < len(ends) else None
        answered = r is not None and r.t_end is not None and (
            o.end is None or o.end >= r.t_select - 1e-9)
        if answered:
            assert r is not None
            assert r.t_end is not None
            wait = r.t_end - o.t
            lat.append(round(wait, 9))
        else:
            lapsed += 1
            wait = (o.end if o.end is not None else horizon) - o.t
        if wait > exposure:
            exposure = wait
            worst = {"t": o.t, "state": o.state, "exposure": round(wait, 9),
                     "answered": answered}
    summary = distribution(lat, SAMPLE_STATS, percentile="linear", unit=1.0, digits=9)
    return {**summary, "onsets": len(onsets), "lapsed": lapsed,
            "max_exposure": round(exposure, 9), "worst": worst}


def window_wins(records: Sequence[Record], kind: str = "select") -> dict[tuple[str, str], int]:
    """In how many windows each client beat each other one: ``{(winner, loser): windows}``.

    A ``select`` record (``kind="select"``) names a window's winner and its losers; a
    ``held`` record (``kind="held"``) names the running motion's client and the commands the
    server cleared because that motion outranked them. A window counts once for a pair,
    however many commands the loser had in it; a client's own commands do not count against
    it. Windows without a loser count for no pair.

    Raises
    ------
    ValueError
        If ``kind`` is neither ``"select"`` nor ``"held"``.

    Examples
    --------
    >>> recs = [{"kind": "select", "client": "ca", "losers": [{"client": "nav"},
    ...          {"client": "nav"}, {"client": "goal"}]},
    ...         {"kind": "select", "client": "nav", "losers": []},
    ...         {"kind": "held", "client": "ca", "losers": [{"client": "nav"}]}]
    >>> window_wins(recs)
    {('ca', 'goal'): 1, ('ca', 'nav'): 1}
    >>> window_wins(recs, "held")
    {('ca', 'nav'): 1}
    """
    if kind not in ("select", "held"):
        raise ValueError(one_of("window_wins: kind", kind, ("select", "held")))
    out: dict[tuple[str, str], int] = {}
    for r in records:
        if r["kind"] != kind:
            continue
        for loser in sorted({lo["client"] for lo in r.get("losers", ())} - {r["client"]}):
            out[(r["client"], loser)] = out.get((r["client"], loser), 0) + 1
    return out
