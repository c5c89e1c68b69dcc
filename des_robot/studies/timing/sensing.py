"""Sensing costs and rings of N transducers: the per-sensor read and interpretation times.

The timing study runs on the model's ring as declared, or varies the number of transducers
``N``: :func:`with_sensors` builds the model variant with ``N`` transducers grouped into the
model's four logical sensors (front, left, back, right) of ``N / 4`` each;
:class:`SensorCosts` holds what one transducer costs a client that reads it as a dumb sensor
and interprets its reading.
"""

from __future__ import annotations

import dataclasses
import math
import weakref
from collections.abc import Generator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import simpy

from des_robot.core.interpretation import Bands
from des_robot.core.model import Model
from des_robot.core.sensors import LogicalSensor
from des_robot.errors import one_of
from des_robot.geometry.kinematics import wrap_angle
from des_robot.runtime.context import ClientContext

__all__ = ["IO_MODES", "SensorCosts", "ahead_sensor", "close_entry", "firing_order",
           "interpretation_for", "io_channel", "ring_layout", "with_sensors"]

IO_MODES = ("serial", "parallel")
"""How transducers are read, the same for every scheme of a run: ``serial``, one link that
every reader of the run shares, one transducer at a time; ``parallel``, every transducer on
its own link, so that a pass reads any number of transducers in one read time."""

_EPS = 1e-9  # past an echo time, so that the bus counts the echo as come back


@dataclass(frozen=True)
class SensorCosts:
    """What one transducer costs the client that uses it as a dumb sensor (seconds).

    The paper gives no figures; the defaults are ours (see ``docs/timing.md``).

    Examples
    --------
    >>> SensorCosts().per_sensor
    0.005
    >>> SensorCosts(read=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: sensor costs must be finite numbers >= 0: ['read']
    >>> SensorCosts(io="bus")
    Traceback (most recent call last):
    ...
    ValueError: sensor costs: io 'bus' must be one of ['serial', 'parallel']
    """

    read: float = 0.002
    """Fetching one raw reading (I/O: it does not hold a processor)."""
    interpret: float = 0.003
    """Interpreting one reading through T (computing: it holds a processor)."""
    io: str = "serial"
    """How the transducers are read, one of :data:`IO_MODES`; the same for both schemes."""

    def __post_init__(self) -> None:
        if self.io not in IO_MODES:
            raise ValueError(one_of("sensor costs: io", self.io, IO_MODES))
        bad = [f.name for f in dataclasses.fields(self) if f.name != "io"
               and (isinstance(getattr(self, f.name), bool)
               or not isinstance(getattr(self, f.name), (int, float))
               or not math.isfinite(getattr(self, f.name)) or getattr(self, f.name) < 0)]
        if bad:
            raise ValueError(f"sensor costs must be finite numbers >= 0: {bad!r}")

    @property
    def per_sensor(self) -> float:
        """Read plus interpretation time of one transducer."""
        return self.read + self.interpret

    def read_span(self, n: int) -> float:
        """Time to read ``n`` transducers once the link is free (s).

        Examples
        --------
        >>> SensorCosts().read_span(12), SensorCosts(io="parallel").read_span(12)
        (0.024, 0.002)
        """
        if n <= 0:
            return 0.0
        return n * self.read if self.io == "serial" else self.read


SECTORS = ("front", "left", "back", "right")
"""The four sides of the ring, counter-clockwise from the heading."""


def ring_layout(n: int) -> tuple[float, tuple[tuple[int, ...], ...]]:
    """The first transducer's angle and the four sides' transducers for a ring of ``n``.

    Each side gets ``n / 4`` transducers, symmetric about its axis: with an even number per
    side the first transducer sits half a spacing off the heading (7.5 degrees for 24, as on
    the LABMATE), with an odd number one transducer points straight along each axis. Each
    side lists its transducers clockwise to counter-clockwise.

    Raises
    ------
    ValueError
        If ``n`` is not a positive multiple of 4.

    Examples
    --------
    >>> first, sides = ring_layout(24)
    >>> round(math.degrees(first), 6), sides[0]
    (7.5, (21, 22, 23, 0, 1, 2))
    >>> ring_layout(12)[1][1]
    (2, 3, 4)
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 4 or n % 4:
        raise ValueError(f"the number of sensors must be a positive multiple of 4 (four "
                         f"logical sensors of N/4 each), got {n!r}")
    k = n // 4
    first = math.pi / n if k % 2 == 0 else 0.0
    angles = first + 2 * math.pi * np.arange(n) / n
    quarter = math.pi / 2
    sides: list[list[tuple[float, int]]] = [[] for _ in SECTORS]
    for i, a in enumerate(angles):
        side = round(float(a) / quarter) % 4
        offset = wrap_angle(a - side * quarter)
        sides[side].append((offset, i))
    return first, tuple(tuple(i for _, i in sorted(s)) for s in sides)


def _side_of(sensor: LogicalSensor, n: int, first: float) -> int:
    """Which side a logical sensor of the original ring looks to (circular mean direction)."""
    a = first + 2 * math.pi * np.asarray(sensor.sensors) / n
    mean = math.atan2(float(np.sin(a).sum()), float(np.cos(a).sum()))
    return round(mean / (math.pi / 2)) % 4


def with_sensors(model: Model, n: int) -> Model:
    """The model with a ring of ``n`` transducers and its four logical sensors of ``n / 4``.

    With ``n`` the number the model's ring has, the model itself, whatever its ring and
    logical sensors (an uneven fan, three logical sensors): the study runs on the robot as
    declared. Otherwise each of the model's logical sensors keeps its name and fusion and
    gets the transducers of the side it looks to (from its transducers' mean direction on
    the original ring); the ring's other parameters (cone, range, mount radius) are kept.

    Raises
    ------
    ValueError
        In the words of ``--vary sensors=``: if ``n`` is not a positive multiple of 4, or,
        for another ``n`` than the model's, if the model's ring is not evenly spaced (it
        declares ``angles`` or ``spacing``) or its logical sensors are not four, one per side.

    Examples
    --------
    >>> from des_robot.core.loader import load_model
    >>> labmate = load_model("models/labmate.py")
    >>> m = with_sensors(labmate, 48)
    >>> m.parameters["n_sensors"], len(m.sensors["LS-LEFT"].sensors)
    (48, 12)
    >>> with_sensors(labmate, 24) is labmate
    True
    """
    robot = model.robot
    ring0 = robot.sonar if robot is not None else None
    if robot is None or ring0 is None:
        raise ValueError(f"model {model.name!r}: the timing study needs the robot's sonar ring "
                         f"(Model(robot=Robot(sonar=SonarRing(...))))")
    if n == ring0.n:
        return model
    first, sides = ring_layout(n)
    varied = f"--vary sensors={n} (model {model.name!r} has {ring0.n})"
    if not ring0.even:
        given = "angles" if ring0.angles is not None else "spacing"
        raise ValueError(f"{varied}: varying the number of sensors re-spaces an evenly spaced "
                         f"ring, and the model's SonarRing declares {given}; leave sensors "
                         f"unvaried to study the ring as declared")
    n0, first0 = ring0.n, ring0.first_angle
    by_side: dict[int, str] = {}
    for name, ls in model.sensors.items():
        side = _side_of(ls, n0, first0)
        if side in by_side:
            raise ValueError(f"{varied}: varying the number of sensors needs four logical "
                             f"sensors, one per side; {by_side[side]!r} and {name!r} both "
                             f"look {SECTORS[side]}")
        by_side[side] = name
    if len(by_side) != 4:
        raise ValueError(f"{varied}: varying the number of sensors needs four logical "
                         f"sensors, one per side (front, left, back, right); the model "
                         f"declares {sorted(model.sensors)!r}")
    sensors = {name: dataclasses.replace(model.sensors[name], sensors=sides[side])
               for side, name in sorted(by_side.items())}
    groups = ring0.firing_groups if n % ring0.firing_groups == 0 else 1
    sonar = dataclasses.replace(ring0, n=n, first_angle=first, firing_groups=groups)
    params = {k: v for k, v in model.parameters.items() if k not in ("n_sensors", "first_angle")}
    return dataclasses.replace(model, sensors=sensors, parameters=params,
                               robot=dataclasses.replace(robot, sonar=sonar))


def ahead_sensor(model: Model, backward: bool = False) -> str:
    """The logical sensor looking along the heading (or against it, with ``backward``).

    It is the one whose transducers' mean direction is nearest the heading (or its
    opposite), from the robot's ring.

    Raises
    ------
    ValueError
        If the model has no robot ring or no logical sensors.
    """
    robot = model.robot
    if robot is None or robot.sonar is None or not model.sensors:
        raise ValueError(f"model {model.name!r}: the timing study needs the robot's sonar "
                         f"ring (Robot.sonar) and logical sensors")
    axes = np.asarray(robot.sonar.axes)
    target = math.pi if backward else 0.0

    def off(ls: LogicalSensor) -> float:
        a = axes[list(ls.sensors)]
        mean = math.atan2(float(np.sin(a).sum()), float(np.cos(a).sum()))
        return abs(wrap_angle(mean - target))

    return min(model.sensors, key=lambda name: off(model.sensors[name]))


def interpretation_for(model: Model, sensor: str) -> Bands:
    """The interpretation T of one logical sensor, as the runtime picks it.

    A band set named after the sensor wins; otherwise the first one not named after any
    logical sensor (the model's default).
    """
    interp = model.interpretations
    if sensor in interp:
        return interp[sensor]
    default = next((b for k, b in interp.items() if k not in model.sensors), None)
    if default is None:
        raise ValueError(f"model {model.name!r}: no interpretation for {sensor!r}")
    return default


def close_entry(bands: Bands) -> float:
    """The reading below which T says the lowest band whatever its history (m).

    That is the lowest band's upper end minus the hysteresis: 0.55 m for the LABMATE's
    close/far bands (close below 0.6 m, 0.05 m hysteresis).
    """
    return bands.bands[0].high - bands.hysteresis


def next_echo(t: float, t_m: float) -> float:
    """The first echo time after ``t``: echoes come back at whole multiples of ``t_m``."""
    return (math.floor(t / t_m + 1e-9) + 1) * t_m


def fresh_pass(ctx: ClientContext, t_m: float, last_start: float
               ) -> Generator[simpy.Event, Any, float]:
    """Wait, if need be, until an echo has come back since ``last_start``; return the time.

    A pass that started at or after an echo would read nothing new before the next one.
    """
    env = ctx.env
    nxt = next_echo(last_start, t_m) + _EPS
    if env.now < nxt:
        yield env.timeout(nxt - env.now)
    return float(env.now)


def firing_order(indices: Sequence[int], groups: Sequence[Sequence[int]]) -> tuple[int, ...]:
    """``indices`` in the order the ring fires them: by firing group, then by index.

    Both schemes read their transducers in this order, so that a transducer is read the same
    way (at the same place after its group's echo) whichever process reads it.

    Examples
    --------
    >>> firing_order([21, 22, 23, 0, 1, 2], [range(g, 24, 4) for g in range(4)])
    (0, 1, 21, 2, 22, 23)
    """
    slot = {j: s for s, group in enumerate(groups) for j in group}
    return tuple(sorted(indices, key=lambda j: (slot.get(j, len(groups)), j)))


_CHANNELS: weakref.WeakKeyDictionary[simpy.Environment, simpy.Resource] = \
    weakref.WeakKeyDictionary()


def io_channel(env: simpy.Environment) -> simpy.Resource:
    """The one serial link of a run, shared by every process that reads transducers in it."""
    link = _CHANNELS.get(env)
    if link is None:
        link = _CHANNELS[env] = simpy.Resource(env, capacity=1)
    return link


def read_serially(ctx: ClientContext, indices: Sequence[int], read_time: float,
                  io: str = "serial") -> Generator[simpy.Event, Any, np.ndarray]:
    """Read transducers as dumb sensors, ``read_time`` each, over the run's link(s).

    With ``io="serial"`` the pass waits for the run's one link (:func:`io_channel`, first
    come first served), holds it and reads the transducers one after another; with
    ``"parallel"`` every transducer has its own link and all are read at once, in
    ``read_time``. Returns the whole ring's array with each listed transducer's reading as
    it was when its read completed (the others as they were when the pass started).
    """
    values = ctx.bus.current().copy()
    if read_time <= 0 or not indices:
        return values
    env = ctx.env
    if io == "parallel":
        yield env.timeout(read_time)
        now = ctx.bus.current()
        for j in indices:
            values[j] = now[j]
        return values
    with io_channel(env).request() as req:
        yield req
        for j in indices:
            yield env.timeout(read_time)
            values[j] = ctx.bus.current()[j]
    return values
