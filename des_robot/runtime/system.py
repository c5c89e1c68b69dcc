"""The whole process network of one run: the plant, the arbiter and the clients, composed."""

from __future__ import annotations

import collections
import functools
import itertools
import math
import traceback
from collections.abc import Callable, Generator, Iterable
from dataclasses import dataclass
from types import FrameType
from typing import Any

import numpy as np
import simpy

from des_robot.core.model import Model
from des_robot.core.sensors import ClientSpec
from des_robot.errors import DesRobotError, RunStopped, SimulationError, one_line
from des_robot.geometry import Pose, World
from des_robot.geometry.contact import Touch
from des_robot.geometry.robot import ring_for, robot_of
from des_robot.runtime.arbiter import Arbiter
from des_robot.runtime.context import ClientContext
from des_robot.runtime.driver import Segment
from des_robot.runtime.guard import guard, start_client, user_of, user_summary
from des_robot.runtime.options import RunOptions, StuckRule
from des_robot.runtime.params import Timing
from des_robot.runtime.plant import Plant, Sightings
from des_robot.runtime.sensed import SensorEventSource, unique_sensors
from des_robot.runtime.watchdog import StopSignal, wall_clock
from des_robot.trace import kinds
from des_robot.trace.records import Trace

__all__ = ["ClientDef", "Simulation", "StuckRule", "ring_for"]

ClientProcess = Callable[[ClientContext], Generator[simpy.Event, Any, None]]


@dataclass(frozen=True)
class ClientDef:
    """A client to start: its signature, its process function and its decision time.

    A scenario's recipes become these when the run is built; a study adds one with
    :meth:`Simulation.add_client`.

    Parameters
    ----------
    spec : ClientSpec
        The client's name, kind and priority.
    process : callable
        ``process(ctx)``, a generator function yielding SimPy events.
    decision_time : float, optional
        Seconds the client takes to decide; by default ``Timing.decision_time``.
    """

    spec: ClientSpec
    process: ClientProcess
    decision_time: float | None = None


class Simulation:
    """One run of a model in a world, with its clients, under one seed.

    It composes the run's three parts: the :class:`~des_robot.runtime.plant.Plant` (ring,
    schedule, driver, noisy readings, the sonar process), the
    :class:`~des_robot.runtime.arbiter.Arbiter` (controller, server, supervisors, what the
    robot's events do) and the clients, each started in a context of its own through the one
    :mod:`~des_robot.runtime.guard`.

    Parameters
    ----------
    model : Model
        The robot model; its automaton is enforced by the controller, and its robot
        (:class:`~des_robot.core.robot.Robot`) gives the body, ring, speeds and bindings.
    world : World
        Where the robot is.
    start : Pose
        Where it starts.
    clients : iterable of ClientDef
        The clients to run (more can be added with :meth:`add_client` before it runs).
    timing : Timing, optional
        Time constants (default: :meth:`Timing.for_robot` of the model's robot).
    seed : int
        Seeds tie-breaks at the server, the sonar noise and every client's own generator.
    options : RunOptions, optional
        The run's knobs: server policy, faults, noise, supervisors, what is recorded and
        watched (:class:`~des_robot.runtime.options.RunOptions`; default: the paper's run).
    trace : Trace, optional
        Where records go (a fresh in-memory trace if omitted).
    env : simpy.Environment, optional
        The environment to live in (a fresh one if omitted); a fleet
        (:class:`~des_robot.runtime.fleet.Fleet`) puts all its robots in one.
    """

    def __init__(self, model: Model, world: World, start: Pose, clients: Iterable[ClientDef] = (),
                 *, timing: Timing | None = None, seed: int = 0,
                 options: RunOptions | None = None, trace: Trace | None = None,
                 env: simpy.Environment | None = None) -> None:
        self.options = options = options or RunOptions()
        self.model = model
        self.world = world
        self.robot = robot = robot_of(model)
        self.timing = timing or Timing.for_robot(robot)
        self.seed = seed
        self.trace = trace or Trace()
        self.env = env = simpy.Environment() if env is None else env
        self.plant = Plant(env, model, world, start, self.timing, noise=options.noise,
                           seed=seed, on_done=self._on_done, on_contact=self._on_contact,
                           on_segment=self._on_segment)
        self.ring = self.plant.ring
        self.schedule = self.plant.schedule
        self.driver = self.plant.driver
        self.bus = self.plant.bus
        self.noise = self.plant.noise
        self.arbiter = Arbiter(env, model, self.driver, self.timing, self.trace,
                               options=options, seed=seed, on_goal=self._on_goal)
        self.controller = self.arbiter.controller
        self.server = self.arbiter.server
        self.faults = options.faults
        self.record_scans = options.record_scans
        self._seq = itertools.count(1)
        self.contexts: dict[str, ClientContext] = {}
        self.cpu = (simpy.Resource(env, capacity=int(self.timing.processors))
                    if self.timing.processors else None)
        """The processors the clients share, or ``None`` (one each)."""
        self._stop = env.event()
        self.trace.emit(0.0, kinds.START, seed=seed, world=world.name, x=start.x, y=start.y,
                        heading=start.heading, model=model.name)
        self._on_segment(self.driver.segment)
        declared = unique_sensors(options.supervisors)
        self.sensor_events: SensorEventSource | None = None
        """The sensor events the enforced supervisors need (``None``: they need none)."""
        if declared:
            self.sensor_events = SensorEventSource(env, self.bus, model.sensors, declared,
                                                   self.trace, self.server.sensor_event,
                                                   state=lambda: self.controller.state)
            self.plant.echo_observers.append(self.sensor_events.on_echo)
        env.process(self.plant.sonar(self._on_scan if options.record_scans else None))
        self.movers: Any = None
        """The fleet of one that moves the world's movers (``with_movers``), or ``None``."""
        self.stuck = options.stuck
        if self.stuck is not None:
            env.process(self._watch(self.stuck))
        for cdef in clients:
            self.add_client(cdef)

    @property
    def sightings(self) -> Sightings | None:
        """What else the ring sees besides the world (a fleet's other robots)."""
        return self.plant.sightings

    @sightings.setter
    def sightings(self, value: Sightings | None) -> None:
        self.plant.sightings = value

    @property
    def goal_time(self) -> float | None:
        """When the goal was reached (``None``: not reached)."""
        return self.arbiter.goal_time

    # -- wiring --------------------------------------------------------------------------
    def add_client(self, cdef: ClientDef) -> None:
        """Connect a client to the server and start its process.

        Parameters
        ----------
        cdef : ClientDef
            The client.

        Raises
        ------
        ValueError
            If a client of that name is already connected.
        """
        spec = cdef.spec
        if spec.name in self.contexts:
            raise ValueError(f"two clients are named {spec.name!r}")
        ctx: ClientContext | None = None

        def deliver(message: Any) -> None:
            assert ctx is not None
            ctx.deliver(message)

        outbox = self.server.connect(spec.name, deliver)
        ctx = ClientContext(self.env, spec, self.model, self.bus, outbox, seed=self.seed,
                            trace=self.trace, seq=lambda: next(self._seq),
                            decision_time=self.timing.decision_time
                            if cdef.decision_time is None else cdef.decision_time,
                            cpu=self.cpu, locks=frozenset(self.faults.locks),
                            goal=self.goal_reached)
        self.contexts[spec.name] = ctx
        fail = functools.partial(self._client_failed, spec.name)
        gen = start_client(spec.name, cdef.process, ctx, fail)
        if gen is not None:
            self.env.process(guard(self.env, spec.name, gen, fail,
                                   watchdog_events=self.faults.watchdog_events))

    def _client_failed(self, name: str, error: str, message: str) -> None:
        """Client ``name`` failed: isolate it (``on_client_error="isolate"``) or stop the run."""
        if self.faults.on_client_error == "isolate":
            self.trace.emit(self.env.now, kinds.CLIENT_FAILED, client=name, error=error,
                            message=message)
            self.server.isolate(name)
            return
        if error == "watchdog":
            raise StopSignal("watchdog", message, name)
        raise SimulationError(message, t=self.env.now)

    def _locate(self, frame: FrameType | None) -> tuple[str | None, str]:
        """The client whose guard is on the stack of ``frame`` and the user line running."""
        client = None
        code = guard.__code__
        f = frame
        while f is not None:
            if f.f_code is code:
                client = f.f_locals.get("name")
                break
            f = f.f_back
        pick = user_of(traceback.extract_stack(frame)) if frame is not None else None
        return client, (f"{pick.filename}:{pick.lineno}" if pick is not None else "?")

    def _on_scan(self, now: float, values: np.ndarray) -> None:
        self.trace.write_raw(now, kinds.SCAN, "ranges", np.round(values, 3).tolist())

    def _watch(self, rule: StuckRule) -> Generator[simpy.Event, Any, None]:
        """Sample the centre and write ``stuck``/``unstuck`` records (see :class:`StuckRule`)."""
        keep = max(1, round(rule.window / rule.sample) + 1)
        samples: collections.deque[tuple[float, float, float]] = collections.deque(maxlen=keep)
        stuck_since: float | None = None
        while True:
            yield self.env.timeout(rule.sample)
            now = self.env.now
            if now < rule.after:
                continue
            p = self.driver.get_position()
            samples.append((now, p.x, p.y))
            if now - samples[0][0] < rule.window - 1e-9:
                continue
            xs = [s[1] for s in samples]
            ys = [s[2] for s in samples]
            diag = math.hypot(max(xs) - min(xs), max(ys) - min(ys))
            if diag < rule.diagonal and stuck_since is None:
                stuck_since = samples[0][0]
                self.trace.emit(now, kinds.STUCK, since=stuck_since, window=rule.window,
                                diagonal=round(diag, 6), box=[min(xs), min(ys), max(xs),
                                                              max(ys)])
            elif diag >= rule.diagonal and stuck_since is not None:
                self.trace.emit(now, kinds.UNSTUCK, since=stuck_since, x=p.x, y=p.y)
                stuck_since = None

    def _on_done(self) -> None:
        self.arbiter.done()

    def _on_contact(self, touch: Touch, pose: Pose, other: str | None = None) -> None:
        self.arbiter.contact(touch, pose, other)

    def _on_segment(self, seg: Segment) -> None:
        m = seg.motion
        self.trace.emit(self.env.now, kinds.MOTION, x=seg.pose.x, y=seg.pose.y,
                        heading=seg.pose.heading, v=m.v, w=m.w,
                        client=self.controller.mover if (m.v or m.w) else None)

    def _on_goal(self, _t: float) -> None:
        if not self._stop.triggered:
            self._stop.succeed()

    # -- running -------------------------------------------------------------------------
    def goal_reached(self, t: float) -> None:
        """Record that the goal was reached and end the run.

        Parameters
        ----------
        t : float
            The simulated time the goal was reached at.
        """
        self.arbiter.goal(t)

    def run(self, until: float, *, progress: Callable[[float], None] | None = None,
            chunk: float = 5.0, wall_limit: float | None = None,
            stall: float | None = None) -> None:
        """Run to simulated time ``until`` (or the goal), calling ``progress(t)`` per chunk.

        Parameters
        ----------
        until : float
            The simulated horizon (s).
        progress : callable, optional
            ``progress(t)``, called after each chunk with the simulated time.
        chunk : float, default 5.0
            Simulated seconds between calls of ``progress``.
        wall_limit, stall : float, optional
            Wall-clock seconds that arm the watch of
            :func:`des_robot.runtime.watchdog.wall_clock` (main thread, POSIX only): the
            most the run may take, and the longest the simulated clock may stand still.

        Raises
        ------
        SimulationError
            When a client raises; the trace keeps every record up to that moment.
        RunStopped
            When the run was stopped from outside its events: the watchdog, the wall-clock
            watch, SIGINT (``KeyboardInterrupt``) or a :class:`StopSignal` raised by a signal
            handler. The trace then ends with an ``end`` record giving the ``reason``.
        """
        try:
            with wall_clock(self.env, limit=wall_limit, stall=stall, locate=self._locate):
                self._run(until, progress, chunk)
        except (StopSignal, KeyboardInterrupt) as exc:
            raise self._stopped(exc) from None
        finally:
            self.trace.close()

    def _stopped(self, exc: BaseException) -> RunStopped:
        """Write the ``end`` record of a run stopped from outside; the error to raise."""
        cause = exc.__cause__ if isinstance(exc.__cause__, StopSignal) else exc
        if isinstance(cause, StopSignal):
            reason, message, client = cause.reason, cause.message, cause.client
        else:
            reason, message, client = "SIGINT", "interrupted (SIGINT)", None
        extra = {} if client is None else {"client": client}
        self.arbiter.end(reason=reason, **extra)
        return RunStopped(message, reason=reason, client=client, t=self.env.now)

    def _run(self, until: float, progress: Callable[[float], None] | None,
             chunk: float) -> None:
        if not until > 0 or not math.isfinite(until):
            raise ValueError(f"until must be a positive number of seconds, got {until!r}")
        t = self.env.now
        while t < until and not self._stop.triggered:
            t = min(until, t + chunk)
            step = self.env.timeout(t - self.env.now)
            try:
                self.env.run(until=self.env.any_of([self._stop, step]))
            except DesRobotError as exc:
                # SimPy re-raises a copy built from the arguments; the original (with
                # its attributes, e.g. the time) is the copy's cause.
                cause = exc.__cause__
                raise (cause if isinstance(cause, type(exc)) else exc) from None
            except Exception as exc:
                # a process that is not a client's own generator (one a client started
                # with env.process, say) failed in user code: name that code, as for a
                # client. An error raised by des_robot itself (a check of a value a user
                # function returned, say) already says what is wrong: it goes on as is.
                cause = exc.__cause__ if isinstance(exc.__cause__, type(exc)) else exc
                where = user_summary(cause, fallback=False)
                if where is None:
                    raise
                raise SimulationError(
                    f"a process raised {type(cause).__name__}: {one_line(cause)} "
                    f"(in {where.name}, {where.filename}:{where.lineno})",
                    t=self.env.now) from None
            if progress is not None:
                progress(self.env.now)
        self.arbiter.end()


