"""The paper's clients as SimPy processes: collision avoidance, simple navigator, goal-directed."""

from __future__ import annotations

import math
from collections.abc import Callable, Generator, Mapping
from typing import Any

import numpy as np
import simpy

from des_robot.core.commands import Command
from des_robot.core.table import DecisionTable, OneOf
from des_robot.runtime.context import ClientContext
from des_robot.runtime.messages import Position

__all__ = ["MIRROR", "Sticky", "collision_avoidance", "goal_directed", "navigator",
           "table1_reaction", "turn_as"]

Process = Generator[simpy.Event, Any, None]
Sticky = tuple[int, Command] | None
"""The row of the last alternative (TURN-L/R) taken and the choice made, or ``None``."""

MIRROR = {"TURN-LEFT": "TURN-RIGHT", "TURN-RIGHT": "TURN-LEFT"}
"""Swap of the turn commands (see ``collision_avoidance(mirror=...)``)."""

TURNING = ("RIGHT", "LEFT")


def turn_as(ctx: ClientContext, cmd: Command, *, mirror: bool = False,
            angle: float | None = None, swap: Mapping[str, str] = MIRROR) -> Command:
    """``cmd``, with the turns swapped if ``mirror`` and turned by ``angle``.

    ``swap`` maps each turn command to its opposite (TURN-LEFT and TURN-RIGHT by default);
    ``angle`` (degrees) replaces a turn's own angle; other commands pass unchanged.
    """
    if cmd.name in swap and (mirror or angle is not None):
        name = swap[cmd.name] if mirror else cmd.name
        cmd = ctx.commands.make(name, cmd.arg if angle is None else angle)
    return cmd


def table1_reaction(ctx: ClientContext, table: DecisionTable, state: str,
                    events: Mapping[str, str], sticky: Sticky, *, mirror: bool = False,
                    angle: float | None = None, swap: Mapping[str, str] = MIRROR
                    ) -> tuple[Command | None, Sticky]:
    """What ``table`` answers for ``state`` and the logical sensors' ``events``.

    An alternative (TURN-L/R) is drawn with the client's seeded generator, then kept while
    the same row answers (``sticky``); the turn is then mirrored or given ``angle`` by
    :func:`turn_as`. Returns the command (``None`` for none) and the choice to keep.
    """
    values = {"state": state, **events}
    row = table.row_for(values)
    out = table.lookup(values)
    if isinstance(out, OneOf) and sticky is not None and sticky[0] == row:
        cmd: Command | None = sticky[1]  # keep turning the way we chose
    else:
        cmd = table.decide(values, rng=ctx.rng)
        sticky = (row, cmd) if isinstance(out, OneOf) and cmd is not None and \
            row is not None else None
    if cmd is not None:
        cmd = turn_as(ctx, cmd, mirror=mirror, angle=angle, swap=swap)
    return cmd, sticky


def collision_avoidance(ctx: ClientContext, table: DecisionTable, *,
                        inputs: Mapping[str, str], mirror: bool = False,
                        angle: float | None = None, swap: Mapping[str, str] = MIRROR,
                        close: Mapping[str, str] | None = None,
                        reply_timeout: float = 2.0) -> Process:
    """The commanding sensor of the paper's Section 5.2.

    ``inputs`` maps each input of ``table`` but ``state`` to the logical sensor that feeds
    it (the model's wiring, :meth:`~des_robot.core.model.Model.inputs_of`); ``swap`` maps
    each turn command to its opposite; ``close`` maps each input to the label of its
    interpretation's lowest band (``"c"`` for all when omitted), for the deadlock record.

    After every complete scan it reads the four logical sensors as intelligent sensors
    (close/far through T), takes ``t_d`` to decide, and sends what the reaction table F gives
    for the broadcast state, if anything, then waits for the server to execute or clear it
    before reacting again. States outside the table's ``state`` column (IDLE,
    turning, FAULT) get no reaction, as in the paper ("always enough space to rotate").

    ``mirror=True`` swaps TURN-LEFT and TURN-RIGHT in the table's answers: read with the
    usual meaning of left and right, the printed Table 1 turns towards the close side (see
    ``docs/model.md``); the swap turns away from it. ``angle`` (degrees) replaces the
    table's turning angle. Alternatives (TURN-L/R) are drawn with the client's seeded
    generator and then kept while the same row keeps answering, so that a blocked front is
    turned away from in one direction instead of left, right, left. It waits at most
    ``reply_timeout`` seconds for the server's answer (on a lossy link the command or its
    answer may never come; see ``docs/reliability.md``).
    """
    states = table.domains.get("state", ())
    stuck = False
    sticky: Sticky = None
    while True:
        yield ctx.next_scan()
        state = ctx.state
        if state not in states:
            continue
        events = ctx.events(inputs)
        all_close = all(v == (close[k] if close else "c") for k, v in events.items())
        if all_close and not stuck:  # the paper's deadlock: close on every side
            ctx.trace.emit(ctx.env.now, "deadlock", client=ctx.name, state=state)
        stuck = all_close
        yield ctx.decide()
        cmd, sticky = table1_reaction(ctx, table, state, events, sticky, mirror=mirror,
                                      angle=angle, swap=swap)
        if cmd is None or ctx.state != state:  # nothing to do, or the news overtook us
            continue
        # one reaction at a time: scans that arrive before the server has answered describe
        # the robot before the reaction, so they would only repeat it
        yield from ctx.outcome(ctx.send(cmd), timeout=reply_timeout)


def navigator(ctx: ClientContext, *, period: float = 1.0, command: str = "GO-FRWD") -> Process:
    """The simple navigator: always asks to go forward.

    Whenever the broadcast state says the robot is at rest (IDLE), it takes its decision
    time and, if the robot is still at rest, sends ``GO-FRWD 0``; it looks again every
    ``period`` seconds and whenever another client's command leaves the robot at rest. It
    never interrupts a turn or a fault: a GO-FRWD in RIGHT or LEFT would stop the turn.
    """
    while True:
        if ctx.state == ctx.rest:
            yield ctx.decide()
            if ctx.state == ctx.rest:
                yield from ctx.outcome(ctx.send(command, 0), timeout=period)
        yield from ctx.pause(period)


def free_direction(ranges: np.ndarray, angles: np.ndarray, desired: float, *,
                   clear: float, side: float = 1.0) -> float | None:
    """The transducer direction nearest ``desired`` that reads ``clear`` metres free.

    Both neighbouring beams must read at least ``side`` metres too, which widens the tested
    corridor so that a gap the beam fits through but the robot does not is not taken.
    Angles are relative to the heading (rad); returns ``None`` when no direction is clear.
    """
    ok = (ranges >= clear) & (np.roll(ranges, 1) >= side) & (np.roll(ranges, -1) >= side)
    if not ok.any():
        return None
    diff = (angles - desired + math.pi) % (2 * math.pi) - math.pi
    diff = np.where(ok, np.abs(diff), np.inf)
    return float((angles[int(diff.argmin())] + math.pi) % (2 * math.pi) - math.pi)


def goal_directed(ctx: ClientContext, goal: tuple[float, float], *, reach: float = 0.5,
                  heading_tolerance: float = math.radians(40.0), period: float = 1.0,
                  hold_off: float = 1.0, clear: float = 2.0,
                  yield_to: tuple[str, ...] = ("collision-avoidance",),
                  angles: np.ndarray | None = None,
                  on_goal: Callable[[float], None] | None = None) -> Process:
    """The goal-directed client of experiment 2: steers towards ``goal``.

    Every ``period`` seconds, and when another client's command leaves the robot at rest,
    it asks for the position with GET-POSITION (through the server, like any command).
    Within ``reach`` metres of the goal it sends STOP, calls ``on_goal(t)`` and ends.
    Otherwise, as a general controller with the ring as dumb-sensor feedback, it picks the
    clear direction nearest the goal's bearing (:func:`free_direction`; clear means at least
    ``clear`` metres, or the goal's distance if nearer) and sends a turn towards it when
    that exceeds ``heading_tolerance``, else GO-FRWD. It leaves the robot alone while a turn
    is in progress and for ``hold_off`` seconds after a command of a client in ``yield_to``
    was executed, so an avoiding manoeuvre is not undone at once (paper, Section 5.4).
    ``angles`` are the transducer axes relative to the heading (rad).
    """
    gx, gy = goal
    axes = np.asarray(angles if angles is not None else
                      2 * math.pi * np.arange(len(ctx.ring())) / len(ctx.ring()))
    if ctx.bus.scans == 0:
        yield ctx.next_scan()  # no feedback before the ring has fired once
    while True:
        pos: Position | None = yield from ctx.ask("GET-POSITION")
        if pos is None:  # cleared in favour of another command: try again shortly
            yield from ctx.pause(period / 4)
            continue
        dist = math.hypot(gx - pos.x, gy - pos.y)
        if dist <= reach:
            ctx.send("STOP")
            if on_goal is not None:
                on_goal(ctx.env.now)
            return
        bearing = math.atan2(gy - pos.y, gx - pos.x) - pos.heading
        bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
        yield ctx.decide()
        avoided = max((ctx.heard.get(n, -math.inf) for n in yield_to), default=-math.inf)
        if ctx.state not in TURNING and ctx.env.now - avoided >= hold_off:
            way = free_direction(ctx.ring(), axes, bearing, clear=min(clear, dist))
            if way is not None and abs(way) > heading_tolerance:
                name = "TURN-LEFT" if way > 0 else "TURN-RIGHT"
                ctx.send(ctx.commands.make(name, round(math.degrees(abs(way)), 3)))
            elif way is not None and ctx.state != "FORWARD":
                ctx.send("GO-FRWD", 0)
        yield from ctx.pause(period)
