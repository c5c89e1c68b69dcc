"""The timing study's choice of the avoiding commands; its metrics are in :mod:`des_robot.trace`.

The response time, the decisions, the server's load and the onset-to-reaction latency are
computed from the trace by :mod:`des_robot.trace.metrics`; :func:`avoiding` says which
executed commands of a control scheme are its reactions (with
:mod:`des_robot.studies.timing.onsets`, the close onsets they answer).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from des_robot.trace.metrics import (
    Decision,
    decisions,
    execution_intervals,
    onset_to_reaction,
    server_metrics,
)

__all__ = ["Decision", "avoiding", "decisions", "reaction_latencies", "response_times",
           "server_metrics"]

# timing/runner.py (being rewritten with the run pipeline, issue 20) still imports these
# two former names; once it imports des_robot.trace.metrics they go.
reaction_latencies = onset_to_reaction
"""Transitional: :func:`des_robot.trace.metrics.onset_to_reaction`."""
response_times = execution_intervals
"""Transitional: :func:`des_robot.trace.metrics.execution_intervals`."""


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
