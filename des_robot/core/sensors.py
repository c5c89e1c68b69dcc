"""The abstract sensor model of the paper's Figure 2: dumb, intelligent and controlling sensors."""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from des_robot.core.commands import Command
from des_robot.core.interpretation import Bands
from des_robot.core.table import DecisionTable
from des_robot.errors import one_of

__all__ = [
    "FUSIONS",
    "ClientKind",
    "ClientSpec",
    "ControllingSensor",
    "DumbSensor",
    "IntelligentSensor",
    "LogicalSensor",
]

FUSIONS: dict[str, Callable[[np.ndarray], float]] = {
    "min": lambda a: float(np.min(a)),
    "max": lambda a: float(np.max(a)),
    "mean": lambda a: float(np.mean(a)),
    "median": lambda a: float(np.median(a)),
}
"""Named fusion functions for logical sensors ("min": the closest obstacle wins)."""

PRIORITY_RANGE = range(1, 11)


class ClientKind(Enum):
    """The three kinds of client of the paper's Section 3.2.

    Examples
    --------
    >>> ClientKind.COMMANDING_SENSOR.value
    'commanding sensor'
    >>> ClientKind("emergency exit") is ClientKind.EMERGENCY_EXIT
    True
    """

    COMMANDING_SENSOR = "commanding sensor"
    """Reaction control, usually collision avoidance."""
    GENERAL_CONTROLLER = "general controller"
    """Carries out a global goal (navigation, map building)."""
    EMERGENCY_EXIT = "emergency exit"
    """Bypasses the server (a bumper)."""


def check_priority(priority: object, who: str) -> int:
    """Return ``priority`` if it is an int in 1..10, else raise naming ``who``."""
    if isinstance(priority, bool) or not isinstance(priority, int):
        raise TypeError(f"{who}: priority must be an int in 1..10 (1 highest), got {priority!r}")
    if priority not in PRIORITY_RANGE:
        raise ValueError(f"{who}: priority {priority} is outside 1..10 (1 highest)")
    return priority


@dataclass(frozen=True)
class ClientSpec:
    """A client's signature: name, kind and priority (1..10, 1 highest).

    Parameters
    ----------
    name : str
        The client's name.
    kind : ClientKind
        What the paper's Figure 2 calls it (a general controller, an emergency client, ...).
    priority : int
        1..10, 1 highest: the server grants the command of the highest priority.

    Raises
    ------
    TypeError
        If ``kind`` is not a :class:`ClientKind` or ``priority`` not an int.
    ValueError
        If ``priority`` is outside 1..10.

    Examples
    --------
    >>> ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 9).priority
    9
    >>> ClientSpec("x", ClientKind.GENERAL_CONTROLLER, 11)
    Traceback (most recent call last):
    ...
    ValueError: client 'x': priority 11 is outside 1..10 (1 highest)
    """

    name: str
    kind: ClientKind
    priority: int

    def __post_init__(self) -> None:
        if not isinstance(self.kind, ClientKind):
            raise TypeError(f"client {self.name!r}: kind must be a ClientKind, "
                            f"got {self.kind!r}")
        check_priority(self.priority, f"client {self.name!r}")


_F64 = np.dtype(float)


@dataclass(frozen=True)
class LogicalSensor:
    """A group of physical sensors read as one, through a fusion function.

    Parameters
    ----------
    name : str
        E.g. ``"LS-FRWD"``.
    sensors : sequence of int
        Indices of the physical sensors (e.g. transducers of the sonar ring).
    fusion : str or callable
        One of :data:`FUSIONS` or a function from an array of readings to one value.

    Raises
    ------
    ValueError
        If it groups no sensors or ``fusion`` is an unknown name.

    Examples
    --------
    >>> front = LogicalSensor("LS-FRWD", sensors=(0, 1, 23))
    >>> front.read([2.0, 0.7, 5.0] + [9.0] * 20 + [1.5])
    0.7
    >>> LogicalSensor("LS-FRWD", sensors=(0, 1), fusion="mean").read([1.0, 2.0])
    1.5
    """

    name: str
    sensors: tuple[int, ...]
    fusion: str | Callable[[np.ndarray], float] = "min"

    def __post_init__(self) -> None:
        object.__setattr__(self, "sensors", tuple(self.sensors))
        if not self.sensors:
            raise ValueError(f"logical sensor {self.name!r} groups no sensors")
        object.__setattr__(self, "_index", np.asarray(self.sensors, dtype=np.intp))
        if isinstance(self.fusion, str) and self.fusion not in FUSIONS:
            raise ValueError(one_of(f"logical sensor {self.name!r}: fusion", self.fusion,
                                    sorted(FUSIONS), alternative="a callable"))

    def read(self, physical: Sequence[float] | np.ndarray) -> float:
        """Fuse the group's readings out of the full array of physical readings.

        Parameters
        ----------
        physical : sequence of float or numpy.ndarray
            Every physical sensor's reading (m), indexed as :attr:`sensors` indexes them.

        Returns
        -------
        float
            The fused reading of the group.
        """
        if self.fusion == "min" and type(physical) is np.ndarray and physical.dtype == _F64:
            # the common case, on a handful of elements: plain floats beat a numpy reduction
            # by 3x and give the same minimum (a NaN or an inf - inf sum falls back to numpy,
            # whose minimum propagates NaN)
            plain = list(map(physical.item, self.sensors))
            total = sum(plain)
            if total == total:
                return min(plain)
        values = np.asarray(physical, dtype=float)[self._index]  # type: ignore[attr-defined]
        if self.fusion == "min":
            return float(values.min())
        f = FUSIONS[self.fusion] if isinstance(self.fusion, str) else self.fusion
        return float(f(values))


@dataclass(frozen=True)
class DumbSensor:
    """Returns raw data without interpretation (feedback for controllers, map building).

    Parameters
    ----------
    source : LogicalSensor
        The logical sensor read.

    Examples
    --------
    >>> DumbSensor(LogicalSensor("LS", sensors=(0, 1))).read([0.4, 0.9])
    0.4
    """

    source: LogicalSensor

    @property
    def name(self) -> str:
        """The logical sensor's name."""
        return self.source.name

    def read(self, physical: Sequence[float] | np.ndarray) -> float:
        """The raw (fused) reading.

        Parameters
        ----------
        physical : sequence of float or numpy.ndarray
            Every physical sensor's reading (m).

        Returns
        -------
        float
            The logical sensor's fused reading.
        """
        return self.source.read(physical)


@dataclass(frozen=True)
class IntelligentSensor:
    """Interprets raw data into an event through T (e.g. a distance into close/far).

    Parameters
    ----------
    source : LogicalSensor
        The logical sensor read.
    interpretation : Bands
        The interpretation T its reading is classified by.

    Examples
    --------
    >>> t = Bands("d", [("close", 0.15, 0.9), ("far", 0.9, 10.7)], range=(0.15, 10.7))
    >>> IntelligentSensor(LogicalSensor("LS", sensors=(0, 1)), t).read([0.4, 2.0])
    'close'
    """

    source: LogicalSensor
    interpretation: Bands

    @property
    def name(self) -> str:
        """The logical sensor's name."""
        return self.source.name

    def read(self, physical: Sequence[float] | np.ndarray) -> str:
        """The event label of the current reading (memoryless; use a tracker for hysteresis).

        Parameters
        ----------
        physical : sequence of float or numpy.ndarray
            Every physical sensor's reading (m).

        Returns
        -------
        str
            The label of the band the fused reading falls in.
        """
        return self.interpretation.classify(self.source.read(physical))


@dataclass(frozen=True)
class ControllingSensor:
    """Raw data -> events (T) -> a command (F): a client that commands the robot.

    Parameters
    ----------
    client : ClientSpec
        Its signature (name, kind, priority).
    inputs : mapping column -> IntelligentSensor
        Which intelligent sensor feeds each input column of ``table``.
    table : DecisionTable
        The reaction function F; its other columns (e.g. ``state``) come from the context.

    Raises
    ------
    ValueError
        If an input is not a column of ``table``, or its sensor yields a label outside the
        column's domain.

    Examples
    --------
    >>> from des_robot import NO_COMMAND
    >>> t = Bands("d", [("close", 0.15, 0.9), ("far", 0.9, 10.7)], range=(0.15, 10.7))
    >>> table = DecisionTable("avoid",
    ...                       inputs={"state": ("GO",), "front": ("close", "far")},
    ...                       rows=[(("GO", "close"), Command("STOP")),
    ...                             (("GO", "far"), NO_COMMAND)])
    >>> ca = ControllingSensor(ClientSpec("ca", ClientKind.COMMANDING_SENSOR, 3),
    ...                        {"front": IntelligentSensor(LogicalSensor("LS", (0,)), t)},
    ...                        table)
    >>> ca.decide([0.5], {"state": "GO"}), ca.decide([3.0], {"state": "GO"})
    (Command(name='STOP', arg=None, si=None), None)
    """

    client: ClientSpec
    inputs: Mapping[str, IntelligentSensor]
    table: DecisionTable

    def __post_init__(self) -> None:
        unknown = sorted(set(self.inputs) - set(self.table.columns))
        if unknown:
            raise ValueError(f"controlling sensor {self.client.name!r}: inputs {unknown!r} "
                             f"are not columns of table {self.table.name!r}")
        for col, s in self.inputs.items():
            bad = sorted(set(s.interpretation.labels) - set(self.table.domains[col]))
            if bad:
                raise ValueError(f"controlling sensor {self.client.name!r}: {s.name} yields "
                                 f"{bad!r}, outside column {col!r}'s domain")

    def events(self, physical: Sequence[float] | np.ndarray) -> dict[str, str]:
        """The event of each input column for the current physical readings.

        Parameters
        ----------
        physical : sequence of float or numpy.ndarray
            Every physical sensor's reading (m).

        Returns
        -------
        dict of str to str
            Input column -> its intelligent sensor's label.
        """
        return {col: s.read(physical) for col, s in self.inputs.items()}

    def decide(self, physical: Sequence[float] | np.ndarray, context: Mapping[str, str], *,
               rng: random.Random | None = None) -> Command | None:
        """The command for these readings in this context (``None``: no command).

        Parameters
        ----------
        physical : sequence of float or numpy.ndarray
            Every physical sensor's reading (m).
        context : mapping of str to str
            The table's other inputs (such as ``state``).
        rng : random.Random, optional
            Resolves alternatives under the table's ``choice="random"``.

        Returns
        -------
        Command or None
            What :meth:`DecisionTable.decide` answers for the context and the events.
        """
        return self.table.decide({**context, **self.events(physical)}, rng=rng)
