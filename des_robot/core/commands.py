"""Commands with typed, unit-carrying arguments, validated where a user types them."""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass

from des_robot.core.automaton import Event
from des_robot.errors import DeclarationError, one_of

__all__ = ["UNITS", "Arg", "Command", "CommandSet", "CommandSpec"]

UNITS: dict[str, tuple[str, float]] = {
    "m": ("m", 1.0),
    "cm": ("m", 0.01),
    "in": ("m", 0.0254),
    "ft": ("m", 0.3048),
    "rad": ("rad", 1.0),
    "deg": ("rad", math.pi / 180.0),
    "s": ("s", 1.0),
}
"""Accepted units: name -> (SI unit, factor to SI)."""


@dataclass(frozen=True)
class Arg:
    """The one argument of a command.

    Parameters
    ----------
    name : str
        Short name, e.g. ``"d"`` for a distance.
    unit : str
        The unit the user types (one of :data:`UNITS`), e.g. ``"in"``.
    minimum : float, optional
        Lower bound in ``unit``.
    strict : bool
        The bound is exclusive (``> minimum``) rather than inclusive.
    default : float, optional
        Value when the argument is omitted; ``None`` makes it required.
    meaning : str
        One line, e.g. ``"distance; 0 means until another command"``.

    Examples
    --------
    >>> d = Arg("d", "in", minimum=0, default=0, meaning="distance; 0: until stopped")
    >>> round(d.si_factor, 4)
    0.0254
    """

    name: str
    unit: str
    minimum: float | None = None
    strict: bool = False
    default: float | None = None
    meaning: str = ""

    @property
    def si_factor(self) -> float:
        """Factor from ``unit`` to SI."""
        return UNITS[self.unit][1]


@dataclass(frozen=True)
class Command:
    """One command instance: a name and an argument in the user's unit.

    Use :meth:`CommandSpec.__call__` (or :meth:`CommandSet.make`) to make validated
    instances.

    Parameters
    ----------
    name : str
        The command's name (its automaton event).
    arg : float, optional
        The argument in its declared unit, ``None`` for a command without one.
    si : float, optional
        The same argument in SI (metres, radians).

    Examples
    --------
    >>> str(Command("STOP")), str(Command("GO", 12.0, 0.3048))
    ('STOP', 'GO 12')
    """

    name: str
    arg: float | None = None
    si: float | None = None
    """The argument converted to SI (metres, radians), or ``None``."""

    def __str__(self) -> str:
        if self.arg is None:
            return self.name
        value = f"{self.arg:g}"
        return f"{self.name} {value}"


@dataclass(frozen=True)
class CommandSpec:
    """A kind of command the robot understands.

    Parameters
    ----------
    name : str
        Command name, also the automaton event it causes (e.g. ``"GO-FRWD"``).
    arg : Arg, optional
        Its argument, if any.
    description : str
        One line for documentation.

    Examples
    --------
    >>> go = CommandSpec("GO-FRWD", Arg("d", "in", minimum=0, default=0))
    >>> c = go(12)
    >>> str(c), round(c.si, 4)
    ('GO-FRWD 12', 0.3048)
    >>> go(-1)
    Traceback (most recent call last):
    ...
    ValueError: GO-FRWD: d must be >= 0 in, got -1
    """

    name: str
    arg: Arg | None = None
    description: str = ""

    def __post_init__(self) -> None:
        if self.arg is not None and self.arg.unit not in UNITS:
            raise ValueError(one_of(f"{self.name}: unit", self.arg.unit, sorted(UNITS)))

    def __call__(self, value: float | None = None) -> Command:
        """Make a validated command; ``value`` is in the argument's unit."""
        if self.arg is None:
            if value is not None:
                raise ValueError(f"{self.name} takes no argument, got {value!r}")
            return Command(self.name)
        a = self.arg
        if value is None:
            if a.default is None:
                raise ValueError(f"{self.name} needs its argument {a.name} ({a.unit})")
            value = a.default
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"{self.name}: {a.name} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ValueError(f"{self.name}: {a.name} must be finite, got {value!r}")
        if a.minimum is not None and (value <= a.minimum if a.strict else value < a.minimum):
            op = ">" if a.strict else ">="
            raise ValueError(f"{self.name}: {a.name} must be {op} {a.minimum:g} {a.unit}, "
                             f"got {value!r}")
        return Command(self.name, float(value), float(value) * a.si_factor)

    def event(self) -> Event:
        """The controllable automaton event this command causes."""
        return Event(self.name, controllable=True, observable=True,
                     description=self.description)


class CommandSet(Mapping[str, CommandSpec]):
    """The commands of a model, by name.

    A read-only mapping name -> :class:`CommandSpec`, in declaration order.

    Parameters
    ----------
    specs : iterable of CommandSpec
        The commands, each name once.

    Raises
    ------
    DeclarationError
        If a name is declared twice or an entry is not a :class:`CommandSpec`.

    Examples
    --------
    >>> cmds = CommandSet([CommandSpec("GO", Arg("d", "m", minimum=0)), CommandSpec("STOP")])
    >>> list(cmds), str(cmds.make("GO", 2))
    (['GO', 'STOP'], 'GO 2')
    >>> CommandSet([CommandSpec("STOP"), CommandSpec("STOP")])
    Traceback (most recent call last):
    ...
    des_robot.errors.DeclarationError: invalid declaration in 'commands': command 'STOP' is \
declared twice
    """

    def __init__(self, specs: Iterable[CommandSpec]) -> None:
        self._specs: dict[str, CommandSpec] = {}
        problems = []
        for s in specs:
            if not isinstance(s, CommandSpec):
                problems.append(f"a command must be a CommandSpec, got {s!r}")
            elif s.name in self._specs:
                problems.append(f"command {s.name!r} is declared twice")
            else:
                self._specs[s.name] = s
        if problems:
            raise DeclarationError(problems, subject="commands")

    def __getitem__(self, name: str) -> CommandSpec:
        try:
            return self._specs[name]
        except KeyError:
            raise KeyError(one_of("command", name, sorted(self._specs))) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._specs)

    def __len__(self) -> int:
        return len(self._specs)

    def make(self, name: str, value: float | None = None) -> Command:
        """A validated command by name.

        Parameters
        ----------
        name : str
            A declared command.
        value : float, optional
            Its argument, in the argument's unit; the argument's default when ``None``.

        Returns
        -------
        Command
            The command, its argument also converted to SI.

        Raises
        ------
        KeyError
            If no command has that name (the message lists those that do).
        ValueError
            If the value is missing, not finite, below the minimum, or given to a command
            without an argument.
        TypeError
            If the value is not a number.
        """
        return self[name](value)

    def events(self) -> list[Event]:
        """The controllable events of all commands."""
        return [s.event() for s in self._specs.values()]
