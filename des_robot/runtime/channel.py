"""Channels: one-way message links with a latency, delivering into a receiver's callback."""

from __future__ import annotations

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

    def send(self, message: Any) -> None:
        """Send ``message``; it reaches the sink after the latency."""
        self.sent += 1
        ev = self.env.timeout(self.latency, message)
        ev.callbacks.append(self._deliver)

    def _deliver(self, event: simpy.Event) -> None:
        self.sink(event.value)
