"""The paper's clients as SimPy processes: collision avoidance, simple navigator, goal-directed."""

from __future__ import annotations

import math
from collections.abc import Callable, Generator, Mapping
from typing import Any

import numpy as np
import simpy

from des_robot.core.commands import Command
from des_robot.core.table import DecisionTable, OneOf
from des_robot.geometry.kinematics import wrap_angle
from des_robot.runtime.avoidance import AvoidanceConfig
from des_robot.runtime.context import Context
from des_robot.runtime.messages import Position
from des_robot.trace import kinds

__all__ = ["TURNS", "Sticky", "avoid_collisions", "goal_directed",
           "navigator", "table1_reaction", "turn_as"]

Process = Generator[simpy.Event, Any, None]
Sticky = tuple[int, Command] | None
"""The row of the last alternative (TURN-L/R) taken and the choice made, or ``None``."""

TURNS = {"turn-left": "turn-right", "turn-right": "turn-left"}
"""Each turning drive action and its opposite: ``mirror`` swaps the commands bound to them."""

STRAIGHT = frozenset({"forward", "backward"})
"""The straight drive actions, whose commands' argument 0 means "until another command"."""

DRIVES = frozenset({*STRAIGHT, *TURNS})
"""The drive actions that set the robot moving."""

def turn_as(ctx: Context, cmd: Command, *, mirror: bool = False,
            angle: float | None = None, swap: Mapping[str, str] | None = None) -> Command:
    """``cmd``, with the turns swapped if ``mirror`` and turned by ``angle``.

    ``swap`` maps each turn command to its opposite; by default the commands the robot binds
    to ``turn-left`` and ``turn-right`` (:data:`TURNS`; a robot that binds only one of them
    has nothing to swap). ``angle`` (degrees) replaces a turn's own angle; other commands
    pass unchanged.
    """
    if not mirror and angle is None:
        return cmd
    if swap is None:
        action = ctx.actions.get(cmd.name)
        if action not in TURNS:
            return cmd
        other = next((c for c, a in ctx.actions.items() if a == TURNS[action]), None)
        if other is None:
            return cmd
    elif cmd.name in swap:
        other = swap[cmd.name]
    else:
        return cmd
    name = other if mirror else cmd.name
    return ctx.commands.make(name, cmd.arg if angle is None else angle)


def table1_reaction(ctx: Context, table: DecisionTable, state: str,
                    events: Mapping[str, str], sticky: Sticky, *, mirror: bool = False,
                    angle: float | None = None, swap: Mapping[str, str] | None = None,
                    prefer: Callable[[OneOf], Command | None] | None = None
                    ) -> tuple[Command | None, Sticky]:
    """What ``table`` answers for ``state`` and the logical sensors' ``events``.

    An alternative (TURN-L/R) is resolved by ``prefer`` when it names one, else drawn with
    the client's seeded generator, then kept while the same row answers (``sticky``); the
    turn is then mirrored or given ``angle`` by :func:`turn_as`. Returns the command
    (``None`` for none) and the choice to keep.
    """
    values = {"state": state, **events}
    row, out = table.answer(values)
    if isinstance(out, OneOf) and sticky is not None and sticky[0] == row:
        cmd: Command | None = sticky[1]  # keep turning the way we chose
    else:
        chosen = prefer(out) if prefer is not None and isinstance(out, OneOf) else None
        cmd = chosen if chosen is not None else table.resolve(out, rng=ctx.rng)
        sticky = (row, cmd) if isinstance(out, OneOf) and cmd is not None and \
            row is not None else None
    if cmd is not None:
        cmd = turn_as(ctx, cmd, mirror=mirror, angle=angle, swap=swap)
    return cmd, sticky


def avoid_collisions(ctx: Context, config: AvoidanceConfig) -> Process:
    """The commanding sensor of the paper's Section 5.2, with the options of ``config``.

    After every complete scan, and whenever a broadcast changes the state (the state is an
    input of the table too: a robot set going towards an obstacle close ahead is answered at
    once, not a scan later), it reads the table's logical sensors as intelligent sensors
    (close/far through T), takes ``t_d`` to decide, and sends what the reaction table F gives
    for the broadcast state, if anything, then waits for the server to execute or clear it
    (at most ``config.reply_timeout`` seconds: on a lossy link the command or its answer may
    never come; see ``docs/reliability.md``) before reacting again. States outside the
    table's ``state`` column (the LABMATE's IDLE, turning, FAULT) get no reaction, as in the
    paper ("always enough space to rotate"), unless ``config.at_rest`` names a state whose
    rows answer at rest while its look-ahead input reads close.

    Alternatives (TURN-L/R) are drawn with the client's seeded generator and then kept
    while the same row keeps answering, so that a blocked front is turned away from in one
    direction instead of left, right, left; the open-side rules of ``config`` choose first
    where they can. A straight reaction given without a distance is bounded by
    ``config.straight``, so that it ends and the other clients take over again.

    With ``config.ahead``, a row whose ``ahead`` input reads far (the sides are being
    balanced, nothing is in the way) is answered once, when the readings enter it, and not
    again until they leave it: a balancing turn takes effect by moving, and answering the
    same side reading again before the robot has moved turns it on the spot until it faces
    the other wall. Rows with something ahead are answered after every scan, as long as they
    last. Every option is documented on :class:`~des_robot.runtime.avoidance.AvoidanceConfig`;
    :func:`des_robot.experiments.recipes.collision_avoidance` builds it from the model.
    """
    table, inputs = config.table, config.inputs
    # each input's lowest label: the model's band, else the first value the table gives it
    close = {k: (config.close or {}).get(k, table.domains[k][0]) for k in inputs}
    mirror, angle, ahead, sides = config.mirror, config.angle, config.ahead, config.sides
    open_side, open_free, open_order = config.open_side, config.open_free, config.open_order
    by_row = config.balance_by == "row"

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
                want = ctx.bound("turn-left" if first[0] < first[1] else "turn-right")
                return next((o for o in alts.options
                             if turn_as(ctx, o, mirror=mirror).name == want), None)
        if open_side is None:
            return None
        left, right = (float(np.mean(ring[list(ctx.sensors[inputs[k]].sensors)]))
                       for k in sides)
        if abs(left - right) <= open_side:
            return None
        want = ctx.bound("turn-left" if left > right else "turn-right")
        return next((o for o in alts.options if turn_as(ctx, o, mirror=mirror).name == want),
                    None)

    states = table.domains.get("state", ())
    bands = config.bands
    own = {k: b.tracker() for k, b in bands.items()} if bands else None
    if own is not None:
        others = {k: v for k, v in inputs.items() if k not in own}
        sensor_of = {k: ctx.sensors[inputs[k]] for k in own}
    straight = {c for c, a in ctx.actions.items() if a in STRAIGHT}
    stuck = False
    sticky: Sticky = None
    answered: tuple[str, int | str | None] | None = None  # the balancing row (or answer)
    seen = ctx.state  # the state of the last look
    rest_look = config.at_rest
    while True:
        scan, news = ctx.next_scan(), ctx.next_broadcast()
        yield ctx.env.any_of([scan, news])
        state = now = ctx.state
        if not scan.triggered and state == seen:
            continue  # news that changed nothing: wait for the readings
        seen = state
        if state not in states:
            if rest_look is None or state != ctx.rest:
                continue
            state = rest_look[0]  # at rest: answered as if moving in that state
        if own is None:
            events = ctx.events(inputs)
        else:  # the inputs with bands of their own, the others through the context's T
            ring = ctx.bus.current()
            rest = ctx.events(others) if others else {}
            events = {k: own[k].update(sensor_of[k].read(ring)) if k in own else rest[k]
                      for k in inputs}
        if now != state and events[rest_look[1]] != close[rest_look[1]]:  # type: ignore[index]
            continue  # at rest with nothing close ahead: the other clients start it
        all_close = all(v == close[k] for k, v in events.items())
        if all_close and not stuck:  # the paper's deadlock: close on every side
            ctx.trace.emit(ctx.env.now, kinds.DEADLOCK, client=ctx.name, state=now)
        stuck = all_close
        turn = angle
        if ahead is not None:
            values = {"state": state, **events}
            key = (state, table.row_for(values) if by_row else str(table.lookup(values)))
            look = ahead.get(state, "")
            if look not in events or events[look] == close[look]:
                answered = None  # something ahead: answer every scan
                turn = angle if config.ahead_angle is None else config.ahead_angle
            elif key == answered:
                continue  # answered already; the robot has to move first
            else:
                answered = key
        yield ctx.decide()
        cmd, sticky = table1_reaction(ctx, table, state, events, sticky, mirror=mirror,
                                      angle=turn, prefer=prefer)
        if cmd is None or ctx.state != now:  # nothing to do, or the news overtook us
            continue
        if now != state and ctx.actions.get(cmd.name) == "stop":
            continue  # at rest already: a stop would only take the server's window
        if config.straight is not None and cmd.name in straight and not cmd.arg:
            cmd = ctx.commands.make(cmd.name, config.straight)
        # one reaction at a time: scans that arrive before the server has answered describe
        # the robot before the reaction, so they would only repeat it
        yield from ctx.outcome(ctx.send(cmd), timeout=config.reply_timeout)


def navigator(ctx: Context, *, period: float = 1.0, command: str | None = None) -> Process:
    """The simple navigator of experiment 1: it "always sends the command GO-FRWD".

    Every ``period`` seconds, whatever the broadcast state, it takes its decision time and
    sends ``command 0`` (keep moving forward): by default the command the robot binds to
    ``forward`` (GO-FRWD on the LABMATE). It never looks at the state or the sensors: that
    a forward command does not cut a turn of collision avoidance short is the server's
    doing (the running motion's priority is held, :mod:`des_robot.runtime.server`), and
    that it is refused in a fault state the controller's.
    """
    if command is None:
        command = ctx.bound("forward")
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


def goal_directed(ctx: Context, goal: tuple[float, float], *, reach: float = 0.5,
                  tolerance: float = math.radians(20.0), period: float = 4.0,
                  step: float | None = None,
                  on_goal: Callable[[float], None] | None = None,
                  near: float | None = None, near_priority: int | None = None) -> Process:
    """The goal-directed client of experiment 2: updates the direction towards ``goal``.

    Every ``period`` seconds it asks for the position with the command the robot binds to
    ``get-position`` (GET-POSITION on the LABMATE; through the server, like any command).
    Within ``reach`` metres of the goal it sends the ``stop`` command, calls ``on_goal(t)``
    and ends. Otherwise, when the goal's bearing is more than ``tolerance`` (rad) off the
    heading, it sends the ``turn-left`` or ``turn-right`` command that points the robot at
    the goal (at most ``step`` rad of it, when given). That is all it does: it never reads
    the sonar and never drives forward (the navigator moves the robot). Avoiding the
    obstacles on the way is left to collision avoidance, whose higher priority the server
    holds while its reaction runs (the paper's "burden" lifted).

    With ``near`` and ``near_priority`` its priority changes with the robot's state: within
    ``near`` metres of the goal (by the last position) it sends with ``near_priority``,
    farther away with its own (:meth:`Context.set_priority`).
    """
    gx, gy = goal
    own = ctx.signature.priority
    where, halt = ctx.bound("get-position"), ctx.bound("stop")
    left, right = ctx.bound("turn-left"), ctx.bound("turn-right")
    while True:
        pos: Position | None = yield from ctx.ask(where)
        if pos is None:  # cleared in favour of another command: try again shortly
            yield ctx.env.timeout(period / 4)
            continue
        dist = math.hypot(gx - pos.x, gy - pos.y)
        if dist <= reach:
            ctx.send(halt)
            if on_goal is not None:
                on_goal(ctx.env.now)
            return
        if near is not None and near_priority is not None:
            ctx.set_priority(near_priority if dist <= near else own)
        bearing = math.atan2(gy - pos.y, gx - pos.x) - pos.heading
        bearing = wrap_angle(bearing)
        yield ctx.decide()
        if abs(bearing) > tolerance:
            name = left if bearing > 0 else right
            turn = abs(bearing) if step is None else min(abs(bearing), step)
            ctx.send(ctx.commands.make(name, round(math.degrees(turn), 3)))
        yield ctx.env.timeout(period)
