"""What a client process sees: its sensors, its inbox, the broadcast state, and ``send``."""

from __future__ import annotations

import random
from collections import deque
from collections.abc import Callable, Generator, Mapping, Sequence
from dataclasses import replace
from typing import Any, Protocol, runtime_checkable

import numpy as np
import simpy

from des_robot.core.commands import Command, CommandSet
from des_robot.core.interpretation import Bands, BandTracker
from des_robot.core.model import Model
from des_robot.core.sensors import ClientSpec, LogicalSensor, check_priority
from des_robot.errors import one_of
from des_robot.runtime.channel import Channel
from des_robot.runtime.messages import (
    Broadcast,
    CommandMsg,
    LockMsg,
    Notice,
    Position,
    Reject,
    command_msg,
)
from des_robot.trace import kinds
from des_robot.trace.records import Trace

__all__ = ["DRIVE_ACTIONS", "ClientContext", "Context", "SensorBus", "motion_states"]


class SensorBus:
    """The latest physical readings, and an event for each completed scan of the ring.

    A firing is recorded with its firing time; its readings become visible at its echo
    time. They are computed lazily, all pending firings in one vectorised pass, when someone
    looks (:meth:`current`) or when the scan completes, which gives the same numbers as
    computing each firing on its own.
    """

    def __init__(self, env: simpy.Environment, n: int, initial: float,
                 compute: Callable[[list[tuple[Any, Sequence[int]]], np.ndarray], None]
                 ) -> None:
        self.env = env
        self._values = np.full(n, float(initial))
        self.scans = 0
        """Completed scans so far."""
        self._scan: simpy.Event = env.event()
        self._scan_taken = False  # whether next_scan handed out the current event
        self._compute = compute
        self._pending: list[tuple[float, Any, Sequence[int]]] = []

    def fire(self, when: Any, group: Sequence[int], echo: float) -> None:
        """Record a firing of ``group`` at time ``when``; its readings count from ``echo``."""
        self._pending.append((echo, when, group))

    def current(self) -> np.ndarray:
        """Latest reading of every physical sensor (firings whose echo has come back)."""
        if self._pending:
            now = self.env.now
            ready = [p for p in self._pending if p[0] <= now]
            if ready:
                self._pending = [p for p in self._pending if p[0] > now]
                self._compute([(pose, group) for _, pose, group in ready], self._values)
        return self._values

    def next_scan(self) -> simpy.Event:
        """An event that fires when the next full scan is complete."""
        self._scan_taken = True
        return self._scan

    def publish(self) -> None:
        """Mark a scan complete and wake the waiting clients.

        An event that :meth:`next_scan` never handed out is left untriggered and stands for
        the next scan instead: nobody can wait on it or look at it, so triggering it would
        only cost the simulation a step that does nothing (the other events keep their
        order, and so the trace its bytes).
        """
        self.scans += 1
        if not self._scan_taken:
            return
        self._scan_taken = False
        done, self._scan = self._scan, self.env.event()
        done.succeed(self.scans)


def _made_key(name: str, arg: Any) -> tuple[str, Any] | None:
    """The key under which ``CommandSet.make(name, arg)`` can be remembered, or ``None``.

    Only ``None`` and exact ints and floats qualify: equal keys then make equal commands
    (``make`` converts the argument with ``float``). A float zero does not, since -0.0 and
    0.0 are equal keys but different arguments.
    """
    if arg is None:
        return (name, None)
    tp = type(arg)
    if tp is int or (tp is float and arg != 0):
        return (name, arg)
    return None


DRIVE_ACTIONS = ("forward", "backward", "turn-left", "turn-right")
"""The drive actions that set the robot moving."""


def motion_states(model: Model) -> dict[str, str]:
    """Each state a drive command leads to from rest, with that command's drive action.

    For the LABMATE ``{"FORWARD": "forward", "BACKWARD": "backward", "RIGHT": "turn-right",
    "LEFT": "turn-left"}``: what a client needs to know of the states to tell how the robot
    moves in the state last broadcast, asked of the model instead of assumed.
    """
    out: dict[str, str] = {}
    if model.robot is None:
        return out
    rest = model.rest_state
    for cmd, action in model.robot.bindings.items():
        if action in DRIVE_ACTIONS:
            target = model.automaton.next_state(rest, cmd)
            if target is not None and target != rest:
                out.setdefault(target, action)
    return out


@runtime_checkable
class Context(Protocol):
    """What a client process may use of the handle it receives: the client interface.

    A client is a generator function ``process(ctx)`` yielding SimPy events of ``ctx.env``;
    everything it knows of the rest of the system comes through these names. Two classes
    implement it: :class:`ClientContext`, inside one simulation, and
    :class:`des_robot.live.context.LiveContext`, in a process of its own in a live run
    (``des-robot live``), so the same client code runs in both without edits.
    """

    env: simpy.Environment
    signature: ClientSpec
    name: str
    commands: CommandSet
    sensors: dict[str, LogicalSensor]
    decision_time: float
    rng: random.Random
    trace: Trace
    state: str
    rest: str
    fault_states: tuple[str, ...]
    motions: dict[str, str]
    actions: dict[str, str]
    last_broadcast: Broadcast | None
    heard: dict[str, float]
    position: Position | None
    bus: SensorBus
    locks: frozenset[str]

    def read(self, sensor: str) -> float:
        """The raw reading of a logical sensor."""

    def ring(self) -> np.ndarray:
        """Every physical sensor's latest reading."""

    def event(self, sensor: str) -> str:
        """The event of a logical sensor through its interpretation."""

    def events(self, sensors: Mapping[str, str]) -> dict[str, str]:
        """The events of several logical sensors, by key."""

    def next_scan(self) -> simpy.Event:
        """An event for the ring's next complete scan."""

    def decide(self, seconds: float | None = None) -> simpy.Event:
        """The time this client takes to decide."""

    def send(self, command: str | Command, arg: float | None = None) -> CommandMsg:
        """Send a command to the server."""

    def set_priority(self, priority: int) -> None:
        """Send the next commands with ``priority`` (1..10, 1 highest)."""

    def lock(self, name: str, *, held: bool = True) -> None:
        """Take or release a declared lock of the server."""

    def unlock(self, name: str) -> None:
        """Release a lock."""

    def report_goal(self) -> None:
        """Say that the run's goal is reached: the run records it and ends."""

    @property
    def close_label(self) -> str:
        """The interpretation's lowest band label."""

    def bound(self, action: str) -> str:
        """The command the robot binds to a drive action."""

    def pause(self, seconds: float, *, wake_at_rest: bool = True
              ) -> Generator[simpy.Event, Any, None]:
        """Wait, or less if another client's command leaves the robot at rest."""

    def outcome(self, msg: CommandMsg, *, timeout: float = 2.0
                ) -> Generator[simpy.Event, Any, str]:
        """Wait until the fate of a sent command is known."""

    def ask(self, command: str, arg: float | None = None
            ) -> Generator[simpy.Event, Any, Any]:
        """Send a query and wait for its answer."""

    def next_broadcast(self) -> simpy.Event:
        """An event carrying the next broadcast."""

    def wait_for(self, kind: type) -> simpy.Event:
        """An event carrying the next inbox message of ``kind``."""


class ClientContext:
    """The handle a client generator receives: it reads sensors and sends commands with it.

    Clients talk to the rest of the system only through messages: commands go to the
    server on a channel with the message latency; notices, broadcasts, refusals and
    positions arrive in the client's inbox the same way.
    """

    def __init__(self, env: simpy.Environment, signature: ClientSpec, model: Model,
                 bus: SensorBus, outbox: Any, *, seed: int | str, trace: Trace,
                 seq: Callable[[], int], decision_time: float,
                 cpu: simpy.Resource | None = None,
                 locks: frozenset[str] = frozenset(),
                 goal: Callable[[float], None] | None = None) -> None:
        rng = random.Random(f"{seed}:{signature.name}")
        commands = model.commands
        sensors = dict(model.sensors)
        interpretation = model.sensor_interpretations()
        initial = model.rest_state
        actions = model.robot.bindings if model.robot is not None else {}
        self.env = env
        self.signature = signature
        self.name = signature.name
        self.commands = commands
        self.bus = bus
        self.sensors = sensors
        self.decision_time = decision_time
        """t_d of this client (seconds)."""
        self.rng = rng
        """This client's own seeded generator."""
        self.trace = trace
        self.state = initial
        """The system state as last broadcast (the automaton's initial state before any)."""
        self.rest = initial
        """The state in which the robot is at rest and waits for a motion (the initial one)."""
        self.actions = dict(actions or {})
        """Command name -> drive action, as the model's robot binds them."""
        self.fault_states = model.fault_states
        """The model's fault states (the LABMATE's FAULT)."""
        self.motions = motion_states(model)
        """Each state a drive command leads to from rest -> its drive action
        (:func:`motion_states`)."""
        self.last_broadcast: Broadcast | None = None
        self.heard: dict[str, float] = {}
        """Per sender, when its last executed command was broadcast."""
        self.position: Position | None = None
        """The last answer to GET-POSITION."""
        self.notices = 0
        self.rejects = 0
        self.sent = 0
        self._seq = seq
        self._trackers: dict[str, BandTracker] = {}
        if isinstance(interpretation, Bands) or interpretation is None:
            self._interp: Bands | None = interpretation
            self._per_sensor: dict[str, Bands] = {}
        else:
            self._per_sensor = {k: v for k, v in interpretation.items() if k in sensors}
            self._interp = next((v for k, v in interpretation.items() if k not in sensors),
                                None)
        self._broadcast: simpy.Event = env.event()
        self._broadcast_taken = False  # whether next_broadcast handed out the current event
        self._waiting: dict[type, simpy.Event] = {}
        self.outbox: Channel | None = outbox
        """Where this client's commands go: its channel to the server (or a live transport)."""
        self._received = 0
        self._log: deque[tuple[int, Any]] = deque(maxlen=256)
        self._sent_marks: dict[int, int] = {}
        self._made: dict[tuple[str, Any], Command] = {}
        """Commands already made and validated, by :func:`_made_key` (they are immutable)."""
        self._made_for: CommandSet | None = None
        self.cpu: simpy.Resource | None = cpu
        """The shared processors, when the run models them (else ``None``)."""
        self.locks: frozenset[str] = frozenset(locks)
        self._goal = goal
        """The locks the server declares (``FaultOptions.locks``)."""

    # -- sensing ---------------------------------------------------------------------
    def read(self, sensor: str) -> float:
        """The raw reading of a logical sensor (the dumb-sensor view)."""
        return self._sensor(sensor).read(self.bus.current())

    def ring(self) -> np.ndarray:
        """Every physical sensor's latest reading (the dumb view of the whole ring)."""
        return self.bus.current().copy()

    def event(self, sensor: str) -> str:
        """The event of a logical sensor through T (the intelligent-sensor view)."""
        return self._tracker(sensor).update(self.read(sensor))

    def _tracker(self, sensor: str) -> BandTracker:
        """The hysteresis state of ``sensor``'s interpretation (made on first use)."""
        tracker = self._trackers.get(sensor)
        if tracker is None:
            bands = self._per_sensor.get(sensor, self._interp)
            if bands is None:
                raise ValueError(f"client {self.name!r}: no interpretation for {sensor!r}")
            tracker = self._trackers[sensor] = bands.tracker()
        return tracker

    def events(self, sensors: Mapping[str, str]) -> dict[str, str]:
        """``{key: self.event(sensor) for key, sensor in sensors.items()}``, in that order.

        The ring's readings cannot change between the reads of one instant, so they are
        fetched once for all the sensors.
        """
        out: dict[str, str] = {}
        values: np.ndarray | None = None
        trackers = self._trackers
        for key, sensor in sensors.items():
            tracker = trackers.get(sensor) or self._tracker(sensor)
            logical = self._sensor(sensor)
            if values is None:
                values = self.bus.current()
            out[key] = tracker.update(logical.read(values))
        return out

    def _sensor(self, name: str) -> LogicalSensor:
        try:
            return self.sensors[name]
        except KeyError:
            raise ValueError(one_of(f"client {self.name!r}: logical sensor", name,
                                    sorted(self.sensors))) from None

    def next_scan(self) -> simpy.Event:
        """An event for the ring's next complete scan."""
        return self.bus.next_scan()

    def decide(self, seconds: float | None = None) -> simpy.Event:
        """The time this client takes to decide (its t_d, unless given).

        When the run models a limited number of processors (``Timing.processors``), the
        client first waits for a free one and holds it while it decides.
        """
        t = self.decision_time if seconds is None else seconds
        if self.cpu is None:
            return self.env.timeout(t)
        return self.env.process(self._on_cpu(t))

    def _on_cpu(self, seconds: float) -> Generator[simpy.Event, Any, None]:
        assert self.cpu is not None
        with self.cpu.request() as req:
            yield req
            yield self.env.timeout(seconds)

    # -- messages ----------------------------------------------------------------------
    def send(self, command: str | Command, arg: float | None = None) -> CommandMsg:
        """Send a command (by name with its argument, or a made :class:`Command`)."""
        cmd: Command | None = None
        key: tuple[str, Any] | None = None
        if type(command) is str:
            key = _made_key(command, arg)
            if key is not None:
                if self._made_for is not self.commands:
                    self._made, self._made_for = {}, self.commands
                cmd = self._made.get(key)
        if cmd is None:
            name = command.name if isinstance(command, Command) else command
            if name not in self.commands:
                raise ValueError(one_of(f"client {self.name!r}: command", name,
                                        sorted(self.commands)))
            cmd = command if isinstance(command, Command) else self.commands.make(command, arg)
            if key is not None:
                if len(self._made) >= 1024:
                    self._made.clear()
                self._made[key] = cmd
        env = self.env
        seq = self._seq()
        msg = command_msg(self.signature, cmd, env.now, seq)
        marks = self._sent_marks
        marks[seq] = self._received
        if len(marks) > 256:  # marks of commands nobody waited for
            marks.pop(next(iter(marks)))
        trace = self.trace
        if trace.recording:
            trace.emit(env.now, kinds.COMMAND, client=self.name,
                       priority=self.signature.priority, command=cmd.name, arg=cmd.arg)
        else:
            trace.count(kinds.COMMAND)
        assert self.outbox is not None, "client is not connected to a server"
        self.outbox.send(msg)
        self.sent += 1
        return msg

    def set_priority(self, priority: int) -> None:
        """Send the next commands with ``priority`` (1..10, 1 highest).

        The paper lets each client set its priority with each command: the priority travels
        in the command's message and its ``command`` record, and the server selects and holds
        by it (a server-side function of :class:`~des_robot.runtime.options.RunOptions`
        ``priorities`` still overrides it).

        Raises
        ------
        ValueError, TypeError
            If ``priority`` is not an int in 1..10.
        """
        self.signature = replace(self.signature, priority=check_priority(
            priority, f"client {self.name!r}"))

    def lock(self, name: str, *, held: bool = True) -> None:
        """Take (or, with ``held=False``, release) the server's declared lock ``name``.

        The message travels to the server like a command; from its arrival on, every
        command of a priority below the lock's is masked until this client releases it.
        """
        if name not in self.locks:
            raise ValueError(f"client {self.name!r}: unknown lock {name!r}; the server "
                             f"declares {sorted(self.locks)!r}")
        assert self.outbox is not None, "client is not connected to a server"
        self.outbox.send(LockMsg(self.signature, name, held, self.env.now))

    def unlock(self, name: str) -> None:
        """Release the lock ``name`` (see :meth:`lock`)."""
        self.lock(name, held=False)

    def report_goal(self) -> None:
        """Say that the run's goal is reached (a client of your own that knows it is there).

        The run records a ``goal`` record and ends, as with the stock goal-directed client,
        in the simulator and live alike; a second report changes nothing.

        Raises
        ------
        ValueError
            If the context belongs to no run that can end (built by hand, without ``goal``).
        """
        if self._goal is None:
            raise ValueError(f"client {self.name!r}: this context reports no goal (it was "
                             f"built without a run's goal hook)")
        self._goal(self.env.now)

    @property
    def close_label(self) -> str:
        """The interpretation's lowest band label (``"c"`` for close/far)."""
        bands = self._interp or next(iter(self._per_sensor.values()), None)
        if bands is None:
            raise ValueError(f"client {self.name!r}: no interpretation")
        return bands.labels[0]

    def bound(self, action: str) -> str:
        """The command the robot binds to ``action`` (``"forward"``, ``"get-position"``, ...).

        Raises
        ------
        ValueError
            If the robot binds no command to it.
        """
        for cmd, act in self.actions.items():
            if act == action:
                return cmd
        raise ValueError(f"client {self.name!r}: the robot binds no command to {action!r} "
                         f"(Robot.bindings)")

    def pause(self, seconds: float, *, wake_at_rest: bool = True
              ) -> Generator[simpy.Event, Any, None]:
        """Wait ``seconds``, or less if another client's command leaves the robot at rest.

        Use as ``yield from ctx.pause(1.0)``. Broadcasts of this client's own commands never
        cut the pause short, so a client cannot wake itself in a loop.
        """
        env = self.env
        deadline = env.now + seconds
        while env.now < deadline:
            bc = self.next_broadcast()
            yield env.any_of([env.timeout(deadline - env.now), bc])
            msg = bc.value if bc.triggered else None
            if wake_at_rest and msg is not None and msg.sender != self.name \
                    and msg.state == self.rest:
                return

    def outcome(self, msg: CommandMsg, *, timeout: float = 2.0
                ) -> Generator[simpy.Event, Any, str]:
        """Wait until the fate of ``msg`` is known.

        Returns ``"executed"``, ``"cleared"``, ``"refused"``, or ``"unknown"`` after
        ``timeout`` seconds. Use as ``fate = yield from ctx.outcome(ctx.send(...))``.
        """
        env = self.env
        deadline = env.now + timeout
        mark = self._mark_of(msg)
        while True:
            # scan everything delivered since the command was sent: several messages can
            # arrive at the same instant, and a wake-up only says that something came
            for value in self._since(mark):
                if isinstance(value, Broadcast) and value.sender == self.name and \
                        value.command == msg.command:
                    return "executed"
                if isinstance(value, Notice) and value.own.seq == msg.seq:
                    return "cleared"
                if isinstance(value, Reject) and value.command == msg.command:
                    return "refused"
            if env.now >= deadline:
                return "unknown"
            mark = self._received
            yield env.any_of([env.timeout(deadline - env.now), self.next_broadcast(),
                              self.wait_for(Notice), self.wait_for(Reject)])

    def _mark_of(self, msg: CommandMsg) -> int:
        """The inbox position when ``msg`` was sent (nothing about it can come earlier)."""
        return self._sent_marks.pop(msg.seq, self._received)

    def _since(self, mark: int) -> list[Any]:
        # the log holds the last deliveries numbered ..., _received - 1, _received: those
        # after ``mark`` are its last ``_received - mark`` entries
        log = self._log
        k = self._received - mark
        if k <= 0:
            return []
        n = len(log)
        if k >= n:
            return [m for _, m in log]
        return [log[i][1] for i in range(n - k, n)]

    def ask(self, command: str, arg: float | None = None
            ) -> Generator[simpy.Event, Any, Any]:
        """Send a query (the robot's get-position command, say) and wait for its answer.

        Use as ``answer = yield from ctx.ask(ctx.bound("get-position"))``. Returns the answer, or
        ``None`` when the server cleared the query in favour of another client's command (a
        notice) or the controller refused it.
        """
        msg = self.send(command, arg)
        mark = self._mark_of(msg)
        while True:
            for value in self._since(mark):
                if isinstance(value, Position):
                    return value
                if isinstance(value, Notice) and value.own.seq == msg.seq:
                    return None
                if isinstance(value, Reject) and value.command == msg.command:
                    return None
            mark = self._received
            yield self.env.any_of([self.wait_for(Position), self.wait_for(Notice),
                                   self.wait_for(Reject)])

    def next_broadcast(self) -> simpy.Event:
        """An event carrying the next :class:`Broadcast`."""
        self._broadcast_taken = True
        return self._broadcast

    def wait_for(self, kind: type) -> simpy.Event:
        """An event carrying the next inbox message of ``kind`` (e.g. :class:`Position`)."""
        ev = self._waiting.get(kind)
        if ev is None or ev.triggered:
            ev = self._waiting[kind] = self.env.event()
        return ev

    def deliver(self, msg: Any) -> None:
        """Inbox: called by the channel when a message arrives."""
        self._received += 1
        self._log.append((self._received, msg))
        if isinstance(msg, Broadcast):
            self.state = msg.state
            self.last_broadcast = msg
            self.heard[msg.sender] = msg.t
            if self._broadcast_taken:  # else nobody holds the event (see SensorBus.publish)
                self._broadcast_taken = False
                done, self._broadcast = self._broadcast, self.env.event()
                done.succeed(msg)
        elif isinstance(msg, Position):
            self.position = msg
        elif isinstance(msg, Notice):
            self.notices += 1
        elif isinstance(msg, Reject):
            self.rejects += 1
        ev = self._waiting.pop(type(msg), None)
        if ev is not None and not ev.triggered:
            ev.succeed(msg)
