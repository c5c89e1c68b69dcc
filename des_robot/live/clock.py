"""The real-time loop of one live process: a SimPy environment driven by the wall clock.

Each process of a live run keeps an ordinary :class:`simpy.Environment` whose time is the
wall clock since the run's common start ``t0``, times ``speed``: an event due at simulated
time ``s`` is processed at wall time ``t0 + s / speed``, and a message that arrives is
handed over at the simulated time of its arrival. So client code written for the
simulator (generators yielding SimPy events) runs unchanged.

This is :class:`simpy.rt.RealtimeEnvironment`'s idea, with one change: between two events
the loop waits on the transport rather than sleeping, so a message is delivered when it
arrives, not when the next event is due. Like ``RealtimeEnvironment(strict=False)``, a loop
that falls behind processes the late events at once and goes on: the *slip* (how late the
first due event of each pass was processed, wall seconds) is measured, not hidden. But a
loop that falls behind by more than ``slack`` simulated seconds no longer runs the scenario
it was given (a robot's reactions come late by as much): it calls ``on_behind`` once, and
by default stops (``stopped = "behind"``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import simpy

from des_robot.live.transport import Transport
from des_robot.trace.distribution import distribution

__all__ = ["RealTime", "stats"]

MAX_WAIT = 0.05
"""Wall seconds the loop waits at most before it looks at the clock again."""


def stats(samples: list[float]) -> dict[str, Any]:
    """``{"n", "median", "p99", "max"}`` of ``samples`` in milliseconds (``None`` if empty).

    :func:`des_robot.trace.distribution.distribution` to 4 decimals.
    """
    return distribution(samples, ("n", "median", "p99", "max"), digits=4)


class RealTime:
    """Drive ``env`` by the wall clock and feed it the transport's messages.

    Parameters
    ----------
    env : simpy.Environment
        The process's environment (at time 0).
    transport : Transport
        Where messages come from.
    handle : callable
        ``handle(source, message)``, called at the simulated time of arrival.
    t0 : float
        The run's common start (``time.time()`` seconds, the same on every process).
    speed : float
        Simulated seconds per wall second.
    slack : float
        Simulated seconds the loop may fall behind (``math.inf``: no check).
    on_behind : callable, optional
        ``on_behind(late)`` (simulated seconds), called once, the first time a pass is later
        than ``slack``; by default the loop stops with ``stopped = "behind"``.
    """

    def __init__(self, env: simpy.Environment, transport: Transport,
                 handle: Callable[[int, Any], None], t0: float, speed: float, *,
                 slack: float = math.inf,
                 on_behind: Callable[[float], None] | None = None) -> None:
        self.env = env
        self.transport = transport
        self.handle = handle
        self.t0 = t0
        self.speed = speed
        self.stopped: str | None = None
        """Why the loop should end (set by a handler, a signal or the role)."""
        self.slip: list[float] = []
        """Per pass that found events due, how late the first was (wall seconds)."""
        self.passes = 0
        """Passes of the loop so far."""
        self.ticks: list[Callable[[], None]] = []
        """Called once per pass, after the messages (heartbeats, flushes)."""
        self.slack = slack
        self.on_behind = on_behind
        self.behind: float | None = None
        """How late (simulated seconds) the first pass later than ``slack`` was."""

    def now(self) -> float:
        """The simulated time of the wall clock now."""
        return (time.time() - self.t0) * self.speed

    def wall(self, sim: float) -> float:
        """The wall time (``time.time()``) at which simulated time ``sim`` is due."""
        return self.t0 + sim / self.speed

    def step(self) -> None:
        """One pass: process the due events, take in the messages, run the ticks."""
        env = self.env
        self.passes += 1
        s = self.now()
        nxt = env.peek()
        if nxt <= s:
            self.slip.append((s - nxt) / self.speed)
            if s - nxt > self.slack and self.behind is None:
                self.behind = s - nxt
                if self.on_behind is not None:
                    self.on_behind(s - nxt)
                elif self.stopped is None:
                    self.stopped = "behind"
        if s > env.now:  # a marker event, so that the clock reaches s (a message's arrival)
            env.timeout(s - env.now)
        # step, not run(until=s): SimPy 4.1 leaves run's own until event in the queue,
        # which would make every later pass look late
        while env.peek() <= s:
            env.step()
        for src, msg in self.transport.poll():
            self.handle(src, msg)
        for tick in self.ticks:
            tick()

    def run(self, until: float = math.inf) -> None:
        """Pass after pass until :attr:`stopped` is set or simulated time ``until``."""
        while self.stopped is None:
            self.step()
            if self.stopped is not None:
                return
            if self.env.now >= until:
                self.stopped = "until"
                return
            wait = min(self.env.peek(), until) - self.now()
            self.transport.wait(min(MAX_WAIT, max(0.0, wait / self.speed)))
