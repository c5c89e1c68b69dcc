"""Messages of the process network: frozen dataclasses that travel on channels."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from des_robot.commands import Command
from des_robot.sensors import ClientKind

__all__ = ["Broadcast", "CommandMsg", "Notice", "Position", "Reject", "Signature"]


@dataclass(frozen=True)
class Signature:
    """Who sent a command: name, kind and priority (1..10, 1 highest)."""

    name: str
    kind: ClientKind
    priority: int


@dataclass(frozen=True)
class CommandMsg:
    """A command with its sender's signature and the time it was sent."""

    sender: Signature
    command: Command
    sent: float
    seq: int
    """Per-run sequence number: a stable identity for ties and for the trace."""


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


def command_msg(sender: Signature, command: Command, sent: float, seq: int) -> CommandMsg:
    """``CommandMsg(sender, command, sent, seq)``, made faster.

    A frozen dataclass sets each field with ``object.__setattr__``; this fills the
    instance's ``__dict__`` directly (one message is made for every command sent).
    """
    msg = object.__new__(CommandMsg)
    d = msg.__dict__
    d["sender"] = sender
    d["command"] = command
    d["sent"] = sent
    d["seq"] = seq
    return msg


def broadcast(command: Command, sender: str, state: str, t: float) -> Broadcast:
    """``Broadcast(command, sender, state, t)``, made as :func:`command_msg` is."""
    msg = object.__new__(Broadcast)
    d = msg.__dict__
    d["command"] = command
    d["sender"] = sender
    d["state"] = state
    d["t"] = t
    return msg


Message = CommandMsg | Notice | Broadcast | Reject | Position
"""Anything a client's inbox may receive (besides what scenario code sends)."""


def describe(msg: Any) -> str:
    """Short text for logs."""
    if isinstance(msg, CommandMsg):
        return f"{msg.command} from {msg.sender.name} (priority {msg.sender.priority})"
    return repr(msg)
