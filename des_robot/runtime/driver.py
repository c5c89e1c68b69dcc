"""The robot driver interface, and the simulated LABMATE that implements it in a shapely world."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import simpy

from des_robot.geometry import (
    LABMATE,
    Body,
    Motion,
    Pose,
    SonarRing,
    World,
    first_contact,
    footprint,
    pose_at,
)
from des_robot.geometry.contact import Touch, world_touch

__all__ = ["Driver", "Segment", "SimulatedDrive", "keep_segment"]



def keep_segment(history: list[Segment], seg: Segment, keep: float) -> None:
    """Append ``seg`` to a driver's (or a mover's) segment history, keeping ``keep`` seconds.

    A segment that began at the same instant as ``seg`` is replaced; the segments that
    ended more than ``keep`` seconds before ``seg`` began are dropped, but the one that
    covers that instant stays, so a pose at any time since can still be read.

    Parameters
    ----------
    history : list of Segment
        The history, oldest first; changed in place.
    seg : Segment
        The segment that begins now.
    keep : float
        Seconds of history to keep before ``seg`` begins.
    """
    if history and history[-1].t0 == seg.t0:
        history[-1] = seg
    else:
        history.append(seg)
    horizon = seg.t0 - keep
    while len(history) > 1 and history[1].t0 <= horizon:
        del history[0]

class Driver(Protocol):
    """What the low-level controller needs from a robot, simulated or real.

    Distances are metres and angles radians; ``go`` with ``distance=0`` moves until the next
    call, as the LABMATE's ``GO-FRWD 0`` does. A real driver would wrap the LABMATE library.
    """

    def go(self, distance: float, direction: int, speed: float | None = None) -> None:
        """Start moving ``direction`` (+1 forward, -1 backward) for ``distance`` (0: on).

        At ``speed`` (m/s, a declared speed level), or the drive's full speed (``None``).
        """

    def turn(self, angle: float, direction: int, rate: float | None = None) -> None:
        """Start turning in place by ``angle`` (> 0) to the left (+1) or right (-1).

        At ``rate`` (rad/s, a declared level), or the drive's full turn rate (``None``).
        """

    @property
    def moving(self) -> bool:
        """Whether the robot is moving (as far as the driver knows)."""

    def stop(self) -> None:
        """Stop at once (the controller accounts for the stopping time)."""

    def read_sonars(self) -> np.ndarray:
        """The current range of every transducer (m)."""

    def get_position(self) -> Pose:
        """The current pose."""


def _positive(name: str, value: float) -> float:
    """``value`` as a float, if it is a finite number > 0 (a speed); else a ValueError."""
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Segment:
    """One stretch of exact motion: from ``pose`` at ``t0`` with ``motion`` for ``duration``."""

    pose: Pose
    t0: float
    motion: Motion
    duration: float


class SimulatedDrive:
    """A simulated drive of any declared robot: exact kinematics, contact on the swept footprint.

    The robot moves along segments (:class:`Segment`). Each new motion plans its segment: when the
    motion will finish (``on_done``) and, through :func:`first_contact`, when the footprint
    would first touch an obstacle (``on_contact``, with where the body touched: a
    :class:`~des_robot.geometry.contact.Touch`, its side and bearing in the body frame).
    Unbounded motions are re-planned every ``horizon`` seconds, so contact is never missed.

    Parameters
    ----------
    env : simpy.Environment
        The simulation environment.
    world : World
        Obstacles and walls.
    start : Pose
        Initial pose; it must be free.
    ring : SonarRing
        The sonar ring (for :meth:`read_sonars`).
    v_r, w_r : float
        Linear (m/s) and angular (rad/s) speeds.
    body : Body
        The footprint.
    """

    def __init__(self, env: simpy.Environment, world: World, start: Pose, ring: SonarRing, *,
                 v_r: float, w_r: float, body: Body = LABMATE, horizon: float = 30.0,
                 keep_history: float = 2.0, on_done: Callable[[], None] | None = None,
                 on_contact: Callable[..., None] | None = None,
                 on_segment: Callable[[Segment], None] | None = None) -> None:
        if v_r <= 0 or w_r <= 0:
            raise ValueError(f"robot speeds must be > 0, got v_r={v_r}, w_r={w_r}")
        if not world.contains_free(footprint(start, body)):
            raise ValueError(f"start pose ({start.x:g}, {start.y:g}) puts the robot inside an "
                             f"obstacle or outside the world {world.name!r}")
        self.env = env
        self.world = world
        self.ring = ring
        self.body = body
        self.v_r = float(v_r)
        self.w_r = float(w_r)
        self.horizon = float(horizon)
        self.segment = Segment(start, env.now, Motion.translate(0.0), math.inf)
        self.history: list[Segment] = [self.segment]
        """Recent segments, oldest first (for poses at past instants, e.g. sonar firings)."""
        self.keep_history = float(keep_history)
        """Seconds of path kept for :meth:`pose_at_time`."""
        self.on_done: Callable[[], None] = on_done or (lambda: None)
        """Called when a bounded motion has finished."""
        self.on_contact: Callable[..., None] = on_contact or (lambda touch, pose, other=None:
                                                              None)
        """Called with where the body touched (a :class:`Touch`: side and bearing in the
        body frame, :func:`~des_robot.geometry.contact.touch_at`) and the pose when the
        footprint touches the world; with the other robot's name too when it touches
        another robot (:meth:`touch`). The robot has stopped already."""
        self.on_segment: Callable[[Segment], None] = on_segment or (lambda seg: None)
        """Called whenever a new segment starts (for the trace)."""
        self._gen = 0
        self._remaining = math.inf

    # -- the driver interface ----------------------------------------------------------
    def go(self, distance: float, direction: int, speed: float | None = None) -> None:
        """Start translating; ``distance`` 0 means until the next command.

        At ``speed`` (m/s, > 0), or ``v_r`` when ``None``.
        """
        if distance < 0:
            raise ValueError(f"distance must be >= 0, got {distance}")
        v = self.v_r if speed is None else _positive("speed", speed)
        motion = Motion.translate(direction * v)
        if distance == 0 and self._remaining == math.inf and self.segment.motion == motion:
            return  # already moving this way until the next command: nothing changes
        dur = math.inf if distance == 0 else distance / v
        self._start(motion, dur)

    def turn(self, angle: float, direction: int, rate: float | None = None) -> None:
        """Start rotating in place by ``angle`` radians (> 0), left for +1.

        At ``rate`` (rad/s, > 0), or ``w_r`` when ``None``.
        """
        if angle <= 0:
            raise ValueError(f"angle must be > 0, got {angle}")
        w = self.w_r if rate is None else _positive("rate", rate)
        self._start(Motion.rotate(direction * w), angle / w)

    def stop(self) -> None:
        """Stop where the robot is now (nothing changes if it is already at rest)."""
        if not self.moving:
            return
        self._start(Motion.translate(0.0), math.inf)

    def read_sonars(self) -> np.ndarray:
        """The ring's readings at the current pose."""
        return self.ring.ranges(self.world, self.get_position())

    def get_position(self) -> Pose:
        """The exact pose now."""
        seg = self.segment
        return pose_at(seg.pose, seg.motion, self.env.now - seg.t0)

    @property
    def moving(self) -> bool:
        """Whether the robot is moving."""
        m = self.segment.motion
        return m.v != 0.0 or m.w != 0.0

    def pose_at_time(self, t: float) -> Pose:
        """The exact pose at a recent instant ``t`` (within ``keep_history`` seconds of now)."""
        for seg in reversed(self.history):
            if seg.t0 <= t:
                return pose_at(seg.pose, seg.motion, t - seg.t0)
        raise ValueError(f"no pose recorded for t={t} (history starts at "
                         f"{self.history[0].t0})")

    # -- planning ------------------------------------------------------------------------
    def _new_segment(self, seg: Segment) -> None:
        self.segment = seg
        keep_segment(self.history, seg, self.keep_history)
        self.on_segment(seg)

    def _start(self, motion: Motion, duration: float) -> None:
        pose = self.get_position()
        self._gen += 1
        self._remaining = duration
        self._plan(pose, motion)

    def _plan(self, pose: Pose, motion: Motion) -> None:
        gen = self._gen
        still = motion.v == 0.0 and motion.w == 0.0
        step = math.inf if still else min(self._remaining, self.horizon)
        self._new_segment(Segment(pose, self.env.now, motion, step if not still else math.inf))
        if still:
            return
        hit = first_contact(self.world, pose, motion, step, body=self.body)
        if hit is not None:
            self._after(hit, gen, self._contact)
        elif self._remaining <= self.horizon:
            self._after(step, gen, self._done)
        else:
            self._after(step, gen, self._replan)

    def _after(self, delay: float, gen: int, then: Callable[[], None]) -> None:
        ev = self.env.timeout(delay)
        ev.callbacks.append(lambda _e: then() if gen == self._gen else None)

    def _replan(self) -> None:
        seg = self.segment
        pose = pose_at(seg.pose, seg.motion, self.env.now - seg.t0)
        self._remaining -= seg.duration
        self._plan(pose, seg.motion)

    def _done(self) -> None:
        end = self.get_position()
        self._gen += 1
        self._new_segment(Segment(end, self.env.now, Motion.translate(0.0), math.inf))
        self.on_done()

    def touch(self, touch: Touch, other: str) -> None:
        """Stop at once: the body has touched another robot, ``other``, where ``touch`` says."""
        pose = self.get_position()
        self._gen += 1
        self._remaining = math.inf
        self._new_segment(Segment(pose, self.env.now, Motion.translate(0.0), math.inf))
        self.on_contact(touch, pose, other)

    def _contact(self) -> None:
        pose = self.get_position()
        self._gen += 1
        self._remaining = math.inf
        self._new_segment(Segment(pose, self.env.now, Motion.translate(0.0), math.inf))
        self.on_contact(world_touch(self.world, pose, self.body), pose)
