"""Sensor events at run time: a logical sensor's band changes, emitted at the echo that makes them.

A supervisor whose plant knows sensor events
(:class:`~des_robot.analysis.supervisory.sensed.SensorEvents`) needs them at the instant
the band changes. :class:`SensorEvents` here follows each such sensor through its own
:class:`~des_robot.core.interpretation.BandTracker` (the interpretation with its
hysteresis, as a client's ``ctx.event(sensor)`` applies it) at every echo of the ring, when
a firing group's readings become visible, and on a change writes a ``sensor`` trace record
and hands the event to the server's supervisors. A run that enforces no such supervisor
makes none of this, and its trace is unchanged.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import simpy

from des_robot.core.interpretation import BandTracker
from des_robot.core.sensors import LogicalSensor
from des_robot.runtime.context import SensorBus
from des_robot.trace import kinds
from des_robot.trace.records import Trace

__all__ = ["SensorEventSource", "unique_sensors"]


class SensorEventSource:
    """Emits the sensor events of ``declared`` at each echo of the ring.

    Parameters
    ----------
    env : simpy.Environment
        The run's environment.
    bus : SensorBus
        The ring's latest readings.
    sensors : mapping name -> LogicalSensor
        The model's logical sensors.
    declared : sequence of SensorEvents
        The sensors and interpretations to follow (each sensor once).
    trace : Trace
        Where ``sensor`` records go.
    deliver : callable
        Called with each event's name, at once (the server's supervisors follow it).
    state : callable, optional
        The robot's automaton state now, for the ``deadlock`` record: when every one of the
        model's logical sensors is followed and all of them have entered their lowest band
        (the paper's deadlock: "the distance is c in all sides"), one ``deadlock`` record
        (``client`` null) is written, once per spell.
    """

    def __init__(self, env: simpy.Environment, bus: SensorBus,
                 sensors: Any, declared: Sequence[Any], trace: Trace,
                 deliver: Callable[[str], None],
                 state: Callable[[], str] | None = None) -> None:
        self.env = env
        self.bus = bus
        self.trace = trace
        self.deliver = deliver
        self.follow: list[tuple[Any, LogicalSensor, BandTracker]] = []
        for se in declared:
            tracker = se.bands.tracker()
            tracker.label = se.initial  # where the plant's sensor automaton starts
            self.follow.append((se, sensors[se.sensor], tracker))
        self.emitted = 0
        """Sensor events emitted so far."""
        self._state = state
        self._all = {se.sensor for se in declared} >= set(sensors)
        self.deadlocked = False
        """Whether every logical sensor reads its lowest band now (only when all followed)."""

    def labels(self) -> dict[str, str | None]:
        """Each followed sensor's current band."""
        return {se.sensor: t.label for se, _, t in self.follow}

    def on_echo(self, _event: Any = None) -> None:
        """A firing group's echo is back: read each followed sensor, emit its band change."""
        values = self.bus.current()
        now = self.env.now
        for se, logical, tracker in self.follow:
            before = tracker.label
            reading = logical.read(values)
            label = tracker.update(reading)
            if label != before:
                event = se.event(label)
                self.emitted += 1
                self.trace.emit(now, kinds.SENSOR, sensor=se.sensor, band=label,
                                event=event, reading=round(float(reading), 4))
                self.deliver(event)
        if self._all and self._state is not None:
            boxed = all(t.label == se.lowest for se, _, t in self.follow)
            if boxed and not self.deadlocked:
                self.trace.emit(now, kinds.DEADLOCK, client=None, state=self._state())
            self.deadlocked = boxed


def unique_sensors(supervisors: Sequence[Any]) -> list[Any]:
    """The sensor events the given supervisors need, each sensor once (the first declared)."""
    out: dict[str, Any] = {}
    for sup in supervisors:
        for se in getattr(sup, "sensors", ()):
            out.setdefault(se.sensor, se)
    return list(out.values())
