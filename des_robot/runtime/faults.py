"""The arbiter's fault tolerance, as a robot multiplexer offers it: the options of one run.

The anchors are ROS ``twist_mux`` (inputs with a priority and a timeout, locks that mask
every lower priority, diagnostics per input) and ``yocs_cmd_vel_mux``. Every option is off
by default, and a run with the defaults is the paper's server, byte for byte.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from des_robot.errors import one_of

__all__ = ["CLIENT_ERROR_POLICIES", "FaultOptions"]

CLIENT_ERROR_POLICIES = ("stop", "isolate")
"""What a client that raises does to the run: ``"stop"`` it (the default, exit 1), or is
``"isolate"``\\ d: its commands stop, a ``client_failed`` record is written, the others go on."""

WATCHDOG_EVENTS = 10_000
"""Default of :attr:`FaultOptions.watchdog_events`."""


def _probability(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not 0 <= value <= 1:
        raise ValueError(f"{what} must be a probability in [0, 1], got {value!r}")
    return float(value)


def _seconds(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or value < 0:
        raise ValueError(f"{what} must be a finite number of seconds >= 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class FaultOptions:
    """The server's fault-tolerance options and the message faults of one run.

    Parameters
    ----------
    max_age : float, optional
        A command older than this (seconds since it was sent) when its selection window
        closes is dropped with a ``stale`` record and refused to its sender (twist_mux's
        input timeout). ``None``: no limit (the paper's server).
    on_client_error : {"stop", "isolate"}
        See :data:`CLIENT_ERROR_POLICIES`.
    locks : mapping lock name -> priority
        Declared locks. While a client holds one (``ClientContext.lock``), every command of
        a lower priority (a greater number) is masked: dropped at its window with a
        ``masked`` record and refused to its sender.
    loss : float
        Probability that a message on a client's channel (commands to the server; notices,
        refusals, answers and broadcasts to the client) is lost.
    jitter : float
        Extra latency of each such message, drawn uniformly from ``[0, jitter]`` seconds;
        messages may then overtake each other.
    channels : mapping channel name -> (loss, jitter)
        Per channel (``"navigator->server"``, ``"server->navigator"``), instead of ``loss``
        and ``jitter``.
    watchdog_events : int
        A client resumed this many times in a row without simulated time advancing stops
        the run (or, with ``on_client_error="isolate"``, is isolated).
    state_every : float, optional
        Seconds between re-broadcasts of the last broadcast state (a ``broadcast`` of the
        command ``STATE`` from ``server``), so that a client that missed a broadcast on a
        lossy link learns the state again. ``None``: only the paper's broadcasts.

    Raises
    ------
    ValueError
        If an option is out of range (a probability outside [0, 1], negative seconds, an
        unknown policy).

    Examples
    --------
    >>> f = FaultOptions(max_age=0.5, loss=0.05, on_client_error="isolate")
    >>> f.message_faults, f.on_client_error
    (True, 'isolate')
    """

    max_age: float | None = None
    on_client_error: str = "stop"
    locks: Mapping[str, int] = field(default_factory=dict)
    loss: float = 0.0
    jitter: float = 0.0
    channels: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    watchdog_events: int = WATCHDOG_EVENTS
    state_every: float | None = None

    def __post_init__(self) -> None:
        if self.max_age is not None and not _seconds(self.max_age, "max_age") > 0:
            raise ValueError(f"max_age must be > 0 seconds or None, got {self.max_age!r}")
        if self.on_client_error not in CLIENT_ERROR_POLICIES:
            raise ValueError(one_of("on_client_error", self.on_client_error,
                                    CLIENT_ERROR_POLICIES))
        for name, prio in dict(self.locks).items():
            if not isinstance(name, str) or isinstance(prio, bool) \
                    or not isinstance(prio, int) or not 1 <= prio <= 10:
                raise ValueError(f"lock {name!r}: its priority must be an int in 1..10, "
                                 f"got {prio!r}")
        _probability(self.loss, "loss")
        _seconds(self.jitter, "jitter")
        for name, pair in dict(self.channels).items():
            if not (isinstance(pair, (tuple, list)) and len(pair) == 2):
                raise ValueError(f"channel {name!r}: give (loss, jitter), got {pair!r}")
            _probability(pair[0], f"loss of channel {name!r}")
            _seconds(pair[1], f"jitter of channel {name!r}")
        if self.state_every is not None and not _seconds(self.state_every,
                                                         "state_every") > 0:
            raise ValueError(f"state_every must be > 0 seconds or None, got "
                             f"{self.state_every!r}")
        if isinstance(self.watchdog_events, bool) or not isinstance(self.watchdog_events, int) \
                or self.watchdog_events < 1:
            raise ValueError(f"watchdog_events must be an int >= 1, got "
                             f"{self.watchdog_events!r}")

    def channel(self, name: str) -> tuple[float, float]:
        """``(loss, jitter)`` of the channel called ``name``.

        Parameters
        ----------
        name : str
            A channel's name.

        Returns
        -------
        tuple of (float, float)
            Its own loss probability and jitter (s) if ``channels`` names it, else the
            options' ``loss`` and ``jitter``.

        Examples
        --------
        >>> f = FaultOptions(loss=0.1, channels={"navigator->server": (0.0, 0.01)})
        >>> f.channel("navigator->server"), f.channel("server->navigator")
        ((0.0, 0.01), (0.1, 0.0))
        """
        pair = self.channels.get(name)
        return (self.loss, self.jitter) if pair is None else (float(pair[0]), float(pair[1]))

    @property
    def message_faults(self) -> bool:
        """Whether any channel may lose or delay a message."""
        return bool(self.loss or self.jitter) or any(
            a or b for a, b in self.channels.values())
