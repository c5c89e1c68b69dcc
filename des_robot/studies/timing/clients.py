"""The two control schemes' clients: one central controller, or logical sensors in parallel.

Both schemes use the same decision (the model's reaction table, the paper's Table 1 on the
LABMATE, its turns mirrored where the model's reaction says so) and the same navigation
rule, so that they differ only in how the work is spread over processes:

- :func:`central_controller` is the paper's conventional strategy (Section 5): one process
  that reads every transducer one after another, interprets each reading, decides and issues
  one command per pass.
- :func:`parallel_avoidance` is the commanding sensor of the distributed scheme: one process
  per logical sensor the model wires into its table (four on the LABMATE) runs in
  parallel, each reading and interpreting its own transducers and
  telling the result to the avoidance decider (they "communicate with each other"), which
  sends what Table 1 answers; :func:`feedback_navigator` is the general controller beside it.
"""

from __future__ import annotations

from collections.abc import Generator, Mapping, Sequence
from typing import Any, cast

import simpy

from des_robot.core.commands import Command
from des_robot.core.interpretation import Bands
from des_robot.core.sensors import LogicalSensor
from des_robot.core.table import DecisionTable
from des_robot.runtime.clients import Sticky, table1_reaction
from des_robot.runtime.context import ClientContext
from des_robot.studies.timing.sensing import (
    SensorCosts,
    firing_order,
    fresh_pass,
    read_serially,
)

__all__ = ["central_controller", "feedback_navigator", "navigation_command",
           "parallel_avoidance"]

Process = Generator[simpy.Event, Any, None]

def navigation_command(ctx: ClientContext) -> Command:
    """The navigation rule of both schemes: forward at rest, else ask for feedback.

    At rest (the automaton's initial state) it is the command the robot binds to
    ``forward`` (GO-FRWD 0 on the LABMATE), else the one bound to ``get-position``. The
    position query is the general controller's feedback (paper, Section 3.2); it is
    accepted in every state and changes nothing, so issuing it every cycle never undoes a
    manoeuvre, whatever the state is by the time it is executed.
    """
    if ctx.state == ctx.rest:
        return ctx.commands.make(ctx.bound("forward"), 0)
    return ctx.commands.make(ctx.bound("get-position"))


def central_controller(ctx: ClientContext, *, table: DecisionTable,
                       inputs: Mapping[str, LogicalSensor], bands: Mapping[str, Bands],
                       costs: SensorCosts, t_m: float, mirror: bool = True,
                       angle: float | None = None,
                       groups: Sequence[Sequence[int]] = (),
                       begin: float | None = None) -> Process:
    """The central controller: read all, interpret all, decide, command; one after another.

    Each pass waits for an echo newer than the previous pass's start, reads every transducer
    of the ring in the order the ring fires them (``groups``, the firing schedule's groups;
    ``costs.read`` each over the run's one link with ``costs.io == "serial"``, all at once
    with ``"parallel"``; no processor), then holds a processor for
    ``N * costs.interpret`` plus its decision time ``t_d`` while it interprets the readings
    through T (per logical sensor, with hysteresis) and decides: Table 1's reaction in
    FORWARD or BACKWARD, else the navigation rule (:func:`navigation_command`). It sends
    the command and waits for the server's answer before the next pass, so it issues exactly
    one command per pass. ``inputs`` maps Table 1's input columns to logical sensors,
    ``bands`` the same columns to their interpretations. With ``begin`` (seconds, >= 0) the
    first pass starts at that instant whatever the ring has done (the timed network's
    ``boot``, a witness's phase), else at the first echo.
    """
    states = table.domains.get("state", ())
    trackers = {col: bands[col].tracker() for col in inputs}
    everyone = firing_order(range(len(ctx.bus.current())), groups)
    work = len(everyone) * costs.interpret + ctx.decision_time
    sticky: Sticky = None
    start = 0.0
    if begin is not None:
        yield ctx.env.timeout(begin)
    while True:
        if begin is not None:  # the first pass of a set phase: now, fresh or not
            start, begin = float(ctx.env.now), None
        else:
            start = yield from fresh_pass(ctx, t_m, start)
        values = yield from read_serially(ctx, everyone, costs.read, costs.io)
        yield ctx.decide(work)
        events = {col: trackers[col].update(ls.read(values)) for col, ls in inputs.items()}
        state = ctx.state
        cmd = None
        if state in states:
            cmd, sticky = table1_reaction(ctx, table, state, events, sticky, mirror=mirror,
                                          angle=angle)
        if cmd is None:
            cmd = navigation_command(ctx)
        yield from ctx.outcome(ctx.send(cmd))


class Board:
    """Where the logical sensors post their latest events for the avoidance decider."""

    def __init__(self, env: simpy.Environment, latency: float) -> None:
        self.env = env
        self.latency = latency
        self.labels: dict[str, str] = {}
        """Latest event per input column, as the decider knows it."""
        self._posted: simpy.Event = env.event()

    def post(self, column: str, label: str) -> None:
        """Tell the decider ``label`` for ``column``; it arrives one message latency later."""
        ev = self.env.timeout(self.latency, (column, label))
        ev.callbacks.append(self._arrive)

    def _arrive(self, event: simpy.Event) -> None:
        column, label = cast("tuple[str, str]", event.value)
        self.labels[column] = label
        done, self._posted = self._posted, self.env.event()
        done.succeed(column)

    def posted(self) -> simpy.Event:
        """An event for the next post to arrive."""
        return self._posted


def logical_sensor(ctx: ClientContext, board: Board, columns: Mapping[str, Bands],
                   sensor: LogicalSensor, costs: SensorCosts, t_m: float,
                   groups: Sequence[Sequence[int]] = ()) -> Process:
    """One logical sensor of the distributed scheme: its own transducers only, in a loop.

    Each pass waits for an echo newer than the previous pass's start, reads the sensor's
    transducers as the central controller reads the ring (in firing order, over the run's
    one link shared with the other logical sensors with ``costs.io == "serial"``, all at
    once with ``"parallel"``), interprets them on a processor (``k * costs.interpret``) and
    posts the event of each table input it feeds (``columns``: input -> its
    interpretation; one input on the LABMATE) to the board.
    """
    trackers = {col: bands.tracker() for col, bands in columns.items()}
    work = len(sensor.sensors) * costs.interpret
    mine = firing_order(sensor.sensors, groups)
    start = 0.0
    while True:
        start = yield from fresh_pass(ctx, t_m, start)
        values = yield from read_serially(ctx, mine, costs.read, costs.io)
        yield ctx.decide(work)
        reading = sensor.read(values)
        for col, tracker in trackers.items():
            board.post(col, tracker.update(reading))


def parallel_avoidance(ctx: ClientContext, *, table: DecisionTable,
                       inputs: Mapping[str, LogicalSensor], bands: Mapping[str, Bands],
                       costs: SensorCosts, t_m: float, latency: float, mirror: bool = True,
                       angle: float | None = None,
                       groups: Sequence[Sequence[int]] = (),
                       begin: float | None = None) -> Process:
    """The distributed scheme's commanding sensor: the logical sensors and a decider.

    It starts one :func:`logical_sensor` process per logical sensor that feeds the table's
    inputs (``inputs``: input -> logical sensor; the LABMATE's four, one per side, or
    however many a model wires); they post their events to a board with the message latency.
    The decider itself, in FORWARD or BACKWARD, whenever the state or the events differ from
    what it last decided on, takes its decision time (on a processor) and sends Table 1's
    answer, if any, then waits for the server's answer; it looks at the board again at once
    after each decision, and otherwise waits for the next post or broadcast.
    """
    env = ctx.env
    board = Board(env, latency)
    fed: dict[str, dict[str, Bands]] = {}
    for col, ls in inputs.items():
        fed.setdefault(ls.name, {})[col] = bands[col]
    for name, columns in fed.items():
        sensor = next(ls for ls in inputs.values() if ls.name == name)
        env.process(logical_sensor(ctx, board, columns, sensor, costs, t_m, groups))
    states = table.domains.get("state", ())
    sticky: Sticky = None
    last: tuple[str, tuple[str, ...]] | None = None
    while True:
        state = ctx.state
        if state not in states:
            last = None
        events = dict(board.labels)
        key = (state, tuple(events.get(c, "") for c in inputs))
        if state not in states or len(events) < len(inputs) or key == last:
            # nothing new to decide on (news that came while deciding is looked at above)
            yield env.any_of([board.posted(), ctx.next_broadcast()])
            continue
        last = key
        yield ctx.decide()
        cmd, sticky = table1_reaction(ctx, table, state, events, sticky, mirror=mirror,
                                      angle=angle)
        if cmd is None or ctx.state != state:  # nothing to do, or the news overtook us
            continue
        yield from ctx.outcome(ctx.send(cmd))
        last = None


def feedback_navigator(ctx: ClientContext) -> Process:
    """The distributed scheme's general controller: the navigation rule, one command a cycle.

    It takes its decision time (on a processor), sends :func:`navigation_command` and waits
    for the answer, over and over.
    """
    env = ctx.env
    while True:
        t0 = env.now
        yield ctx.decide()
        yield from ctx.outcome(ctx.send(navigation_command(ctx)))
        if env.now == t0:  # no time passed (zero latencies): never loop on the spot
            yield ctx.next_broadcast()
