"""Timing metrics of one run, computed from its trace records alone.

- **response time**: the paper's "time between two consecutive commands", here between two
  consecutive executed commands (``broadcast`` records of a client's command);
- **server**: each decision from its window's opening to its broadcast (or refusal), the
  share of selections per client, commands cleared unselected, the queue per window and
  the server's utilisation;
- **reaction latency** (with :mod:`des_robot.studies.timing.onsets`): from an obstacle
  entering the close band ahead of the robot to the execution of the avoiding command.
"""

from __future__ import annotations

import bisect
import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from des_robot.runtime.params import Timing
from des_robot.studies.timing.onsets import Onset
from des_robot.studies.timing.stats import describe

__all__ = ["Decision", "avoiding", "decisions", "reaction_latencies", "response_times",
           "server_metrics"]

Record = Mapping[str, Any]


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
    ...         {"t": 0.5, "kind": "select", "client": "a", "command": "GO-FRWD",
    ...          "losers": []},
    ...         {"t": 0.505, "kind": "state", "from": "IDLE", "to": "FORWARD",
    ...          "cause": "GO-FRWD"},
    ...         {"t": 0.51, "kind": "broadcast", "command": "GO-FRWD", "state": "FORWARD",
    ...          "sender": "a"}]
    >>> d = decisions(recs)[0]
    >>> d.state, d.changed, d.outcome, d.t_end
    ('IDLE', True, 'executed', 0.51)
    """
    out: list[Decision] = []
    state = "IDLE"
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


def response_times(decs: Sequence[Decision]) -> list[float]:
    """Times between consecutive executed commands (s)."""
    times = [d.t_end for d in decs if d.outcome == "executed" and d.t_end is not None]
    return [round(b - a, 9) for a, b in itertools.pairwise(times)]


def server_metrics(records: Sequence[Record], decs: Sequence[Decision], timing: Timing,
                   horizon: float) -> dict[str, Any]:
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


def avoiding(decs: Sequence[Decision], roles: Mapping[str, str],
             table_states: Sequence[str]) -> list[Decision]:
    """The executed avoiding commands.

    Every executed command of an ``avoidance`` client counts; of a ``central`` client (which
    both avoids and navigates) those executed in a state Table 1 reacts in that changed the
    state (a stop, a turn or a reversal; not the navigation's repeated queries).
    """
    out = []
    for d in decs:
        if d.outcome != "executed":
            continue
        role = roles.get(d.client)
        if role == "avoidance" or (role == "central" and d.state in table_states
                                   and d.changed):
            out.append(d)
    return out


def reaction_latencies(onsets: Sequence[Onset], reactions: Sequence[Decision],
                       horizon: float) -> dict[str, Any]:
    """Pair each close onset with the first avoiding command executed at or after it.

    An onset is *answered* when that command was selected before the close condition ended
    (its execution is what ends it); otherwise it *lapsed*: the obstacle left the band, or
    the state changed, for another reason (a collision counts here too). The *exposure* of
    an onset is how long it waited: to the reaction, to the lapse, or to the end of the run;
    the analytic bound must cover every exposure.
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
    return {**describe(lat), "onsets": len(onsets), "lapsed": lapsed,
            "max_exposure": round(exposure, 9), "worst": worst}
