"""The timing study's choice of the avoiding commands; its metrics are in :mod:`des_robot.trace`.

The response time, the decisions, the server's load and the onset-to-reaction latency are
computed from the trace by :mod:`des_robot.trace.metrics`; :func:`avoiding` says which
executed commands of a control scheme are its reactions (with
:mod:`des_robot.studies.timing.onsets`, the close onsets they answer).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from des_robot.trace.metrics import Decision

__all__ = ["avoiding"]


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
