"""The live side of the client interface: a client's context in a process of its own.

:class:`LiveContext` is :class:`~des_robot.runtime.context.ClientContext` with its two
links replaced: the scans come from the robot process (:class:`LiveBus`) and the commands
go to the server process (:class:`Outbox`), over the run's transport. Everything a client
calls (``send``, ``outcome``, ``ask``, ``events``, ``decide``, ``pause``...) is the
simulated context's own code, so a client behaves alike in both, but for time: in a live
run the messages take what the transport takes, and the scans arrive once per cycle,
whole (in the simulator a group's readings are visible from its echo on).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import simpy

from des_robot.runtime.context import ClientContext, SensorBus

__all__ = ["LiveBus", "LiveContext", "Outbox"]


class LiveBus(SensorBus):
    """The latest scan the robot process sent, and an event for each new one."""

    def __init__(self, env: simpy.Environment, n: int, initial: float) -> None:
        super().__init__(env, n, initial, lambda firings, values: None)
        self.scan_time: float | None = None
        """The robot's simulated time of the latest scan."""

    def current(self) -> np.ndarray:
        """The readings of the latest scan received."""
        return self._values

    def receive(self, values: Any, t: float) -> None:
        """A scan has arrived from the robot: keep it and wake the waiting clients."""
        self._values[:] = np.asarray(values, dtype=float)
        self.scan_time = t
        self.publish()


class Outbox:
    """Where a live client's commands go: the transport to the server process."""

    def __init__(self, send: Callable[[Any], None]) -> None:
        self._send = send
        self.sent = 0

    def send(self, message: Any) -> None:
        """Send ``message`` to the server now."""
        self.sent += 1
        self._send(message)


class LiveContext(ClientContext):
    """A client's context in a live run (see the module's docstring).

    Built like :class:`ClientContext`, with a :class:`LiveBus`; its ``outbox`` is an
    :class:`Outbox` and the process feeds its inbox with :meth:`deliver`.
    """

    bus: LiveBus
