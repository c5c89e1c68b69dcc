"""A request's conversation with the server: send a motion, learn its fate, wait for rest.

Every motion goes through the server with the request's priority like any client's command,
so a higher-priority client (collision avoidance) can clear it in the selection window or
interrupt it while it runs. These generators report what happened instead of assuming.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Any

import simpy

from des_robot.core.commands import Command
from des_robot.runtime.context import ClientContext
from des_robot.runtime.messages import Broadcast, Notice, Position, Reject

__all__ = ["QUERIES", "execute", "rest", "where"]

QUERIES = frozenset({"GET-POSITION", "READ-SONAR"})
"""Commands that do not move the robot: another client's query never interrupts a motion."""

Gen = Generator[simpy.Event, Any, Any]


def duration(cmd: Command, v_r: float, w_r: float) -> float:
    """Seconds the robot needs for a bounded motion command."""
    amount = abs(cmd.si or 0.0)
    return amount / w_r if cmd.name.startswith("TURN") else amount / v_r


def execute(ctx: ClientContext, cmd: Command, expected: float) -> Gen:
    """Send a motion command and wait until it has finished or was lost.

    Returns ``(status, detail)``: ``"done"``; ``"cleared"`` (another command won the
    selection window; ``detail`` names it, prefixed ``"query "`` when it does not move the
    robot); ``"refused"`` (the controller's reason); ``"interrupted"`` (another client's
    motion command replaced it while running); ``"fault"`` (a bumper); or ``"unknown"`` (no
    answer in time). Use as ``status, detail = yield from execute(ctx, cmd, seconds)``.
    """
    env = ctx.env
    msg = ctx.send(cmd)
    executed = False
    deadline = env.now + 2.0
    while True:
        if env.now >= deadline:
            if executed and ctx.state == "IDLE":  # a DONE that shared its instant with another
                return "done", ""
            return "unknown", f"no answer within {deadline - msg.sent:.3g} s"
        waits = [ctx.next_broadcast(), ctx.wait_for(Notice), ctx.wait_for(Reject)]
        got = yield env.any_of([env.timeout(deadline - env.now), *waits])
        for value in got.values():
            if isinstance(value, Notice) and value.own.seq == msg.seq:
                won = value.executed
                kind = "query " if won.command.name in QUERIES else ""
                return "cleared", f"{kind}{won.command} from {won.sender.name}"
            if isinstance(value, Reject) and value.command == msg.command and not executed:
                return "refused", value.reason
            if not isinstance(value, Broadcast):
                continue
            if not executed and value.sender == ctx.name and value.command == msg.command:
                executed = True
                deadline = env.now + expected + 2.0
                if value.state == "IDLE":  # the motion ended before its broadcast went out
                    return "done", ""
                if value.state == "FAULT":
                    return "fault", "the robot is in FAULT"
            elif executed:
                name = value.command.name
                if value.sender == "robot" and name == "DONE":
                    return "done", ""
                if name == "BUMP":
                    return "fault", "a bumper touched an obstacle"
                if value.sender != ctx.name and name not in QUERIES:
                    return "interrupted", f"{value.command} from {value.sender}"


def rest(ctx: ClientContext, *, timeout: float = 5.0) -> Gen:
    """Wait until the broadcast state is IDLE; return ``True``, or ``False`` on FAULT/timeout."""
    env = ctx.env
    deadline = env.now + timeout
    while ctx.state != "IDLE":
        if ctx.state == "FAULT" or env.now >= deadline:
            return False
        yield env.any_of([ctx.next_broadcast(), env.timeout(deadline - env.now)])
    return True


def where(ctx: ClientContext, *, tries: int = 5) -> Gen:
    """GET-POSITION through the server, asked again if a query is cleared while at rest.

    Returns ``(position, "")``, or ``(None, reason)`` when the robot started moving
    meanwhile or every one of ``tries`` queries was cleared.
    """
    for _ in range(tries):
        pos: Position | None = yield from ctx.ask("GET-POSITION")
        if pos is not None:
            return pos, ""
        if ctx.state != "IDLE":
            return None, f"the robot started moving (state {ctx.state})"
        yield ctx.env.timeout(ctx.decision_time)
    return None, f"GET-POSITION was cleared {tries} times in favour of other commands"


def moved(a: Position, b: Position) -> bool:
    """Whether the robot moved between two positions (by more than 1 mm or 0.01 degree)."""
    return math.hypot(a.x - b.x, a.y - b.y) > 1e-3 or abs(a.heading - b.heading) > 1.7e-4
