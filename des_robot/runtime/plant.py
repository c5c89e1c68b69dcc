"""The plant of a run: the sonar ring, its firing schedule, the drive, noisy readings, the sonar.

One :class:`Plant` is what the robot physically is during a run, whoever runs it: the
simulator (:class:`~des_robot.runtime.system.Simulation`) and a fleet's robots put it beside
the arbiter in one process; a live run puts it alone in the robot's process
(:mod:`des_robot.live.roles`). Both read the same noisy readings (with the same random
draws) and fire the ring on the same schedule, because both use this one class.
"""

from __future__ import annotations

from collections.abc import Callable, Generator, Sequence
from typing import Any

import numpy as np
import simpy

from des_robot.core.model import Model
from des_robot.geometry import FiringSchedule, Pose, World
from des_robot.geometry.robot import body_for, ring_for, robot_of
from des_robot.geometry.sonar.noise import FusedNoise, NoiseModel
from des_robot.geometry.sonar.ring import Scan
from des_robot.runtime.context import SensorBus
from des_robot.runtime.driver import Segment, SimulatedDrive
from des_robot.runtime.params import Timing

__all__ = ["Plant", "Sightings"]

Sightings = Callable[[list[tuple[float, Pose, Sequence[int]]], np.ndarray], None]
"""What else the ring sees besides the world (a fleet's other robots): called with the
firings ``(time, pose, group)`` and the readings to lower in place."""


class Plant:
    """The robot's body in a run: ring, schedule, driver, sensor bus and sonar process.

    Parameters
    ----------
    env : simpy.Environment
        The environment the robot lives in.
    model : Model
        The robot model (its robot gives the body, ring and speeds).
    world : World
        Where the robot is.
    start : Pose
        Where it starts (free).
    timing : Timing
        Speeds, ring groups and the speed of sound.
    noise : sequence of NoiseModel
        Sonar noise models, applied in order to each firing with a generator seeded by ``seed``.
    seed : int
        The run's seed.
    on_done, on_contact, on_segment : callable
        The driver's events (:class:`~des_robot.runtime.driver.SimulatedDrive`): a bounded
        motion finished, the body touched something, a new segment of the path began.
    """

    def __init__(self, env: simpy.Environment, model: Model, world: World, start: Pose,
                 timing: Timing, *, noise: Sequence[NoiseModel] = (), seed: int = 0,
                 on_done: Callable[[], None] | None = None,
                 on_contact: Callable[..., None] | None = None,
                 on_segment: Callable[[Segment], None] | None = None) -> None:
        self.env = env
        self.world = world
        self.robot = robot = robot_of(model)
        self.ring = ring = ring_for(model)
        self.schedule = FiringSchedule.for_ring(ring, n_groups=timing.n_groups, v_s=timing.v_s)
        # a scan asks for the poses of its firings up to one cycle back
        self.driver = SimulatedDrive(env, world, start, ring, v_r=timing.v_r, w_r=timing.w_r,
                                       body=body_for(robot),
                                       keep_history=max(2.0, 2.0 * self.schedule.cycle),
                                       on_done=on_done, on_contact=on_contact,
                                       on_segment=on_segment)
        self.noise = tuple(noise)
        self._noise_rng = np.random.default_rng(seed)
        # a scan without geometry, for noise models that need none (``elementwise``)
        n = ring.n
        blank = np.full(n, np.nan)
        self._light_scan = (Scan(blank, blank, np.full(n, -1), np.full((n, 2), np.nan), blank)
                            if self.noise and all(getattr(nm, "elementwise", False)
                                                  for nm in self.noise) else None)
        # the same models in the compiled kernel, with the same draws (None: not possible)
        self._fused = (FusedNoise.of(self.noise, n, self._noise_rng)
                       if self._light_scan is not None else None)
        self.bus = SensorBus(env, ring.n, ring.y_max, self.readings)
        self.sightings: Sightings | None = None
        """What else the ring sees besides the world (a fleet sets it)."""
        self.echo_observers: list[Callable[[Any], None]] = []
        """Called at each firing group's echo time, once its readings are visible (the
        sensor events of :mod:`~des_robot.runtime.sensed`); none: no event is scheduled."""

    def warm(self, start: Pose) -> None:
        """Load (or, on a machine's first run, compile) the sonar kernel before the clock runs.

        A one-time cost of the set-up, not of the run (:mod:`des_robot.geometry.sonar.cone_jit`).
        """
        self.ring.ranges(self.world, start)
        if self.noise:
            self.ring.scan(self.world, start)

    def readings(self, firings: list[tuple[float, Sequence[int]]], values: np.ndarray
                 ) -> None:
        """Write the readings of firings ``(time, group)`` into the bus's ``values``."""
        ring, world = self.ring, self.world
        poses = [(self.driver.pose_at_time(t), g) for t, g in firings]
        if not self.noise:
            ring.read_into(world, poses, values)
        elif self._fused is not None:
            self._fused.read_into(ring, world, poses, values)
        elif self._light_scan is not None:
            # each reading's noise depends on that reading alone: compute only the group's
            # readings (the models still draw for every transducer, so the stream is the same)
            for (_, group), ideal in zip(poses, ring.ranges_batch(world, poses), strict=True):
                idx = list(group)
                readings = self._light_scan.incidence.copy()  # all nan
                readings[idx] = ideal
                for nm in self.noise:
                    readings = nm.apply(readings, self._light_scan, ring, self._noise_rng)
                values[idx] = np.clip(readings[idx], ring.y_min, ring.y_max)
        else:
            for pose, group in poses:  # the models need the whole scan (incidence angles)
                scan = ring.scan(world, pose)
                readings = scan.ranges.copy()
                for nm in self.noise:
                    readings = nm.apply(readings, scan, ring, self._noise_rng)
                values[list(group)] = ring.clip(readings)[list(group)]
        if self.sightings is not None:  # a fleet's other robots, seen at each firing's instant
            self.sightings([(t, p, g) for (t, _), (p, g) in zip(firings, poses, strict=True)],
                           values)

    def sonar(self, on_scan: Callable[[float, np.ndarray], None] | None = None
              ) -> Generator[simpy.Event, Any, None]:
        """Process: fire the ring group after group; after each complete scan, ``on_scan``.

        The ring fires on a fixed schedule, so one event per cycle suffices: each group's
        pose is taken from the robot's recent path at its own firing time, and its readings
        count from its echo time (see :class:`~des_robot.runtime.context.SensorBus`).
        ``on_scan(now, values)`` sees the scan before the waiting clients are woken.
        """
        t_m = self.schedule.t_m
        groups = [tuple(int(i) for i in g) for g in self.schedule.groups]
        cycle = t_m * len(groups)
        bus = self.bus
        echoes = self.echo_observers
        while True:
            t0 = self.env.now
            for k, g in enumerate(groups):
                bus.fire(t0 + k * t_m, g, t0 + (k + 1) * t_m)
                if echoes:  # at the echo's own instant (the same sum as the bus's)
                    self.env.timeout((k + 1) * t_m).callbacks.extend(echoes)
            yield self.env.timeout(cycle)
            values = bus.current()
            if on_scan is not None:
                on_scan(self.env.now, values)
            bus.publish()
