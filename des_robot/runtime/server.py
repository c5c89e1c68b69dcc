"""The server (multiplexer): picks one command per selection window by priority.

Timeline of one decision (times relative to the first command of the window)::

    0              W            W+L                 W+L+c+x          W+L+2c+x
    |-- window ----|-- select --|-- to controller --|-- broadcast --->|
    ^ first        ^ closes:    ^ winner sent,      ^ controller      ^ every client
      command        later        losers notified,    done (x: its      knows command
      opens it       arrivals     the rest cleared    stop time etc.)   and new state
                     wait for
                     the next

W is ``Timing.server_window``, L ``Timing.server_latency``, c ``Timing.message_latency``.
While a decision is under way the server is busy; commands that arrive meanwhile wait, and
the next window opens when the current decision is broadcast (or at once, if any wait). With
``stale="clear"`` they are cleared instead, with a notice, when the decision is broadcast.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Generator, Mapping
from typing import Any

import simpy

from des_robot.runtime.channel import Channel
from des_robot.runtime.controller import Controller
from des_robot.runtime.messages import Broadcast, CommandMsg, Notice, Position, Reject
from des_robot.runtime.params import Timing
from des_robot.runtime.trace import Trace
from des_robot.sensors import check_priority

__all__ = ["PriorityFunction", "Server"]

STALE_POLICIES = ("keep", "clear")
"""Commands that arrive while a decision is under way: ``"keep"`` them for the next window
(the default), or ``"clear"`` them with a notice once the decision is broadcast, since they
were decided on before the state changed (the paper's reason for clearing the losers)."""

PriorityFunction = Callable[[CommandMsg, str], int]
"""``f(message, state) -> priority`` for clients whose priority depends on the system state."""


class Server:
    """The multiplexer between clients and the low-level controller.

    Parameters
    ----------
    env : simpy.Environment
    controller : Controller
        Where selected commands go (through a channel with the message latency).
    timing : Timing
        Window, server latency and message latency.
    rng : random.Random
        The run's seeded generator; breaks ties between equal priorities.
    trace : Trace
        Where commands, selections, notices and broadcasts are recorded.
    priorities : mapping client -> PriorityFunction, optional
        Dynamic priorities; other clients keep the priority of their signature.
    """

    def __init__(self, env: simpy.Environment, controller: Controller, timing: Timing,
                 rng: random.Random, trace: Trace,
                 priorities: Mapping[str, PriorityFunction] | None = None,
                 stale: str = "keep") -> None:
        if stale not in STALE_POLICIES:
            raise ValueError(f"stale {stale!r} must be one of {list(STALE_POLICIES)!r}")
        self.stale = stale
        """What happens to commands that arrive while a decision is under way."""
        self.env = env
        self.controller = controller
        self.timing = timing
        self.rng = rng
        self.trace = trace
        self.priorities = dict(priorities or {})
        self.inboxes: dict[str, Channel] = {}
        self.pending: list[CommandMsg] = []
        self.selections = 0
        """Decisions made so far."""
        self.busy_time = 0.0
        """Simulated seconds the server spent deciding (window to broadcast)."""
        self.cleared_stale = 0
        """Commands cleared because they arrived during a decision (``stale="clear"``)."""
        self.max_queue = 0
        """The longest list of commands competing in one window."""
        self._wake: simpy.Event = env.event()
        self._to_controller_latency = timing.message_latency
        self.process = env.process(self._run())

    # -- clients -----------------------------------------------------------------------
    def connect(self, name: str, sink: Callable[[Any], None]) -> Channel:
        """Register a client's inbox; return the channel the client sends its commands on."""
        self.inboxes[name] = Channel(self.env, self.timing.message_latency, sink,
                                     name=f"server->{name}")
        return Channel(self.env, self.timing.message_latency, self._receive,
                       name=f"{name}->server")

    def _receive(self, msg: CommandMsg) -> None:
        self.pending.append(msg)
        if not self._wake.triggered:
            self._wake.succeed()

    def _tell(self, name: str, message: Any) -> None:
        inbox = self.inboxes.get(name)
        if inbox is not None:
            inbox.send(message)

    def broadcast(self, message: Broadcast) -> None:
        """Send ``message`` to every client and record it."""
        c = message.command
        self.trace.emit(self.env.now, "broadcast", command=c.name, arg=c.arg,
                        state=message.state, sender=message.sender)
        # one delivery event for all clients: the same latency on every link
        ev = self.env.timeout(self.timing.message_latency, message)
        ev.callbacks.append(self._deliver_all)

    def _deliver_all(self, event: simpy.Event) -> None:
        for inbox in self.inboxes.values():
            inbox.sent += 1
            inbox.sink(event.value)

    # -- deciding ------------------------------------------------------------------------
    def priority(self, msg: CommandMsg) -> int:
        """The priority ``msg`` competes with now (dynamic if a function is registered)."""
        f = self.priorities.get(msg.sender.name)
        if f is None:
            return msg.sender.priority
        return check_priority(f(msg, self.controller.state), f"priority of {msg.sender.name!r}")

    def select(self, window: list[CommandMsg]) -> tuple[CommandMsg, list[CommandMsg]]:
        """The winner (highest priority, ties by the seeded rng) and the losers."""
        winner, losers, _ = self._select(window)
        return winner, losers

    def _select(self, window: list[CommandMsg]
                ) -> tuple[CommandMsg, list[CommandMsg], list[int]]:
        """Winner, losers, and each message's priority (asked once, in window order)."""
        prios = [self.priority(m) for m in window]
        if len(window) == 1:
            return window[0], [], prios
        best = min(prios)
        top = [m for p, m in zip(prios, window, strict=True) if p == best]
        winner = top[0] if len(top) == 1 else top[self.rng.randrange(len(top))]
        return winner, [m for m in window if m is not winner], prios

    def _run(self) -> Generator[simpy.Event, Any, None]:
        t = self.timing
        while True:
            if not self.pending:
                self._wake = self.env.event()
                yield self._wake
            start = self.env.now
            yield self.env.timeout(t.server_window)
            window, self.pending = self.pending, []
            self.max_queue = max(self.max_queue, len(window))
            if t.server_latency > 0:
                yield self.env.timeout(t.server_latency)
            winner, losers, prios = self._select(window)
            prio = {id(m): p for m, p in zip(window, prios, strict=True)}
            self.selections += 1
            self.trace.emit(self.env.now, "select", client=winner.sender.name,
                            priority=prio[id(winner)], command=winner.command.name,
                            arg=winner.command.arg, seq=winner.seq,
                            losers=[{"client": m.sender.name, "priority": prio[id(m)],
                                     "command": m.command.name, "arg": m.command.arg}
                                    for m in losers])
            for m in losers:
                self.trace.emit(self.env.now, "notice", client=m.sender.name,
                                command=winner.command.name, arg=winner.command.arg)
                self._tell(m.sender.name, Notice(winner, m))
            if self._to_controller_latency > 0:
                yield self.env.timeout(self._to_controller_latency)
            replies: list[tuple[str, Any]] = []
            if self.controller.waits(winner):
                accepted = yield self.env.process(
                    self.controller.execute(winner, replies.append))
            else:  # takes no simulated time: no process needed
                accepted = self.controller.execute_now(winner, replies.append)
            if self._to_controller_latency > 0:
                yield self.env.timeout(self._to_controller_latency)
            for kind, payload in replies:
                self._answer(winner, kind, payload)
            if accepted:
                self.broadcast(Broadcast(winner.command, winner.sender.name,
                                         self.controller.state, self.env.now))
            if self.stale == "clear" and self.pending:
                # they were decided on before this command changed the state: clear them,
                # telling each sender what was executed, as for the losers
                for m in self.pending:
                    self.trace.emit(self.env.now, "notice", client=m.sender.name,
                                    command=winner.command.name, arg=winner.command.arg)
                    self._tell(m.sender.name, Notice(winner, m))
                self.cleared_stale += len(self.pending)
                self.pending = []
            self.busy_time += self.env.now - start

    def _answer(self, msg: CommandMsg, kind: str, payload: Any) -> None:
        if kind == "reject":
            self._tell(msg.sender.name, Reject(msg.command, self.controller.state, payload))
        elif kind == "position":
            p, read_at = payload
            self._tell(msg.sender.name, Position(p.x, p.y, p.heading, read_at))
        else:
            self._tell(msg.sender.name, payload)
