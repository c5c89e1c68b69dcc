"""The messages between the processes of a live run: small frozen dataclasses, and their wire form.

Rank 0 is the server with its controller, rank 1 the robot, ranks 2.. one client each
(:mod:`des_robot.live.roles`). Each message below says who tells whom what; a process
dispatches on the message's type. Every message travels in an :class:`Envelope` with the
wall time (``time.time()``) it was sent, from which its receiver measures the latency of
the channel (``navigator->server``, ``server->robot``, ``robot->navigator``...), except
for the messages in :data:`UNTIMED`.

On the wire an envelope is a plain tuple (:func:`pack`, :func:`unpack`): the transports
pickle what they are given, and pickling and loading the envelope and its message as two
dataclasses takes about 10 us (each class is looked up by name at both ends), the tuple
about 3 us with its unpacking: a difference that would show in the transport's own
latency (some 30 us one way over the local transport).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

from des_robot.runtime.messages import CommandMsg, LockMsg

__all__ = ["KINDS", "UNTIMED", "Alive", "Behind", "Bye", "Contact", "Done", "Drive",
           "Envelope", "Failed", "Go", "GoalMsg", "Message", "Ping", "Pong", "Ready",
           "Records", "ScanMsg", "SegmentMsg", "Stop", "ToClient", "ToServer", "pack",
           "unpack"]


# -- setting up and ending the run -----------------------------------------------------------
@dataclass(frozen=True)
class Ready:
    """Every rank tells rank 0 it has loaded the scenario and waits for the start."""

    rank: int
    host: str
    """The host the rank runs on."""
    pid: int
    """The rank's process id (to find a process of the run)."""


@dataclass(frozen=True)
class Ping:
    """Rank 0 asks rank 1 for a :class:`Pong`: one round trip of the transport alone."""

    t: float
    """Rank 0's ``time.perf_counter()`` when it sent the ping."""


@dataclass(frozen=True)
class Pong:
    """Rank 1 answers a :class:`Ping` at once, with the ping's ``t``."""

    t: float


@dataclass(frozen=True)
class Go:
    """Rank 0 tells every rank the common start of the run."""

    t0: float
    """The start, ``time.time()`` seconds (the same on every host, clocks synchronised)."""


@dataclass(frozen=True)
class Stop:
    """Rank 0 tells every rank the run is over: end the loop, send the last records."""


@dataclass(frozen=True)
class Records:
    """A rank sends rank 0 the trace records it kept since its last batch."""

    batch: list[dict[str, Any]]


@dataclass(frozen=True)
class Bye:
    """A rank's last message to rank 0: what it measured (``Node.stats``)."""

    stats: dict[str, Any]
    """Rank, name, host, real-time slip, passes, CPU seconds and latencies per channel."""


@dataclass(frozen=True)
class Alive:
    """Rank 0 tells every rank it is there, every ``FLUSH`` wall seconds.

    The ranks watch the server as the server watches them (``--silence``).
    """


@dataclass(frozen=True)
class Behind:
    """A rank tells rank 0 its clock fell behind the wall clock by more than ``--slack``."""

    name: str
    """The rank's name (``"robot"``, a client's)."""
    late: float
    """How late its most late event was processed, simulated seconds."""


# -- the server and the robot --------------------------------------------------------------
@dataclass(frozen=True)
class Drive:
    """The server's controller tells the robot a :class:`~des_robot.runtime.driver.Driver` call."""

    seq: int
    """The number of the call (1, 2, ...): a :class:`Done` names the call it ends."""
    action: str
    """``"go"``, ``"turn"`` or ``"stop"``."""
    args: tuple[float, int] | tuple[float, int, float] | tuple[()]
    """The call's arguments: ``(distance, direction)``, ``(angle, direction)``, ``()``; a
    motion at a declared speed level adds its speed (m/s) or rate (rad/s) after them."""


@dataclass(frozen=True)
class Done:
    """The robot tells the server that the bounded motion of drive call ``seq`` has ended."""

    seq: int


@dataclass(frozen=True)
class SegmentMsg:
    """The robot tells the server each new motion segment: its start pose, time and speeds."""

    t0: float
    x: float
    y: float
    heading: float
    v: float
    """Translation speed (m/s)."""
    w: float
    """Turn rate (rad/s)."""


@dataclass(frozen=True)
class ScanMsg:
    """The robot tells the server and every client a complete sweep of its sonar ring."""

    t: float
    """The robot's simulated time of the sweep."""
    values: list[float]
    """One range per sonar (metres, to the millimetre)."""


@dataclass(frozen=True)
class Contact:
    """The robot tells the server its body touched something (it has stopped already)."""

    seq: int
    """The number of the drive call the robot was executing."""
    side: str
    """Where the body touched: ``front``, ``back``, ``left`` or ``right``."""
    bearing: float
    """The contact point's bearing in the body frame (rad, counter-clockwise from ahead)."""
    x: float
    y: float
    heading: float
    other: str | None
    """What was touched, if known (another robot's name)."""


# -- the server and the clients ------------------------------------------------------------
@dataclass(frozen=True)
class ToServer:
    """A client tells the server one of its messages: a command, or a lock taken or released."""

    message: CommandMsg | LockMsg


@dataclass(frozen=True)
class ToClient:
    """The server tells a client one of its messages (a broadcast, notice, reject, position)."""

    message: Any


@dataclass(frozen=True)
class Failed:
    """A client tells the server that its code failed (raised, returned, or hung)."""

    client: str
    error: str
    """Why, in a word (``"exception"``, ``"watchdog"``...)."""
    message: str
    """Why, in one line naming the client (and its ``file:line``)."""


@dataclass(frozen=True)
class GoalMsg:
    """A client tells the server the goal is reached (the server records it and ends the run)."""

    t: float


Message = (Ready | Ping | Pong | Go | Stop | Records | Bye | Drive | Done | SegmentMsg
           | ScanMsg | Contact | ToServer | ToClient | Failed | GoalMsg | Alive | Behind)
"""Any message of a live run."""

KINDS: tuple[type[Any], ...] = (Ready, Ping, Pong, Go, Stop, Records, Bye, Drive, Done,
                                SegmentMsg, ScanMsg, Contact, ToServer, ToClient, Failed,
                                GoalMsg, Alive, Behind)
"""Every message class; its index is its number on the wire."""

UNTIMED: frozenset[type[Any]] = frozenset({Ready, Ping, Pong, Records, Bye, Alive})
"""The messages whose latency is not measured: the set-up, the transport's own round trips
(measured apart), the batches of records and measurements, and the server's signs of life."""

_CODE = {cls: i for i, cls in enumerate(KINDS)}
_FIELDS = tuple(tuple(f.name for f in fields(cls)) for cls in KINDS)


@dataclass(frozen=True)
class Envelope:
    """A message as it travels, with the wall time it was sent."""

    message: Message
    sent: float
    """The sender's ``time.time()`` when it sent the message."""


def pack(message: Message, sent: float) -> tuple[Any, ...]:
    """The wire form of ``Envelope(message, sent)``: ``(class number, sent, *fields)``.

    Examples
    --------
    >>> pack(Done(3), 12.5)
    (8, 12.5, 3)
    >>> unpack(pack(Done(3), 12.5))
    Envelope(message=Done(seq=3), sent=12.5)
    """
    return (_CODE[type(message)], sent, *message.__dict__.values())


def unpack(data: tuple[Any, ...]) -> Envelope:
    """The envelope of a wire tuple made by :func:`pack`."""
    code = data[0]
    message = object.__new__(KINDS[code])
    # a frozen dataclass sets each field with object.__setattr__: fill the dict at once
    message.__dict__.update(zip(_FIELDS[code], data[2:], strict=True))
    return Envelope(message, data[1])
