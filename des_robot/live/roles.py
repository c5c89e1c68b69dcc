"""The three kinds of process of a live run: the server, the robot and each client.

Rank 0 runs the :class:`~des_robot.runtime.server.Server` with its
:class:`~des_robot.runtime.controller.Controller`, whose driver is a :class:`RemoteDriver`
speaking to rank 1; rank 1 runs the robot (:class:`RobotProcess`: the simulated LABMATE
and its sonar ring in real time, the place where a real robot's driver plugs in); ranks 2..
run one client each, in a :class:`~des_robot.live.context.LiveContext`. Every process
keeps its own SimPy environment on the wall clock (:class:`~des_robot.live.clock.RealTime`).

The messages are :mod:`des_robot.live.wire`'s frozen dataclasses; each process hands what
arrives to the handler of its type, and notes the latency of every message per channel
(``navigator->server``, ``server->robot``, ``robot->navigator`` for scans...).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import json
import os
import signal
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import simpy

from des_robot.errors import DesRobotError, one_line
from des_robot.experiments.recipes import Frame
from des_robot.experiments.resolve import Overrides, Resolved, RunView, resolve
from des_robot.experiments.scenario import Scenario, load_scenario
from des_robot.geometry import FiringSchedule, Motion, Pose, pose_at
from des_robot.geometry.contact import Touch
from des_robot.geometry.robot import ring_for
from des_robot.live import signals, wire
from des_robot.live.clock import RealTime, stats
from des_robot.live.context import LiveBus, LiveContext, Outbox
from des_robot.live.outcome import LiveOutcome
from des_robot.live.outputs import TraceStream
from des_robot.live.transport import Transport
from des_robot.runtime.arbiter import Arbiter
from des_robot.runtime.faults import FaultOptions
from des_robot.runtime.guard import guard, start_client, user_summary
from des_robot.runtime.plant import Plant
from des_robot.trace import kinds
from des_robot.trace.records import Trace

__all__ = ["LiveOptions", "RemoteDriver", "RobotProcess", "ServerLost", "run_rank",
           "stopped_before_start"]

SERVER, ROBOT = 0, 1
FLUSH = 0.25
"""Wall seconds between two batches of trace records (and signs of life) to rank 0, and
between two signs of life of rank 0 to the others."""
HOLD = 1.0
"""Wall seconds rank 0 holds the records back before it streams them to disk: a batch
comes every FLUSH s, so a record older than that has arrived and can be written in order."""
PINGS = 200
"""Round trips between rank 0 and rank 1 before the start: the transport's own latency."""


@dataclass(frozen=True)
class LiveOptions:
    """What ``des-robot live`` asks of every rank."""

    scenario: str
    out: str
    speed: float = 1.0
    until: float | None = None
    transport: str = "mpi"
    on_client_error: str | None = None
    """``"stop"`` or ``"isolate"`` (``None``: the scenario's faults)."""
    silence: float = 2.0
    """Wall seconds without a word from a process (a client, the robot, the server) before
    it counts as dead or hung."""
    slack: float = 1.0
    """Simulated seconds a process's clock may fall behind the wall clock times ``speed``
    before the run stops (``"behind"``)."""
    seed: int | None = None
    world: str | None = None
    view: bool = True
    """Whether rank 0 writes ``view.html``, the trace's replay page, with the outputs."""


class Stop(Exception):
    """A signal asked this process to stop (``reason``: ``"SIGTERM"``, ``"SIGINT"``)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


class ServerLost(DesRobotError):
    """The server process (rank 0) went silent: this rank stopped (exit 1)."""


class ClientHung(Exception):
    """The client's code ran for too long without yielding (the live watchdog)."""


@dataclass
class Setup(RunView):
    """What every rank loads: the scenario resolved for a live run, and the ranks' names."""

    run: Resolved
    names: list[str] = field(default_factory=list)

    @property
    def sc(self) -> Scenario:
        """The scenario (as the live modules name it)."""
        return self.run.scenario

    @property
    def faults(self) -> FaultOptions:
        """The run's fault options."""
        return self.run.options.faults

    @classmethod
    def load(cls, opts: LiveOptions) -> Setup:
        """Load and resolve the scenario file as ``des-robot run`` does (the one resolver)."""
        sc = load_scenario(opts.scenario)
        faults = sc.faults or FaultOptions()
        if opts.on_client_error is not None:
            faults = dataclasses.replace(faults, on_client_error=opts.on_client_error)
        run = resolve(sc, Overrides(world=opts.world, until=opts.until, faults=faults),
                      seed=opts.seed, door="live")
        names = ["server", "robot", *[c.name for c in run.robot.clients]]
        return cls(run, names)


class Node:
    """What every rank shares: the transport, the clock, the records and the latencies."""

    def __init__(self, transport: Transport, setup: Setup, opts: LiveOptions) -> None:
        self.tx = transport
        self.setup = setup
        self.opts = opts
        self.rank = transport.rank
        self.name = setup.names[self.rank]
        self.env = simpy.Environment()
        self.trace = Trace()
        self.latency: dict[str, list[float]] = {}
        self.clock: RealTime | None = None
        self.dead: set[int] = set()
        self.heard: dict[int, float] = {}
        """Per rank, the ``time.monotonic()`` of its last message."""
        self.server_lost = False
        """Whether this rank (not the server) stopped because the server went silent."""

    def send(self, dest: int, message: wire.Message) -> None:
        """Send ``message``, stamped with the wall time now, to rank ``dest`` (if not dead)."""
        if dest in self.dead:
            return
        if not self.tx.send(dest, wire.pack(message, time.time())):
            self.dead.add(dest)

    def received(self, src: int, data: Any) -> wire.Message:
        """The message that arrived from ``src``, its latency noted on its channel."""
        envelope = wire.unpack(data)
        message = envelope.message
        self.heard[src] = time.monotonic()
        if src >= 0 and type(message) not in wire.UNTIMED:
            channel = f"{self.setup.names[src]}->{self.name}"
            self.latency.setdefault(channel, []).append(time.time() - envelope.sent)
        return message

    def start_clock(self, t0: float, handle: Callable[[int, Any], None]) -> RealTime:
        """The real-time loop of this rank from the common start ``t0``."""
        self.clock = RealTime(self.env, self.tx, handle, t0, self.opts.speed,
                              slack=self.opts.slack,
                              on_behind=None if self.rank == SERVER else self._behind)
        if self.rank != SERVER:
            self.heard[SERVER] = time.monotonic()
            self.clock.ticks.append(self._watch_server)
        return self.clock

    def _behind(self, late: float) -> None:
        """Tell rank 0 that this rank fell behind (it stops the run)."""
        self.send(SERVER, wire.Behind(self.name, late))

    def _watch_server(self) -> None:
        """Stop this rank's loop once the server is silent for ``silence`` wall seconds.

        The server sends :class:`~des_robot.live.wire.Alive` every :data:`FLUSH` s.
        """
        clock = self.clock
        if clock is not None and clock.stopped is None and \
                time.monotonic() - self.heard.get(SERVER, 0.0) > self.opts.silence:
            self.server_lost = True
            clock.stopped = "server-lost"

    def stats(self) -> dict[str, Any]:
        """What this rank measured: slip, CPU seconds, latencies (raw samples)."""
        clock = self.clock
        return {"rank": self.rank, "name": self.name, "host": socket.gethostname(),
                "slip": stats(clock.slip if clock is not None else []),
                "passes": clock.passes if clock is not None else 0,
                "cpu": time.process_time(),
                "latency": {k: stats(v) for k, v in self.latency.items()}}


def await_go(node: Node) -> float:
    """Report ready to rank 0, answer its pings, and return the start ``t0`` it sends."""
    node.send(SERVER, wire.Ready(node.rank, socket.gethostname(), os.getpid()))
    deadline = time.monotonic() + 300.0
    spin = 0.0
    while time.monotonic() < deadline:
        for src, data in node.tx.poll():
            match wire.unpack(data).message:
                case wire.Ping(t):  # answer at once, then look without sleeping for a while
                    node.send(src, wire.Pong(t))
                    spin = time.monotonic() + 0.05
                case wire.Go(t0):
                    return float(t0)
                case wire.Stop():
                    raise Stop("stopped before the start")
        if time.monotonic() >= spin:
            node.tx.wait(0.01)
    raise Stop("no start from rank 0 within 300 s")


def _flusher(node: Node, *, every: float = FLUSH) -> Callable[[], None]:
    """A tick that sends the records kept so far to rank 0 every ``every`` wall seconds."""
    last = [time.monotonic()]

    def tick() -> None:
        now = time.monotonic()
        if now - last[0] >= every:
            last[0] = now
            batch, node.trace.records = node.trace.records, []
            node.send(SERVER, wire.Records(batch))

    return tick


def _finish(node: Node) -> None:
    """Send the last records and the measurements to rank 0."""
    batch, node.trace.records = node.trace.records, []
    node.send(SERVER, wire.Records(batch))
    node.send(SERVER, wire.Bye(node.stats()))


# -- the robot -----------------------------------------------------------------------------
class RemoteDriver:
    """The :class:`~des_robot.runtime.driver.Driver` the server's controller drives.

    Each call is a :class:`~des_robot.live.wire.Drive` message to the robot process,
    numbered so that a :class:`~des_robot.live.wire.Done`
    that crossed a newer command on the way is not taken for that command's end. The pose
    is the robot's latest segment (start pose, time, speeds), reported on every change and
    followed exactly in between, as a real robot's odometry would be read.
    """

    def __init__(self, node: Node, start: Pose, n: int) -> None:
        self.node = node
        self.seq = 0
        self.segment = (start, 0.0, Motion.translate(0.0))
        self.sonars = np.zeros(n)

    def _drive(self, action: str, args: tuple[float, int] | tuple[()] = (),
               speed: float | None = None) -> None:
        self.seq += 1
        sent: tuple[float, int] | tuple[float, int, float] | tuple[()] = (
            args if speed is None or not args else (*args, speed))
        self.node.send(ROBOT, wire.Drive(self.seq, action, sent))

    def go(self, distance: float, direction: int, speed: float | None = None) -> None:
        """Start translating (see :class:`~des_robot.runtime.driver.Driver`)."""
        self._drive("go", (distance, direction), speed)

    def turn(self, angle: float, direction: int, rate: float | None = None) -> None:
        """Start turning in place."""
        self._drive("turn", (angle, direction), rate)

    @property
    def moving(self) -> bool:
        """Whether the robot's latest reported segment moves."""
        motion = self.segment[2]
        return motion.v != 0.0 or motion.w != 0.0

    def stop(self) -> None:
        """Stop at once."""
        self._drive("stop")

    def read_sonars(self) -> np.ndarray:
        """The latest scan the robot sent."""
        return self.sonars.copy()

    def get_position(self) -> Pose:
        """The pose now, on the robot's latest reported segment."""
        return self.get_position_at(self.node.env.now)

    def get_position_at(self, t: float) -> Pose:
        """The pose at simulated time ``t``, on the robot's latest reported segment."""
        pose, t0, motion = self.segment
        return pose_at(pose, motion, max(0.0, t - t0))


class RobotProcess:
    """Rank 1: the robot in real time, its sonar ring, and the link to the server.

    It drives a :class:`~des_robot.runtime.driver.SimulatedDrive` in the scenario's world.
    A real robot plugs in here: replace the simulated driver by one that implements the
    same :class:`~des_robot.runtime.driver.Driver` calls on the hardware (``go``, ``turn``,
    ``stop``, ``get_position``, ``read_sonars``), calls ``on_done`` when a bounded motion
    ends and ``on_contact`` when the body touches something (where: a
    :class:`~des_robot.geometry.contact.Touch`), and send the ring's readings as they come
    (``docs/live.md``).
    """

    def __init__(self, node: Node) -> None:
        self.node = node
        s = node.setup
        self.model = s.model
        self.plant = Plant(node.env, s.model, s.world, s.start, s.timing,
                           noise=s.options.noise, seed=s.seed,
                           on_done=lambda: node.send(SERVER, wire.Done(self.seq)),
                           on_contact=self._contact, on_segment=self._segment)
        self.ring = self.plant.ring
        self.schedule = self.plant.schedule
        self.driver = self.plant.driver
        self.seq = 0
        """The number of the server's last drive command."""
        self.plant.warm(s.start)  # load the sonar kernel before the clock starts

    def _segment(self, seg: Any) -> None:
        p = seg.pose
        self.node.send(SERVER, wire.SegmentMsg(seg.t0, p.x, p.y, p.heading, seg.motion.v,
                                               seg.motion.w))

    def _contact(self, touch: Touch, pose: Pose, other: str | None = None) -> None:
        # the server's arbiter records it and reacts, as in a simulated run
        self.node.send(SERVER, wire.Contact(self.seq, touch.side, touch.bearing, pose.x,
                                            pose.y, pose.heading, other))

    def _scan(self, now: float, values: np.ndarray) -> None:
        rounded = np.round(values, 3).tolist()
        self.node.trace.write_raw(now, kinds.SCAN, "ranges", rounded)
        scan = wire.ScanMsg(now, rounded)
        for r in range(self.node.tx.size):
            if r != ROBOT:
                self.node.send(r, scan)

    def handle(self, src: int, data: Any) -> None:
        """A message from the server: a drive command, or the end of the run."""
        clock = self.node.clock
        match self.node.received(src, data):
            case wire.Drive(seq, "go", (distance, direction, *level)):
                self.seq = seq
                self.driver.go(distance, direction, *level)
            case wire.Drive(seq, "turn", (angle, direction, *level)):
                self.seq = seq
                self.driver.turn(angle, direction, *level)
            case wire.Drive(seq):
                self.seq = seq
                self.driver.stop()
            case wire.Stop() if clock is not None:
                clock.stopped = "stop"

    def run(self, t0: float) -> None:
        """Run until the server says stop."""
        clock = self.node.start_clock(t0, self.handle)
        clock.ticks.append(_flusher(self.node))
        self._segment(self.driver.segment)
        self.node.env.process(self.plant.sonar(self._scan))
        clock.run()
        self.driver.stop()


# -- a client ------------------------------------------------------------------------------
class ClientProcess:
    """Rank 2..: one client of the scenario, in a :class:`LiveContext`."""

    def __init__(self, node: Node) -> None:
        self.node = node
        s = node.setup
        model = s.model
        recipe = s.run.robot.clients[node.rank - 2]
        spec = recipe.spec(model)
        self.spec = spec
        ring = ring_for(model)
        schedule = FiringSchedule.for_ring(ring, n_groups=s.timing.n_groups, v_s=s.timing.v_s)
        frame = Frame(model, s.world, s.goal, s.timing, ring, schedule, s.seed,
                      report_goal=self._goal)
        self.process = recipe.make(frame)
        count = iter(range(1, 1 << 62))
        self.bus = LiveBus(node.env, ring.n, ring.y_max)
        self.goal_time: float | None = None
        outbox = Outbox(lambda m: node.send(SERVER, wire.ToServer(m)))
        self.ctx = LiveContext(node.env, spec, model, self.bus, outbox, seed=s.seed,
                               trace=node.trace, seq=lambda: next(count) * 1000 + node.rank,
                               decision_time=s.timing.decision_time
                               if recipe.decision_time is None else recipe.decision_time,
                               locks=frozenset(s.faults.locks), goal=self._goal)
        self.failed: str | None = None

    def _goal(self, t: float) -> None:
        """Tell the server the goal is reached (it records it and ends the run)."""
        if self.goal_time is None:
            self.goal_time = t
            self.node.send(SERVER, wire.GoalMsg(t))

    def _fail(self, error: str, message: str) -> None:
        if self.failed is None:
            self.failed = error
            self.node.send(SERVER, wire.Failed(self.spec.name, error, message))
            if self.node.clock is not None:
                self.node.clock.stopped = "failed"

    def handle(self, src: int, data: Any) -> None:
        """A message: the server's replies and broadcasts, the robot's scans, the stop."""
        clock = self.node.clock
        match self.node.received(src, data):
            case wire.ToClient(message):
                self.ctx.deliver(message)
            case wire.ScanMsg(t, values):
                self.bus.receive(values, t)
            case wire.Stop() if clock is not None:
                clock.stopped = "stop"

    def run(self, t0: float) -> None:
        """Run the client until the server says stop (or the client fails)."""
        node = self.node
        clock = node.start_clock(t0, self.handle)
        clock.ticks.append(_flusher(node))
        gen = start_client(self.spec.name, self.process, self.ctx, self._fail)
        if gen is None:
            return
        node.env.process(guard(node.env, self.spec.name, gen, self._fail, hung=ClientHung))
        limit = 0.6 * node.opts.silence

        def hung(_sig: int, _frame: Any) -> None:
            raise ClientHung(f"its code ran {limit:.1f} s (wall clock) without yielding")

        old = signal.signal(signal.SIGALRM, hung)
        try:
            while clock.stopped is None:
                signal.setitimer(signal.ITIMER_REAL, limit)
                try:
                    clock.step()
                except ClientHung as exc:
                    # raised inside SimPy rather than in the client's own frames
                    self._fail("watchdog", f"client {self.spec.name!r}: {exc}")
                finally:
                    signal.setitimer(signal.ITIMER_REAL, 0)
                if clock.stopped is None:
                    wait = node.env.peek() - clock.now()
                    node.tx.wait(min(0.05, max(0.0, wait / clock.speed)))
        finally:
            signal.signal(signal.SIGALRM, old)
        if self.failed is not None:  # stay reachable until the server says stop
            clock.stopped = None
            clock.ticks.append(lambda: None)
            deadline = time.monotonic() + 5.0
            while clock.stopped is None and time.monotonic() < deadline:
                for _src, data in node.tx.poll():
                    if isinstance(wire.unpack(data).message, wire.Stop):
                        clock.stopped = "stop"
                node.tx.wait(0.05)


# -- the server ----------------------------------------------------------------------------
class ServerProcess:
    """Rank 0: the server and its controller, the run's clock and its outputs."""

    def __init__(self, node: Node) -> None:
        self.node = node
        s = node.setup
        env = node.env
        # the transport is the message latency: the server's own channels add none
        timing = s.timing.with_(message_latency=0.0)
        ring = ring_for(s.model)
        self.driver = RemoteDriver(node, s.start, ring.n)
        self.arbiter = Arbiter(env, s.model, self.driver, timing, node.trace,
                               options=s.options, seed=s.seed, on_goal=self._goal)
        self.controller = self.arbiter.controller
        self.server = self.arbiter.server
        self.outboxes = {}
        for rank in range(2, node.tx.size):
            name = s.names[rank]
            self.outboxes[rank] = self.server.connect(
                name, functools.partial(self._to_client, rank))
        node.trace.emit(0.0, kinds.START, seed=s.seed, world=s.world.name, x=s.start.x,
                        y=s.start.y, heading=s.start.heading, model=s.model.name, live=True,
                        speed=node.opts.speed, transport=node.opts.transport,
                        ranks=node.tx.size)
        self.records: list[dict[str, Any]] = []
        self.byes: dict[int, dict[str, Any]] = {}
        self.heard: dict[int, float] = {}
        self.failed: dict[int, str] = {}
        self.stop_reason: str | None = None
        self.baseline: list[float] = []
        self.stream: TraceStream | None = None
        """The trace as it is streamed to disk during the run (opened at the start)."""
        self._own = 0
        """How many of rank 0's own records went to the stream so far."""

    def _to_client(self, rank: int, message: Any) -> None:
        self.node.send(rank, wire.ToClient(message))

    # -- set-up --------------------------------------------------------------------------
    def gather(self, pending: list[str], timeout: float = 120.0) -> float:
        """Wait for every rank to be ready, measure the transport, and give the start.

        Writes ``ranks.json`` into the output folder: each rank's name, host and process
        id (to find a process of the run), and the common start.
        """
        node = self.node
        ready = {SERVER: wire.Ready(SERVER, socket.gethostname(), os.getpid())}
        deadline = time.monotonic() + timeout
        while len(ready) < node.tx.size:
            if pending:
                raise Stop(pending[0])
            if time.monotonic() > deadline:
                missing = sorted(set(range(node.tx.size)) - set(ready))
                raise Stop(f"ranks {missing} were not ready within {timeout:g} s")
            for src, data in node.tx.poll():
                msg = wire.unpack(data).message
                if isinstance(msg, wire.Ready):
                    ready[src] = msg
            node.tx.wait(0.01)
        for _ in range(PINGS):  # round trips to the robot: the transport's own latency
            t = time.perf_counter()
            node.send(ROBOT, wire.Ping(t))
            spin = time.monotonic() + 5.0
            while time.monotonic() < spin:  # without sleeping: the transport's own figure
                if wire.Pong(t) in (wire.unpack(d).message for _, d in node.tx.poll()):
                    break  # (not a late answer to an earlier ping)
            self.baseline.append((time.perf_counter() - t) / 2)
        t0 = time.time() + 0.2
        out = Path(node.opts.out)
        out.mkdir(parents=True, exist_ok=True)
        names = node.setup.names
        (out / "ranks.json").write_text(json.dumps(
            {"t0": t0, "transport": node.opts.transport, "speed": node.opts.speed,
             "ranks": [{"rank": r, "name": names[r], "host": m.host, "pid": m.pid}
                       for r, m in sorted(ready.items())]}, indent=2) + "\n",
            encoding="utf-8")
        self.stream = TraceStream(out / "trace.jsonl")
        for r in range(1, node.tx.size):
            node.send(r, wire.Go(t0))
        return t0

    # -- running -------------------------------------------------------------------------
    def handle(self, src: int, data: Any) -> None:
        """Every message that reaches the server process."""
        node = self.node
        msg = node.received(src, data)
        self.heard[src] = time.monotonic()
        match msg:
            case wire.ToServer(message):
                box = self.outboxes.get(src)
                if box is not None and src not in self.failed:
                    box.send(message)
            case wire.Records(batch):
                self.records.extend(batch)
                if self.stream is not None:
                    self.stream.add(batch)
            case wire.Behind(name, late):
                self._behind(name, late)
            case wire.SegmentMsg(t0, x, y, h, v, w):
                self.driver.segment = (Pose(x, y, h), t0, Motion(v, w))
                node.trace.emit(t0, kinds.MOTION, x=x, y=y, heading=h, v=v, w=w,
                                client=self.controller.mover if (v or w) else None)
            case wire.ScanMsg(_t, values):
                self.driver.sonars = np.asarray(values, dtype=float)
            case wire.Done(seq):
                if seq == self.driver.seq:  # not a done that crossed a newer command
                    self.arbiter.done()
            case wire.Contact(_seq, side, bearing, x, y, h, other):
                self.arbiter.contact(Touch(side, bearing), Pose(x, y, h), other)
            case wire.Failed(_client, error, message):
                self._client_failed(src, error, message)
            case wire.GoalMsg():
                self.arbiter.goal(node.env.now)
            case wire.Bye(stats):
                self.byes[src] = stats

    def _goal(self, _t: float) -> None:
        if self.node.clock is not None:
            self.node.clock.stopped = "goal"

    @property
    def goal(self) -> float | None:
        """When the goal was reached (``None``: not reached)."""
        return self.arbiter.goal_time

    def _client_failed(self, rank: int, error: str, message: str) -> None:
        if rank in self.failed:
            return
        self.failed[rank] = error
        name = self.node.setup.names[rank]
        node = self.node
        if node.setup.faults.on_client_error == "isolate":
            node.trace.emit(node.env.now, kinds.CLIENT_FAILED, client=name, error=error,
                            message=message)
            self.server.isolate(name)
        elif node.clock is not None:
            node.trace.emit(node.env.now, kinds.CLIENT_FAILED, client=name, error=error,
                            message=message)
            node.clock.stopped = "client-failed"
            self.stop_reason = message

    def _behind(self, name: str, late: float) -> None:
        """A process fell more than ``--slack`` behind: the run no longer keeps up; stop it."""
        clock = self.node.clock
        if clock is None or clock.stopped not in (None, "until"):
            return
        opts = self.node.opts
        clock.stopped = "behind"
        self.stop_reason = (f"the {name} process fell {late:.2f} simulated s behind the wall "
                            f"clock at --speed {opts.speed:g} (allowed: --slack {opts.slack:g}"
                            f" s): this machine does not keep up; lower --speed")

    def _robot_lost(self, limit: float, heard: float) -> None:
        """The robot went silent: stop commanding it, hold its last known pose, stop the run."""
        node = self.node
        node.dead.add(ROBOT)  # no more drive commands to it
        driver = self.driver
        t_heard = max(0.0, node.env.now - (time.monotonic() - heard) * node.opts.speed)
        driver.segment = (driver.get_position_at(t_heard), t_heard, Motion.translate(0.0))
        self.failed[ROBOT] = "lost"
        if node.clock is not None and node.clock.stopped is None:
            node.clock.stopped = "robot-lost"
            self.stop_reason = (f"the robot process (rank 1) sent nothing for {limit:g} s "
                                f"(wall clock): its process died or hangs; the server "
                                f"stopped commanding it (last heard at t={t_heard:.1f} s)")

    def _alive(self) -> Callable[[], None]:
        """A tick that tells every rank, every FLUSH wall seconds, that the server is there."""
        last = [0.0]

        def tick() -> None:
            now = time.monotonic()
            if now - last[0] >= FLUSH:
                last[0] = now
                for r in range(1, self.node.tx.size):
                    self.node.send(r, wire.Alive())
                self._stream()

        return tick

    def _stream(self) -> None:
        """Write to disk the records older than :data:`HOLD` (those no batch can precede)."""
        node = self.node
        if self.stream is None or node.clock is None:
            return
        own = node.trace.records
        self.stream.add(own[self._own:])
        self._own = len(own)
        self.stream.write_upto(node.clock.now() - HOLD * node.opts.speed)

    def _watch(self) -> None:
        """A client, or the robot, silent for ``silence`` wall seconds has died or hangs."""
        now = time.monotonic()
        limit = self.node.opts.silence
        heard = self.heard.get(ROBOT, now)
        if ROBOT not in self.failed and now - heard > limit:
            self._robot_lost(limit, heard)
        for rank in range(2, self.node.tx.size):
            if rank not in self.failed and now - self.heard.get(rank, now) > limit:
                self._client_failed(rank, "lost", f"client {self.node.setup.names[rank]!r} "
                                                  f"sent nothing for {limit:g} s (wall "
                                                  f"clock): its process died or hangs")

    def run(self, t0: float, until: float) -> str:
        """Run to ``until`` simulated seconds (or the goal, a failure, a signal)."""
        node = self.node
        now = time.monotonic()
        self.heard = dict.fromkeys(range(1, node.tx.size), now)
        clock = node.start_clock(t0, self.handle)
        clock.on_behind = functools.partial(self._behind, "server")
        clock.ticks += [self._watch, self._alive()]
        try:
            clock.run(until)
        except Exception as exc:  # the server or controller failed: end the run, say why
            clock.stopped = "error"
            # name the user's code where it failed, as the simulator does
            cause = exc.__cause__ if isinstance(exc.__cause__, type(exc)) else exc
            frame = user_summary(cause, fallback=False)
            where = "" if frame is None else f" (in {frame.name}, {frame.filename}:" \
                                             f"{frame.lineno})"
            self.stop_reason = f"the server process failed at t={node.env.now:.3f} s: " \
                               f"{type(cause).__name__}: {one_line(cause)}{where}"
        return clock.stopped or "until"

    def end(self, reason: str) -> None:
        """Write the ``end`` record, stop every rank and collect their last records."""
        node = self.node
        self.arbiter.end(**({} if reason in ("until", "goal") else {"reason": reason}))
        for r in range(1, node.tx.size):
            node.send(r, wire.Stop())
        waiting = set(range(1, node.tx.size)) - set(self.byes)
        deadline = time.monotonic() + 3.0
        while waiting - set(self.byes) and time.monotonic() < deadline:
            for src, data in node.tx.poll():
                match wire.unpack(data).message:
                    case wire.Records(batch):
                        self.records.extend(batch)
                    case wire.Bye(stats):
                        self.byes[src] = stats
            waiting = {r for r in waiting if r not in self.byes and r not in node.dead
                       and not (r in self.failed and self.failed[r] == "lost")}
            node.tx.wait(0.02)
        self.byes[SERVER] = node.stats()
        if self.stream is not None:  # the outputs write the whole trace in its place
            self.stream.close()


def run_rank(transport: Transport, opts: LiveOptions) -> LiveOutcome | None:
    """Run this process's part of the live run; on rank 0 return what the outputs need.

    Rank 0 returns the :class:`~des_robot.live.outcome.LiveOutcome` for
    :func:`des_robot.live.outputs.write_outputs`; the other ranks return ``None``.
    """
    setup = Setup.load(opts)
    if transport.size != len(setup.names):
        raise ValueError(f"{opts.scenario}: the scenario has {len(setup.names) - 2} clients, "
                         f"so a live run needs {len(setup.names)} processes (server, robot, "
                         f"one per client), not {transport.size}")
    node = Node(transport, setup, opts)
    pending = signals.PENDING

    def stop(reason: str) -> None:
        if node.clock is not None and node.clock.stopped is None:
            node.clock.stopped = reason

    signals.install()  # again: a no-op if the command line took them already
    signals.on_stop(stop)
    until = setup.run.until
    if node.rank == SERVER:
        srv = ServerProcess(node)
        try:
            t0 = srv.gather(pending)
            reason = pending[0] if pending else srv.run(t0, until)
        except Stop as exc:  # a signal, or a rank that never came, before the start
            reason = exc.reason if exc.reason in ("SIGTERM", "SIGINT") else "error"
            srv.stop_reason = None if reason != "error" else exc.reason
        srv.end(reason)
        records = srv.records + node.trace.records
        return LiveOutcome(records, srv.byes, srv.baseline, reason, setup, srv.failed, until,
                           srv.stop_reason, opts.transport, opts.speed)
    role: RobotProcess | ClientProcess = (RobotProcess(node) if node.rank == ROBOT
                                          else ClientProcess(node))
    start: float | None = None
    with contextlib.suppress(Stop):  # stopped before the start: send what there is
        start = await_go(node)
    if start is not None and not pending:
        role.run(start)
    _finish(node)
    if node.server_lost and node.rank == ROBOT:  # one line for the run, not one per rank
        raise ServerLost(f"live run: the server process (rank 0) sent nothing for "
                         f"{opts.silence:g} s (wall clock): it died or hangs; the robot "
                         f"stopped, and the records streamed so far are in {opts.out}/"
                         f"trace.jsonl")
    return None


class _Nowhere:
    """A transport to ranks that never started: every send fails, nothing arrives."""

    def __init__(self, size: int) -> None:
        self.rank, self.size = SERVER, size

    def send(self, dest: int, obj: Any) -> bool:
        return False

    def poll(self) -> list[tuple[int, Any]]:
        return []

    def wait(self, timeout: float) -> None:
        pass

    def close(self) -> None:
        pass


def stopped_before_start(setup: Setup, opts: LiveOptions, reason: str) -> LiveOutcome:
    """The outcome of a run stopped (``reason``) before its processes started or gave word.

    What rank 0 would have written: the ``start`` record and the ``end`` at 0 with the
    reason, so that a stop at any moment leaves the outputs (the launcher writes them).
    """
    node = Node(_Nowhere(len(setup.names)), setup, opts)  # type: ignore[arg-type]
    srv = ServerProcess(node)
    srv.end(reason)
    return LiveOutcome(node.trace.records, srv.byes, [], reason, setup, {}, setup.run.until,
                       None, opts.transport, opts.speed)
