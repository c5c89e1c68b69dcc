"""The paper's clients as SimPy processes: collision avoidance, simple navigator, goal-directed."""

from __future__ import annotations

import math
from collections.abc import Callable, Generator, Mapping, Sequence
from typing import Any

import numpy as np
import simpy

from des_robot.core.commands import Command
from des_robot.core.interpretation import Bands
from des_robot.core.table import DecisionTable, OneOf
from des_robot.geometry.kinematics import wrap_angle
from des_robot.runtime.context import ClientContext
from des_robot.runtime.messages import Position
from des_robot.trace import kinds

__all__ = ["MIRROR", "Sticky", "collision_avoidance", "goal_directed", "navigator",
           "table1_reaction", "turn_as"]

Process = Generator[simpy.Event, Any, None]
Sticky = tuple[int, Command] | None
"""The row of the last alternative (TURN-L/R) taken and the choice made, or ``None``."""

MIRROR = {"TURN-LEFT": "TURN-RIGHT", "TURN-RIGHT": "TURN-LEFT"}
"""Swap of the turn commands (see ``collision_avoidance(mirror=...)``)."""

TURNING = ("RIGHT", "LEFT")

STRAIGHT = ("GO-FRWD", "GO-BKWD")
"""The straight motions, whose argument 0 means "until another command"."""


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
                    angle: float | None = None, swap: Mapping[str, str] = MIRROR,
                    prefer: Callable[[OneOf], Command | None] | None = None
                    ) -> tuple[Command | None, Sticky]:
    """What ``table`` answers for ``state`` and the logical sensors' ``events``.

    An alternative (TURN-L/R) is resolved by ``prefer`` when it names one, else drawn with
    the client's seeded generator, then kept while the same row answers (``sticky``); the
    turn is then mirrored or given ``angle`` by :func:`turn_as`. Returns the command
    (``None`` for none) and the choice to keep.
    """
    values = {"state": state, **events}
    row = table.row_for(values)
    out = table.lookup(values)
    if isinstance(out, OneOf) and sticky is not None and sticky[0] == row:
        cmd: Command | None = sticky[1]  # keep turning the way we chose
    else:
        chosen = prefer(out) if prefer is not None and isinstance(out, OneOf) else None
        cmd = chosen if chosen is not None else table.decide(values, rng=ctx.rng)
        sticky = (row, cmd) if isinstance(out, OneOf) and cmd is not None and \
            row is not None else None
    if cmd is not None:
        cmd = turn_as(ctx, cmd, mirror=mirror, angle=angle, swap=swap)
    return cmd, sticky


def collision_avoidance(ctx: ClientContext, table: DecisionTable, *,
                        inputs: Mapping[str, str], mirror: bool = False,
                        angle: float | None = None, swap: Mapping[str, str] = MIRROR,
                        close: Mapping[str, str] | None = None,
                        reply_timeout: float = 2.0,
                        straight: float | None = None,
                        ahead: Mapping[str, str] | None = None,
                        open_side: float | None = None,
                        ahead_angle: float | None = None,
                        open_order: Mapping[str, tuple[Sequence[int], Sequence[int]]]
                        | None = None,
                        open_free: float | None = None,
                        balance_by: str = "row",
                        sides: tuple[str, str] | None = None,
                        bands: Mapping[str, Bands] | None = None) -> Process:
    """The commanding sensor of the paper's Section 5.2.

    ``inputs`` maps each input of ``table`` but ``state`` to the logical sensor that feeds
    it (the model's wiring, :meth:`~des_robot.core.model.Model.inputs_of`); ``swap`` maps
    each turn command to its opposite; ``close`` maps each input to the label of its
    interpretation's lowest band (``"c"`` for all when omitted), for the deadlock record.

    After every complete scan, and whenever a broadcast changes the state (the state is an
    input of the table too: a robot set going towards an obstacle close ahead is answered at
    once, not a scan later), it reads the four logical sensors as intelligent sensors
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

    ``straight`` (the command's unit, inches for the LABMATE) bounds the table's GO-FRWD and
    GO-BKWD, which it gives without a distance ("until another command"): a bounded
    reaction ends, so the priority the server holds for it is released and the other
    clients take over again; an unbounded one would keep them out until the next reaction.

    ``ahead`` maps a state to the input that looks where the robot goes in it (``d_frwd``
    in FORWARD, ``d_bkwd`` in BACKWARD for Table 1), and ``sides`` names the left and the
    right input (``d_left``, ``d_right``): both come from the model (the recipe,
    :func:`des_robot.experiments.recipes.collision_avoidance`). ``balance_by="answer"``
    keys "answered once" by the table's answer instead of its row. ``bands`` (input ->
    interpretation) makes the client read those inputs through its own interpretations
    (with hysteresis) instead of the model's. When ``ahead`` is
    given, a row whose ``ahead`` input reads far
    (the sides are being balanced, nothing is in the way) is answered once, when the
    readings enter it, and not again until they leave it: a balancing turn takes effect by
    moving, and answering the same side reading again before the robot has moved turns it
    on the spot until it faces the other wall. Rows with something ahead are answered
    after every scan, as long as they last. ``None`` answers every row after every scan.

    ``open_side`` (metres) resolves TURN-L/R towards the more open side: the side whose
    transducers read farther on average (the dumb-sensor view of the two logical sensors),
    when the two averages differ by more than ``open_side``; otherwise the seeded draw
    chooses. Both sides read far whenever the table offers the choice, so the close/far
    events cannot tell them apart; the raw readings can (the open leg at a corner).

    ``open_free`` (metres), with ``open_order``, comes first: ``open_order`` maps a state
    to the side transducers a turn-left and a turn-right bring ahead, each nearest the way
    ahead first; the turn that brings a transducer reading at least ``open_free`` ahead
    sooner is taken (the smaller turn that frees the way ahead). When both reach one at
    the same step, or neither, the average rule above decides.

    ``ahead_angle`` (degrees), with ``ahead``, replaces the turning angle of rows with
    something close ahead; ``angle`` then applies to the balancing rows only.
    """

    def prefer(alts: OneOf) -> Command | None:
        # a table without side inputs is left to the seeded draw
        if sides is None or (open_side is None and open_free is None):
            return None
        ring = ctx.bus.current()
        # ``state`` is the state of the look being answered (set in the loop below)
        order = open_order.get(state) if open_order is not None else None
        if order is not None and open_free is not None:
            # the smaller turn that brings a transducer reading open_free metres ahead
            first = [next((k for k, i in enumerate(idx) if ring[i] >= open_free), len(idx))
                     for idx in order]
            if first[0] != first[1]:
                want = ctx.bound("turn-left") if first[0] < first[1] else ctx.bound("turn-right")
                return next((o for o in alts.options
                             if turn_as(ctx, o, mirror=mirror).name == want), None)
        if open_side is None:
            return None
        left, right = (float(np.mean(ring[list(ctx.sensors[inputs[k]].sensors)]))
                       for k in sides)
        if abs(left - right) <= open_side:
            return None
        want = ctx.bound("turn-left") if left > right else ctx.bound("turn-right")
        return next((o for o in alts.options if turn_as(ctx, o, mirror=mirror).name == want),
                    None)

    states = table.domains.get("state", ())
    own = {k: b.tracker() for k, b in bands.items()} if bands else None
    stuck = False
    sticky: Sticky = None
    answered: tuple[str, int | str | None] | None = None  # the balancing row (or answer)
    seen = ctx.state  # the state of the last look
    while True:
        scan, news = ctx.next_scan(), ctx.next_broadcast()
        yield ctx.env.any_of([scan, news])
        state = ctx.state
        if not scan.triggered and state == seen:
            continue  # news that changed nothing: wait for the readings
        seen = state
        if state not in states:
            continue
        if own is None:
            events = ctx.events(inputs)
        else:
            ring = ctx.bus.current()
            events = {k: own[k].update(ctx.sensors[inputs[k]].read(ring)) if k in own
                      else ctx.event(inputs[k]) for k in inputs}
        all_close = all(v == (close[k] if close else "c") for k, v in events.items())
        if all_close and not stuck:  # the paper's deadlock: close on every side
            ctx.trace.emit(ctx.env.now, kinds.DEADLOCK, client=ctx.name, state=state)
        stuck = all_close
        turn = angle
        if ahead is not None:
            values = {"state": state, **events}
            key = (state, table.row_for(values) if balance_by == "row"
                   else str(table.lookup(values)))
            look = ahead.get(state, "")
            label = close.get(look, "c") if close else "c"
            if events.get(look, label) == label:
                answered = None  # something ahead: answer every scan
                turn = angle if ahead_angle is None else ahead_angle
            elif key == answered:
                continue  # answered already; the robot has to move first
            else:
                answered = key
        yield ctx.decide()
        cmd, sticky = table1_reaction(ctx, table, state, events, sticky, mirror=mirror,
                                      angle=turn, swap=swap, prefer=prefer)
        if cmd is None or ctx.state != state:  # nothing to do, or the news overtook us
            continue
        if straight is not None and cmd.name in STRAIGHT and not cmd.arg:
            cmd = ctx.commands.make(cmd.name, straight)
        # one reaction at a time: scans that arrive before the server has answered describe
        # the robot before the reaction, so they would only repeat it
        yield from ctx.outcome(ctx.send(cmd), timeout=reply_timeout)


def navigator(ctx: ClientContext, *, period: float = 1.0, command: str = "GO-FRWD") -> Process:
    """The simple navigator of experiment 1: it "always sends the command GO-FRWD".

    Every ``period`` seconds, whatever the broadcast state, it takes its decision time and
    sends ``GO-FRWD 0`` (keep moving forward). It never looks at the state or the sensors:
    that a GO-FRWD does not cut a turn of collision avoidance short is the server's doing
    (the running motion's priority is held, :mod:`des_robot.runtime.server`), and that it
    is refused in FAULT the controller's.
    """
    due = ctx.env.now
    while True:
        yield ctx.decide()
        ctx.send(command, 0)
        due += period
        if due > ctx.env.now:
            yield ctx.env.timeout(due - ctx.env.now)
        else:  # a decision longer than the period: the next one at once
            due = ctx.env.now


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
    diff = wrap_angle(angles - desired)
    diff = np.where(ok, np.abs(diff), np.inf)
    return float(wrap_angle(angles[int(diff.argmin())]))


def goal_directed(ctx: ClientContext, goal: tuple[float, float], *, reach: float = 0.5,
                  tolerance: float = math.radians(20.0), period: float = 4.0,
                  step: float | None = None,
                  on_goal: Callable[[float], None] | None = None) -> Process:
    """The goal-directed client of experiment 2: updates the direction towards ``goal``.

    Every ``period`` seconds it asks for the position with GET-POSITION (through the
    server, like any command). Within ``reach`` metres of the goal it sends STOP, calls
    ``on_goal(t)`` and ends. Otherwise, when the goal's bearing is more than ``tolerance``
    (rad) off the heading, it sends the turn that points the robot at the goal (at most
    ``step`` rad of it, when given). That is all
    it does: it never reads the sonar and never sends GO-FRWD (the navigator moves the
    robot). Avoiding the obstacles on the way is left to collision avoidance, whose higher
    priority the server holds while its reaction runs (the paper's "burden" lifted).
    """
    gx, gy = goal
    while True:
        pos: Position | None = yield from ctx.ask("GET-POSITION")
        if pos is None:  # cleared in favour of another command: try again shortly
            yield ctx.env.timeout(period / 4)
            continue
        dist = math.hypot(gx - pos.x, gy - pos.y)
        if dist <= reach:
            ctx.send("STOP")
            if on_goal is not None:
                on_goal(ctx.env.now)
            return
        bearing = math.atan2(gy - pos.y, gx - pos.x) - pos.heading
        bearing = wrap_angle(bearing)
        yield ctx.decide()
        if abs(bearing) > tolerance:
            name = "TURN-LEFT" if bearing > 0 else "TURN-RIGHT"
            turn = abs(bearing) if step is None else min(abs(bearing), step)
            ctx.send(ctx.commands.make(name, round(math.degrees(turn), 3)))
        yield ctx.env.timeout(period)
