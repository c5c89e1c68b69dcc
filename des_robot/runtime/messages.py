"""Messages of the process network: frozen dataclasses that travel on channels."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, TypeVar

from des_robot.core.commands import Command
from des_robot.core.sensors import ClientSpec

__all__ = ["ROBOT", "Broadcast", "CommandMsg", "LockMsg", "Notice", "Position", "Reject"]

_T = TypeVar("_T")

ROBOT = "robot"
"""The sender of the broadcasts of the robot's own events (a motion's end, a bumper)."""


@dataclass(frozen=True)
class CommandMsg:
    """A command with its sender's signature and the time it was sent."""

    sender: ClientSpec
    command: Command
    sent: float
    seq: int
    """Per-run sequence number: a stable identity for ties and for the trace."""


@dataclass(frozen=True)
class LockMsg:
    """A client takes (``held=True``) or releases a declared lock of the server."""

    sender: ClientSpec
    lock: str
    held: bool
    sent: float


@dataclass(frozen=True)
class Notice:
    """Told to a loser: the command that was executed instead of its own."""

    executed: CommandMsg
    own: CommandMsg


@dataclass(frozen=True)
class Broadcast:
    """Told to every client after a selection: the command executed and the state it led to."""

    command: Command
    sender: str
    state: str
    t: float


@dataclass(frozen=True)
class Reject:
    """Told to a sender: the controller refused its command in the current state."""

    command: Command
    state: str
    reason: str


@dataclass(frozen=True)
class Position:
    """The answer to GET-POSITION: the robot's pose (metres, radians) at time ``t``."""

    x: float
    y: float
    heading: float
    t: float

    def as_tuple(self) -> tuple[float, float, float]:
        """``(x, y, heading)``."""
        return (self.x, self.y, self.heading)


def _filled(cls: type[_T], fields: dict[str, Any]) -> _T:
    """An instance of the frozen dataclass ``cls`` with ``fields``, made faster.

    A frozen dataclass sets each field with ``object.__setattr__``; this fills the
    instance's ``__dict__`` at once (a message is made for every command and broadcast).
    """
    msg = object.__new__(cls)
    msg.__dict__.update(fields)
    return msg


def command_msg(sender: ClientSpec, command: Command, sent: float, seq: int) -> CommandMsg:
    """``CommandMsg(sender, command, sent, seq)``, made faster (see :func:`_filled`)."""
    return _filled(CommandMsg, {"sender": sender, "command": command, "sent": sent, "seq": seq})


def broadcast(command: Command, sender: str, state: str, t: float) -> Broadcast:
    """``Broadcast(command, sender, state, t)``, made faster (see :func:`_filled`)."""
    return _filled(Broadcast, {"command": command, "sender": sender, "state": state, "t": t})


Message = CommandMsg | Notice | Broadcast | Reject | Position
"""Anything a client's inbox may receive (besides what scenario code sends)."""


def describe(msg: Any) -> str:
    """Short text for logs."""
    if isinstance(msg, CommandMsg):
        return f"{msg.command} from {msg.sender.name} (priority {msg.sender.priority})"
    return repr(msg)
