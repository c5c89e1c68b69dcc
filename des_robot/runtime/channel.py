"""Channels: one-way message links with a latency, delivering into a receiver's callback."""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

import simpy

__all__ = ["Channel"]


class Channel:
    """A one-way link that delivers each message ``latency`` seconds after it is sent.

    Delivery calls ``sink(message)`` at the arrival time; messages sent at the same time
    arrive in the order they were sent. A zero latency still goes through the event queue,
    so a sender never runs the receiver's code inside its own step.

    Parameters
    ----------
    env : simpy.Environment
        The simulation environment.
    latency : float
        Seconds from send to delivery (>= 0).
    sink : callable
        Called with each message on arrival.
    name : str
        For messages and the trace.
    """

    def __init__(self, env: simpy.Environment, latency: float, sink: Callable[[Any], None],
                 name: str = "channel") -> None:
        if latency < 0:
            raise ValueError(f"channel {name!r}: latency must be >= 0, got {latency}")
        self.env = env
        self.latency = float(latency)
        self.sink = sink
        self.name = name
        self.sent = 0
        """Messages sent so far."""
        self.lost = 0
        """Messages lost so far (see :meth:`add_faults`)."""
        self.loss = 0.0
        self.jitter = 0.0
        self.on_lost: Callable[[Any], None] | None = None
        """Called with each message the channel loses."""
        self._rng: random.Random | None = None

    def add_faults(self, loss: float, jitter: float, rng: random.Random,
                   on_lost: Callable[[Any], None] | None = None) -> None:
        """Lose each message with probability ``loss``; delay it by ``U(0, jitter)`` more.

        ``rng`` is the channel's own seeded generator: one draw per message for the loss
        (when ``loss > 0``), one for the delay (when ``jitter > 0``). With jitter, messages
        may overtake each other. A channel without faults keeps the plain :meth:`send`.
        """
        self.loss, self.jitter, self._rng, self.on_lost = float(loss), float(jitter), rng, on_lost
        if loss or jitter:
            self.send = self._send_faulty  # type: ignore[method-assign]

    def _send_faulty(self, message: Any) -> None:
        self.sent += 1
        rng = self._rng
        assert rng is not None
        if self.loss and rng.random() < self.loss:
            self.lost += 1
            if self.on_lost is not None:
                self.on_lost(message)
            return
        delay = self.latency + (rng.uniform(0.0, self.jitter) if self.jitter else 0.0)
        ev = self.env.timeout(delay, message)
        ev.callbacks.append(self._deliver)

    def send(self, message: Any) -> None:
        """Send ``message``; it reaches the sink after the latency."""
        self.sent += 1
        ev = self.env.timeout(self.latency, message)
        ev.callbacks.append(self._deliver)

    def _deliver(self, event: simpy.Event) -> None:
        self.sink(event.value)
