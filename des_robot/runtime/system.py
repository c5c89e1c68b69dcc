"""The whole process network of one run: sonar ring, clients, server, controller, bumpers."""

from __future__ import annotations

import collections
import functools
import inspect
import itertools
import math
import random
import traceback
from collections.abc import Callable, Generator, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any, cast

import numpy as np
import simpy

from des_robot.core.commands import Command
from des_robot.core.model import Model
from des_robot.core.robot import Feed
from des_robot.core.sensors import ClientSpec
from des_robot.errors import DesRobotError, RunStopped, SimulationError
from des_robot.geometry import FiringSchedule, Pose, World
from des_robot.geometry.robot import body_for, ring_for, robot_of
from des_robot.geometry.sonar.noise import NoiseModel
from des_robot.geometry.sonar.ring import Scan
from des_robot.runtime.context import ClientContext, SensorBus
from des_robot.runtime.controller import Controller
from des_robot.runtime.driver import Segment, SimulatedLabmate
from des_robot.runtime.faults import FaultOptions
from des_robot.runtime.messages import Broadcast, Signature
from des_robot.runtime.params import Timing
from des_robot.runtime.server import PriorityFunction, Server
from des_robot.runtime.watchdog import StopRun, wall_clock
from des_robot.trace.records import Trace

__all__ = ["ClientDef", "Simulation", "StuckRule", "ring_for"]

ClientProcess = Callable[[ClientContext], Generator[simpy.Event, Any, None]]
_PACKAGE = str(Path(__file__).resolve().parent.parent)
_CLIENT_CODE = str(Path(__file__).resolve().parent / "clients.py")


@dataclass(frozen=True)
class ClientDef:
    """A client to start: its signature, its process function and its decision time."""

    spec: ClientSpec
    process: ClientProcess
    decision_time: float | None = None


@dataclass(frozen=True)
class StuckRule:
    """When the robot counts as stuck: its centre stays in a small box for too long.

    The centre is sampled every ``sample`` seconds; once the samples of the last ``window``
    seconds all fit in a box whose diagonal is below ``diagonal`` metres, a ``stuck`` record
    is written (once per episode, with the box), and a ``unstuck`` record when the robot
    leaves it again. Nothing is judged before ``after + window`` seconds, so the first
    ``after`` seconds (getting going) never count. A robot that wanders but never gets
    anywhere (a limit cycle) is caught this way, whatever distance it covers.
    """

    window: float = 120.0
    diagonal: float = 2.0
    after: float = 60.0
    sample: float = 1.0


class Simulation:
    """One run of a model in a world, with its clients, under one seed.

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
        The clients to run.
    timing : Timing, optional
        Time constants (default: :meth:`Timing.for_robot` of the model's robot).
    seed : int
        Seeds tie-breaks at the server and every client's own generator.
    trace : Trace, optional
        Where records go (a fresh in-memory trace if omitted).
    priorities : mapping, optional
        Dynamic priority functions by client name.
    stale : {"keep", "clear"}
        Commands arriving during a decision: kept for the next window or cleared (see
        :data:`des_robot.runtime.server.STALE_POLICIES`).
    hold : {"motion", "none"}
        Whether a running motion's priority is held against lower-priority commands (see
        :data:`des_robot.runtime.server.HOLD_POLICIES`).
    stuck : StuckRule or None
        When to write ``stuck`` records (``None``: never watch).
    noise : sequence of NoiseModel
        Sonar noise models (:mod:`des_robot.geometry.sonar.noise`), applied in order to each
        firing with the run's seeded generator.
    faults : FaultOptions, optional
        The server's fault tolerance, message faults and the watchdog (all off by default
        but the watchdog; see :mod:`des_robot.runtime.faults`).
    env : simpy.Environment, optional
        The environment to live in (a fresh one if omitted); a fleet
        (:class:`~des_robot.runtime.fleet.Fleet`) puts all its robots in one.
    """

    def __init__(self, model: Model, world: World, start: Pose, clients: Iterable[ClientDef],
                 *, timing: Timing | None = None, seed: int = 0, trace: Trace | None = None,
                 priorities: Mapping[str, PriorityFunction] | None = None,
                 noise: Sequence[NoiseModel] = (),
                 record_scans: bool = True, stale: str = "keep", hold: str = "motion",
                 stuck: StuckRule | None = StuckRule(),
                 faults: FaultOptions | None = None,
                 env: simpy.Environment | None = None) -> None:
        self.model = model
        self.world = world
        self.robot = robot = robot_of(model)
        self.timing = timing or Timing.for_robot(robot)
        self.seed = seed
        self.trace = trace or Trace()
        self.env = env = simpy.Environment() if env is None else env
        self.ring = ring_for(model)
        self.schedule = FiringSchedule.for_ring(self.ring, n_groups=self.timing.n_groups,
                                                v_s=self.timing.v_s)
        self.driver = SimulatedLabmate(env, world, start, self.ring, v_r=self.timing.v_r,
                                       w_r=self.timing.w_r, body=body_for(robot))
        # a scan asks for the poses of its firings up to one cycle back
        self.driver.keep_history = max(2.0, 2.0 * self.schedule.cycle)
        self.controller = Controller(env, model.automaton, self.driver, self.timing,
                                     self.trace, robot.actions())
        self.faults = faults or FaultOptions()
        self.server = Server(env, self.controller, self.timing, random.Random(seed),
                             self.trace, priorities, stale=stale, hold=hold,
                             faults=self.faults, seed=seed)
        self.bus = SensorBus(env, self.ring.n, self.ring.y_max, self._readings)
        self.noise = tuple(noise)
        for nm in self.noise:
            if not isinstance(nm, NoiseModel):
                raise TypeError(f"noise model {nm!r} has no apply(readings, scan, ring, rng)")
        self.record_scans = record_scans
        self._noise_rng = np.random.default_rng(seed)
        # a scan without geometry, for noise models that need none (``elementwise``)
        n = self.ring.n
        blank = np.full(n, np.nan)
        self._light_scan = (Scan(blank, blank, np.full(n, -1), np.full((n, 2), np.nan), blank)
                            if self.noise and all(getattr(nm, "elementwise", False)
                                                  for nm in self.noise) else None)
        self._seq = itertools.count(1)
        self.contexts: dict[str, ClientContext] = {}
        self.cpu = (simpy.Resource(env, capacity=int(self.timing.processors))
                    if self.timing.processors else None)
        """The processors the clients share, or ``None`` (one each)."""
        self.goal_time: float | None = None
        self.sightings: Callable[[list[tuple[float, Pose, Sequence[int]]], np.ndarray],
                                 None] | None = None
        """What else the ring sees besides the world (a fleet's other robots): called
        with the firings ``(time, pose, group)`` and the readings to lower in place."""
        self._stop = env.event()
        self.driver.on_done = self._on_done
        self.driver.on_contact = self._on_contact
        self.driver.on_segment = self._on_segment
        self.trace.emit(0.0, "start", seed=seed, world=world.name, x=start.x, y=start.y,
                        heading=start.heading, model=model.name)
        self._on_segment(self.driver.segment)
        env.process(self._sonar())
        self.stuck = stuck
        if stuck is not None:
            env.process(self._watch(stuck))
        for cdef in clients:
            self.add_client(cdef)

    # -- wiring --------------------------------------------------------------------------
    def add_client(self, cdef: ClientDef) -> None:
        """Connect a client to the server and start its process."""
        spec = cdef.spec
        if spec.name in self.contexts:
            raise ValueError(f"two clients are named {spec.name!r}")
        interp = dict(self.model.interpretations)  # per logical sensor, else the default
        for feeds in self.model.wiring.values():  # the wiring names a sensor's own T
            for feed in feeds.values():
                if isinstance(feed, Feed) and feed.interpretation is not None:
                    interp.setdefault(feed.sensor, interp[feed.interpretation])
        ctx = ClientContext(self.env, Signature(spec.name, spec.kind, spec.priority),
                            self.model.commands, self.bus, dict(self.model.sensors), interp,
                            self.timing.decision_time if cdef.decision_time is None
                            else cdef.decision_time,
                            random.Random(f"{self.seed}:{spec.name}"), self.trace,
                            lambda: next(self._seq), initial=self.model.automaton.initial,
                            actions=self.robot.bindings)
        ctx.outbox = self.server.connect(spec.name, ctx.deliver)
        ctx.cpu = self.cpu
        ctx.locks = frozenset(self.faults.locks)
        self.contexts[spec.name] = ctx
        try:
            gen = cdef.process(ctx)
        except Exception as exc:
            raise SimulationError(f"client {spec.name!r} raised {type(exc).__name__}: "
                                  f"{_one_line(exc)} ({_user_frame(exc)})", t=self.env.now
                                  ) from None
        if not inspect.isgenerator(gen):
            raise SimulationError(
                f"client {spec.name!r}: its process function must be a generator function "
                f"that yields SimPy events, but it returned {gen!r} "
                f"({_definition(cdef.process)})", t=self.env.now)
        self.env.process(self._guard(spec.name, cast("Generator[simpy.Event, Any, None]", gen)))

    def _guard(self, name: str, gen: Generator[simpy.Event, Any, None]
               ) -> Generator[simpy.Event, Any, None]:
        """Drive a client's generator, naming the client and its line when it misbehaves.

        It is also the watchdog of the client: resumed ``faults.watchdog_events`` times in
        a row at one instant, the client stops the run (or is isolated).
        """
        value: Any = None
        error: BaseException | None = None
        env = self.env
        limit = self.faults.watchdog_events
        last, same = -1.0, 0
        while True:
            try:
                event = gen.send(value) if error is None else gen.throw(error)
            except StopIteration:
                return
            except Exception as exc:
                message = (f"client {name!r} raised {type(exc).__name__}: "
                           f"{_one_line(exc)} ({_user_frame(exc)})")
                if self.faults.on_client_error == "isolate":
                    self._isolate(name, message, type(exc).__name__)
                    return
                raise SimulationError(message, t=self.env.now) from None
            if not isinstance(event, simpy.Event):
                frame = gen.gi_frame
                where = f"{frame.f_code.co_filename}:{frame.f_lineno}" if frame else "?"
                raise SimulationError(f"client {name!r} yielded {event!r}, which is not a "
                                      f"SimPy event ({where})", t=self.env.now)
            error = None
            try:
                value = yield event
            except GeneratorExit:
                gen.close()
                raise
            except BaseException as exc:  # a failed event or an interrupt: hand it on
                error = exc
            if env.now != last:
                last, same = env.now, 0
            else:
                same += 1
                if same >= limit:
                    self._watchdog(name, gen, limit)
                    return

    def _watchdog(self, name: str, gen: Generator[simpy.Event, Any, None], limit: int
                  ) -> None:
        """Client ``name`` keeps simulated time where it is: isolate it or stop the run."""
        frame = getattr(gen, "gi_frame", None)
        where = f"{frame.f_code.co_filename}:{frame.f_lineno}" if frame else "?"
        message = (f"watchdog: client {name!r} was resumed {limit} times at t="
                   f"{self.env.now:.3f} s without simulated time advancing ({where})")
        if self.faults.on_client_error == "isolate":
            gen.close()
            self._isolate(name, message, "watchdog")
            return
        raise StopRun("watchdog", message, name)

    def _isolate(self, name: str, message: str, error: str) -> None:
        """Cut a failed client off (``on_client_error="isolate"``); the others go on."""
        self.trace.emit(self.env.now, "client_failed", client=name, error=error,
                        message=message)
        self.server.isolate(name)

    def _locate(self, frame: FrameType | None) -> tuple[str | None, str]:
        """The client whose guard is on the stack of ``frame`` and the user line running."""
        client = None
        code = Simulation._guard.__code__
        f = frame
        while f is not None:
            if f.f_code is code:
                client = f.f_locals.get("name")
                break
            f = f.f_back
        pick = _user_of(traceback.extract_stack(frame)) if frame is not None else None
        return client, (f"{pick.filename}:{pick.lineno}" if pick is not None else "?")

    def _readings(self, firings: list[tuple[float, Sequence[int]]], values: np.ndarray
                  ) -> None:
        """Write the readings of firings (time, group) into the bus's ``values``."""
        poses = [(self.driver.pose_at_time(t), g) for t, g in firings]
        if not self.noise:
            self.ring.read_into(self.world, poses, values)
        elif self._light_scan is not None:
            # each reading's noise depends on that reading alone: compute only the group's
            # readings (the models still draw for every transducer, so the stream is the same)
            for (_, group), ideal in zip(poses, self.ring.ranges_batch(self.world, poses),
                                         strict=True):
                idx = list(group)
                readings = self._light_scan.incidence.copy()  # all nan
                readings[idx] = ideal
                for nm in self.noise:
                    readings = nm.apply(readings, self._light_scan, self.ring,
                                        self._noise_rng)
                values[idx] = np.clip(readings[idx], self.ring.y_min, self.ring.y_max)
        else:
            for pose, group in poses:  # the models need the whole scan (incidence angles)
                scan = self.ring.scan(self.world, pose)
                readings = scan.ranges.copy()
                for nm in self.noise:
                    readings = nm.apply(readings, scan, self.ring, self._noise_rng)
                values[list(group)] = self.ring.clip(readings)[list(group)]
        if self.sightings is not None:  # a fleet's other robots, seen at each firing's instant
            self.sightings([(t, p, g) for (t, _), (p, g) in zip(firings, poses, strict=True)],
                           values)

    def _sonar(self) -> Generator[simpy.Event, Any, None]:
        # The ring fires on a fixed schedule, so one event per cycle suffices: each group's
        # pose is taken from the robot's recent path at its own firing time, and its readings
        # count from its echo time (see SensorBus).
        t_m = self.schedule.t_m
        groups = [tuple(int(i) for i in g) for g in self.schedule.groups]
        cycle = t_m * len(groups)
        while True:
            t0 = self.env.now
            for k, g in enumerate(groups):
                self.bus.fire(t0 + k * t_m, g, t0 + (k + 1) * t_m)
            yield self.env.timeout(cycle)
            values = self.bus.current()
            if self.record_scans:
                self.trace.write_raw(self.env.now, "scan", "ranges",
                                     np.round(values, 3).tolist())
            self.bus.publish()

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
                self.trace.emit(now, "stuck", since=stuck_since, window=rule.window,
                                diagonal=round(diag, 6), box=[min(xs), min(ys), max(xs),
                                                              max(ys)])
            elif diag >= rule.diagonal and stuck_since is not None:
                self.trace.emit(now, "unstuck", since=stuck_since, x=p.x, y=p.y)
                stuck_since = None

    def _broadcast_event(self, name: str) -> None:
        self.server.broadcast(Broadcast(Command(name), "robot", self.controller.state,
                                        self.env.now))

    def _on_done(self) -> None:
        done = self.robot.done_event
        if done is not None and self.controller.event(done):
            self._broadcast_event(done)

    def _on_contact(self, side: str, pose: Pose, other: str | None = None) -> None:
        if other is None:
            self.trace.emit(self.env.now, "collision", x=pose.x, y=pose.y, side=side)
        else:
            self.trace.emit(self.env.now, "collision", x=pose.x, y=pose.y, side=side,
                            other=other)
        bumpers = self.robot.bumpers
        if side in bumpers.sides:
            self.controller.emergency(f"{side}-bumper", Command("STOP"), bumpers.event)
            self._broadcast_event(bumpers.event)
        else:
            # touched where no bumper is (a fleet's robot on a side): the driver has stopped,
            # so the motion is over as if it had run out; without this the state (and the
            # server's hold on the motion's priority) would stay on a motion that never ends
            self._on_done()

    def _on_segment(self, seg: Segment) -> None:
        m = seg.motion
        self.trace.emit(self.env.now, "motion", x=seg.pose.x, y=seg.pose.y,
                        heading=seg.pose.heading, v=m.v, w=m.w,
                        client=self.controller.mover if (m.v or m.w) else None)

    # -- running -------------------------------------------------------------------------
    def goal_reached(self, t: float) -> None:
        """Record that the goal was reached and end the run."""
        if self.goal_time is None:
            self.goal_time = t
            p = self.driver.get_position()
            self.trace.emit(t, "goal", x=p.x, y=p.y)
            if not self._stop.triggered:
                self._stop.succeed()

    def run(self, until: float, *, progress: Callable[[float], None] | None = None,
            chunk: float = 5.0, wall_limit: float | None = None,
            stall: float | None = None) -> None:
        """Run to simulated time ``until`` (or the goal), calling ``progress(t)`` per chunk.

        ``wall_limit`` and ``stall`` (wall-clock seconds) arm the wall-clock watch of
        :func:`des_robot.runtime.watchdog.wall_clock` (main thread, POSIX only).

        Raises
        ------
        SimulationError
            When a client raises; the trace keeps every record up to that moment.
        RunStopped
            When the run was stopped from outside its events: the watchdog, the wall-clock
            watch, SIGINT (``KeyboardInterrupt``) or a :class:`StopRun` raised by a signal
            handler. The trace then ends with an ``end`` record giving the ``reason``.
        """
        try:
            with wall_clock(self.env, limit=wall_limit, stall=stall, locate=self._locate):
                self._run(until, progress, chunk)
        except (StopRun, KeyboardInterrupt) as exc:
            raise self._stopped(exc) from None
        finally:
            self.trace.close()

    def _stopped(self, exc: BaseException) -> RunStopped:
        """Write the ``end`` record of a run stopped from outside; the error to raise."""
        cause = exc.__cause__ if isinstance(exc.__cause__, StopRun) else exc
        if isinstance(cause, StopRun):
            reason, message, client = cause.reason, cause.message, cause.client
        else:
            reason, message, client = "SIGINT", "interrupted (SIGINT)", None
        extra = {} if client is None else {"client": client}
        p = self.driver.get_position()
        self.trace.emit(self.env.now, "end", state=self.controller.state, x=p.x, y=p.y,
                        heading=p.heading, reason=reason, **extra)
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
                where = _user_summary(cause, fallback=False)
                if where is None:
                    raise
                raise SimulationError(
                    f"a process raised {type(cause).__name__}: {_one_line(cause)} "
                    f"(in {where.name}, {where.filename}:{where.lineno})",
                    t=self.env.now) from None
            if progress is not None:
                progress(self.env.now)
        p = self.driver.get_position()
        self.trace.emit(self.env.now, "end", state=self.controller.state, x=p.x, y=p.y,
                        heading=p.heading)


def _one_line(exc: BaseException) -> str:
    one = getattr(exc, "one_line", None)
    return str(one() if callable(one) else exc).replace("\n", " ")


def _definition(func: Any) -> str:
    """``file:line`` where a function is defined (through partials)."""
    while isinstance(func, functools.partial):
        func = func.func
    code = getattr(func, "__code__", None)
    return f"{code.co_filename}:{code.co_firstlineno}" if code is not None else repr(func)


def _user_frame(exc: BaseException) -> str:
    """``file:line`` of the innermost frame of the client's own code."""
    pick = _user_summary(exc)
    return f"{pick.filename}:{pick.lineno}" if pick is not None else "?"


def _user_summary(exc: BaseException, *, fallback: bool = True
                  ) -> traceback.FrameSummary | None:
    """The innermost frame outside SimPy and des_robot, else (with ``fallback``) the last."""
    return _user_of(traceback.extract_tb(exc.__traceback__), fallback=fallback)


def _user_of(frames: traceback.StackSummary, *, fallback: bool = True
             ) -> traceback.FrameSummary | None:
    """Of ``frames``, the innermost outside SimPy and des_robot (else, the last)."""
    pick = None
    for f in frames:
        path = str(Path(f.filename).resolve())
        if "simpy" in Path(path).parts:
            continue
        if path.startswith(_PACKAGE) and path != _CLIENT_CODE:
            continue
        pick = f
    if pick is None and frames and fallback:
        pick = frames[-1]
    return pick
