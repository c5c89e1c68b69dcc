"""A request's conversation with the server: send a motion, learn its fate, wait for rest.

Every motion goes through the server with the request's priority like any client's command,
so a higher-priority client (collision avoidance) can clear it in the selection window or
interrupt it while it runs. These generators report what happened instead of assuming.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Generator, Mapping
from typing import Any

import simpy

from des_robot.core.commands import Command
from des_robot.runtime.context import Context
from des_robot.runtime.messages import ROBOT, Broadcast, Notice, Position, Reject

__all__ = ["QUERY_ACTIONS", "execute", "rest", "where"]

QUERY_ACTIONS = frozenset({"get-position", "read-sonar"})
"""Drive actions that do not move the robot: another client's query never interrupts a motion."""

TURNING = frozenset({"turn-left", "turn-right"})
"""The drive actions that turn the robot in place."""

Gen = Generator[simpy.Event, Any, Any]


def duration(cmd: Command, v_r: float, w_r: float, actions: Mapping[str, str]) -> float:
    """Seconds the robot needs for a bounded motion command (``actions``: ``ctx.actions``)."""
    amount = abs(cmd.si or 0.0)
    return amount / w_r if actions.get(cmd.name) in TURNING else amount / v_r


def execute(ctx: Context, cmd: Command, expected: float, *,
            faults: Collection[str] = ()) -> Gen:
    """Send a motion command and wait until it has finished or was lost.

    Returns ``(status, detail)``: ``"done"``; ``"cleared"`` (another command won the
    selection window; ``detail`` names it, prefixed ``"query "`` when it does not move the
    robot); ``"refused"`` (the controller's reason); ``"interrupted"`` (another client's
    motion command replaced it while running); ``"fault"`` (a bumper: the robot's own event
    leaving it away from rest, or in one of ``faults``); or ``"unknown"`` (no answer in
    time). Use as ``status, detail = yield from execute(ctx, cmd, seconds)``.
    """
    env = ctx.env
    msg = ctx.send(cmd)
    executed = False
    deadline = env.now + 2.0
    while True:
        if env.now >= deadline:
            if executed and ctx.state == ctx.rest:  # a motion's end that shared its instant
                return "done", ""
            return "unknown", f"no answer within {deadline - msg.sent:.3g} s"
        waits = [ctx.next_broadcast(), ctx.wait_for(Notice), ctx.wait_for(Reject)]
        got = yield env.any_of([env.timeout(deadline - env.now), *waits])
        for value in got.values():
            if isinstance(value, Notice) and value.own.seq == msg.seq:
                won = value.executed
                kind = "query " if _query(ctx, won.command.name) else ""
                return "cleared", f"{kind}{won.command} from {won.sender.name}"
            if isinstance(value, Reject) and value.command == msg.command and not executed:
                return "refused", value.reason
            if not isinstance(value, Broadcast):
                continue
            if not executed and value.sender == ctx.name and value.command == msg.command:
                executed = True
                deadline = env.now + expected + 2.0
                if value.state == ctx.rest:  # the motion ended before its broadcast went out
                    return "done", ""
                if value.state in faults:
                    return "fault", f"the robot is in {value.state}"
            elif executed:
                if value.sender == ROBOT:  # the robot's own event: the motion's end, or a bump
                    if value.state == ctx.rest and value.state not in faults:
                        return "done", ""
                    return "fault", "a bumper touched an obstacle"
                if value.sender != ctx.name and not _query(ctx, value.command.name):
                    return "interrupted", f"{value.command} from {value.sender}"


def _query(ctx: Context, command: str) -> bool:
    return ctx.actions.get(command) in QUERY_ACTIONS


def rest(ctx: Context, *, timeout: float = 5.0, faults: Collection[str] = ()) -> Gen:
    """Wait until the robot is at rest; return ``True``, or ``False`` in ``faults``/on timeout."""
    env = ctx.env
    deadline = env.now + timeout
    while ctx.state != ctx.rest:
        if ctx.state in faults or env.now >= deadline:
            return False
        yield env.any_of([ctx.next_broadcast(), env.timeout(deadline - env.now)])
    return True


def where(ctx: Context, *, tries: int = 5) -> Gen:
    """The position, asked through the server, again if a query is cleared while at rest.

    It sends the command the robot binds to ``get-position`` (GET-POSITION on the LABMATE).
    Returns ``(position, "")``, or ``(None, reason)`` when the robot started moving
    meanwhile or every one of ``tries`` queries was cleared.
    """
    query = ctx.bound("get-position")
    for _ in range(tries):
        pos: Position | None = yield from ctx.ask(query)
        if pos is not None:
            return pos, ""
        if ctx.state != ctx.rest:
            return None, f"the robot started moving (state {ctx.state})"
        yield ctx.env.timeout(ctx.decision_time)
    return None, f"{query} was cleared {tries} times in favour of other commands"


def moved(a: Position, b: Position) -> bool:
    """Whether the robot moved between two positions (by more than 1 mm or 0.01 degree)."""
    return math.hypot(a.x - b.x, a.y - b.y) > 1e-3 or abs(a.heading - b.heading) > 1.7e-4
