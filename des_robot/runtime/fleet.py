"""Several robots in one world and one SimPy environment, each with the paper's scheme.

A :class:`Fleet` owns the shared environment, the world and a spatial index of the robots'
poses; each robot is a whole :class:`~des_robot.runtime.system.Simulation` (its own model,
sonar ring, clients, server and controller) built on the fleet's environment. The fleet adds
what the robots are to each other:

* **seeing.** Every firing of a robot's ring also sees the other robots' outlines at the
  firing's own instant (their poses are closed-form along their segments), through the same
  cone kernel as the walls (:meth:`~des_robot.geometry.SonarRing.lower_into`);
* **touching.** Every pair of robots that could touch before the next refresh of the index
  is watched: its first contact is predicted from the two current segments
  (:func:`~des_robot.geometry.pair.pair_contact`) and re-predicted whenever either robot
  starts a new segment. At contact both robots stop, and each writes a ``collision`` record
  naming the other and where it was touched (side, bearing, bumper), found by the rule a
  wall contact follows (:func:`~des_robot.geometry.contact.touch_at`); a touch on a bumper
  steps the model's bumper event, elsewhere its touch event if it declares one, as a wall
  does.

The index is a uniform grid of the robots' centres, rebuilt every ``refresh`` simulated
seconds: no point of a robot moves faster than its fastest point speed (its top speed, or its
turn rate times its radius), so a robot farther than the watch distance cannot be reached
before the next rebuild, and nothing is ever compared with every other robot.

The world's **movers** (:mod:`des_robot.geometry.movers`) are in the same index, seen and
touched by the same code: each is a :class:`MoverTrack` whose segments (a translation along
its leg, or standing) are closed-form like a robot's, so the ring sees its outline at the
firing's instant and :func:`~des_robot.geometry.pair.pair_contact` predicts its contact
with each robot near it, re-predicted whenever either starts a new segment. At contact the
robot stops and writes its ``collision`` record naming the mover, as for another robot; the
mover stops for good (``on_contact="stop"``) or keeps to its path (``"continue"``: the pair
is not touched again while the outlines still touch or overlap, :data:`TOUCHING`; it walks
through the standing robot). Each mover writes a ``mover`` record
whenever it starts a segment (docs/trace.md). Movers do not see or touch each other. A single
run in a world with movers is a fleet of one (:func:`with_movers`).
"""

from __future__ import annotations

import gc
import math
from collections.abc import Callable, Generator, Mapping, Sequence
from typing import Any

import numpy as np
import shapely
import simpy

from des_robot.core.robot import Body
from des_robot.errors import DesRobotError, RunStopped, SimulationError
from des_robot.geometry import Motion, Pose, World, footprint, pose_at
from des_robot.geometry.contact import touch_at
from des_robot.geometry.movers import Leg, Mover
from des_robot.geometry.pair import pair_contact
from des_robot.geometry.robot import body_for
from des_robot.runtime.driver import Segment, keep_segment
from des_robot.runtime.system import Simulation
from des_robot.runtime.watchdog import StopSignal, wall_clock
from des_robot.trace import kinds
from des_robot.trace.records import Trace

__all__ = ["TOUCHING", "Fleet", "MoverScript", "MoverTrack", "stopped_unbuilt", "with_movers"]

TOUCHING = 1e-3
"""Metres: a robot and a mover that keeps going (``on_contact="continue"``) nearer than this
after their contact are still in it, and are not touched again until they are apart."""


class MoverTrack:
    """A mover in a run: its segments so far, its pose at any recent instant, its process.

    Entity ``index`` of its fleet's index (after every robot). Its segments are driver
    :class:`~des_robot.runtime.driver.Segment` objects whose pose's heading is the leg's
    direction of travel (so :func:`pair_contact` sees a translation); its outline keeps the
    world axes (:meth:`body_for`).
    """

    def __init__(self, fleet: Fleet, index: int, mover: Mover) -> None:
        self.fleet = fleet
        self.index = index
        self.mover = mover
        self.name = mover.name
        self._legs = mover.legs()
        self._gen = 0
        self._bodies: dict[float, Body] = {}
        self.history: list[Segment] = []
        self.halted: str | None = None
        """Who stopped it (the robot it touched), or ``None``."""
        self.segment = self._segment(next(self._legs))

    @staticmethod
    def _segment(leg: Leg) -> Segment:
        return Segment(Pose(leg.x, leg.y, leg.heading), leg.t0, Motion.translate(leg.speed),
                       leg.duration)

    def body_for(self, seg: Segment) -> Body:
        """The outline in the frame of ``seg``'s pose (turned back by its heading)."""
        h = seg.pose.heading
        body = self._bodies.get(h)
        if body is None:
            c, s = math.cos(-h), math.sin(-h)
            body = self._bodies[h] = Body(tuple((c * x - s * y, s * x + c * y)
                                                for x, y in self.mover.body.polygon))
        return body

    def position(self, t: float) -> tuple[float, float]:
        """Where its reference point is at ``t`` (its segments so far; ``t`` not before 0)."""
        for seg in reversed(self.history):
            if seg.t0 <= t:
                p = pose_at(seg.pose, seg.motion, t - seg.t0)
                return (p.x, p.y)
        return (self.segment.pose.x, self.segment.pose.y)

    def pose_at_time(self, t: float) -> Pose:
        """Its outline's pose at ``t``: the reference point, heading 0 (world axes)."""
        x, y = self.position(t)
        return Pose(x, y, 0.0)

    def footprint_at(self, t: float) -> Any:
        """Its outline at ``t``."""
        return self.mover.outline(*self.position(t))

    def _enter(self, seg: Segment, **extra: Any) -> None:
        self.segment = seg
        keep_segment(self.history, seg, 60.0)
        p, v = seg.pose, seg.motion.v
        self.fleet.trace.emit(self.fleet.env.now, kinds.MOVER, mover=self.name, x=p.x, y=p.y,
                              heading=p.heading if v else 0.0, v=v, **extra)
        self.fleet._mover_moved(self.index)

    def run(self) -> Any:
        """The process: each leg in turn, a ``mover`` record as each begins."""
        gen = self._gen
        self._enter(self.segment)
        while math.isfinite(self.segment.duration):
            yield self.fleet.env.timeout(self.segment.t0 + self.segment.duration
                                         - self.fleet.env.now)
            if gen != self._gen:
                return
            self._enter(self._segment(next(self._legs)))

    def go(self, path: Sequence[tuple[float, float]], speeds: float | Sequence[float]) -> None:
        """Walk from where it is now through ``path`` (waypoints) at ``speeds``, then stand.

        The hook a script moves a mover by, while the run goes (from a process on the
        run's environment, say): its scripted path is replaced from now on, a ``mover``
        record is written and its contacts are predicted again. ``speeds`` is one speed
        for every leg or one per leg. A mover stopped by a contact may be sent on again.

        Raises
        ------
        InvalidWorld
            If the new path is not one a mover may walk (a speed not > 0, a leg that goes
            nowhere; the world's obstacles are not checked).
        """
        now = self.fleet.env.now
        here = self.position(now)
        legs = len(path)
        v = tuple(speeds) if isinstance(speeds, Sequence) else (float(speeds),) * legs
        points = tuple((float(x), float(y)) for x, y in path)
        route = Mover(self.name, self.mover.body, (here, *points), v,
                      on_contact=self.mover.on_contact, kind=self.mover.kind)
        self._gen += 1
        self.halted = None
        self._legs = (Leg(leg.t0 + now, leg.x, leg.y, leg.vx, leg.vy, leg.duration)
                      for leg in route.legs())
        self.segment = self._segment(next(self._legs))
        self.fleet.env.process(self.run())
        fleet = self.fleet
        if route.top_speed > fleet._speed[self.index]:
            # faster than it was declared: the watch and seeing distances (and the
            # sightings' bound) assume each entity's top speed, so widen them at once
            fleet._speed[self.index] = route.top_speed
            fleet._rebuild()

    def halt(self, robot: str) -> None:
        """Stop for good where it is now: it touched ``robot`` (``on_contact="stop"``)."""
        now = self.fleet.env.now
        x, y = self.position(now)
        self._gen += 1
        self.halted = robot
        self._enter(Segment(Pose(x, y, 0.0), now, Motion.translate(0.0), math.inf),
                    other=robot)


_Ref = tuple[int, Any, float, float, float]
"""An entity near a robot, for :meth:`Fleet._candidates`: (index, x, y, slack, speed)."""

MoverScript = Callable[[simpy.Environment, Mapping[str, "MoverTrack"]], Generator[Any, Any, Any]]
"""A scenario's mover script: ``script(env, movers)``, a SimPy process function that moves the
world's movers (``movers[name].go(path, speeds)``) while the run goes."""


def with_movers(sim: Simulation, name: str = "robot",
                scripts: Sequence[MoverScript] = ()) -> Fleet | None:
    """Make a single run in a world with movers a fleet of one robot and its movers.

    ``sim`` (built, not run) is added as robot ``name`` (what the movers' records and the
    robot's collision records call it) and the fleet's index, movers and mover ``scripts``
    are started on its environment; its records go to ``sim``'s trace. A world without
    movers leaves the run as it is and gives ``None``.
    """
    if not sim.world.movers:
        return None
    fleet = Fleet(sim.world, env=sim.env, trace=sim.trace)
    fleet.scripts.extend(scripts)
    fleet.add(name, sim)
    fleet.start()
    return fleet


class Fleet:
    """Robots in one world, one environment: they see and touch each other.

    Parameters
    ----------
    world : World
        The world they share.
    env : simpy.Environment, optional
        The environment (a fresh one if omitted); build each robot's simulation on
        :attr:`env` and :meth:`add` it.
    trace : Trace, optional
        The fleet's trace (its file gets every robot's records, each naming its robot).
    refresh : float
        Simulated seconds between rebuilds of the spatial index.
    """

    def __init__(self, world: World, *, env: simpy.Environment | None = None,
                 trace: Trace | None = None, refresh: float = 2.0) -> None:
        if not refresh > 0:
            raise ValueError(f"refresh must be > 0 simulated seconds, got {refresh!r}")
        self.world = world
        self.env = env or simpy.Environment()
        self.trace = trace or Trace()
        self.refresh = float(refresh)
        self.names: list[str] = []
        self.sims: list[Simulation] = []
        self._bodies: list[Any] = []
        self._radius: list[float] = []
        self._local: list[list[tuple[float, float]]] = []
        self._angles: list[list[float]] = []
        self._speed: list[float] = []
        self._watch: list[set[int]] = []
        self._seen: list[list[int]] = []
        self._seen_ref: list[list[_Ref]] = []
        self._seen_movers: list[list[_Ref]] = []
        self._ref_t = 0.0
        self._gen: dict[tuple[int, int], int] = {}
        self._started = False
        self._outlines: dict[float, dict[int, Pose]] = {}
        self.tracks: list[MoverTrack] = []
        """The world's movers, once the fleet runs (entities ``len(sims)`` on)."""
        self.scripts: list[MoverScript] = []
        """Mover scripts (:data:`MoverScript`) started with the movers by :meth:`start`."""
        self._touching: set[tuple[int, int]] = set()
        self.contacts = 0
        """Robot-robot contacts so far (each pair's touch once)."""
        self.mover_contacts = 0
        """Robot-mover contacts so far."""
        self.pair_checks = 0
        """Pair predictions made (for the benchmark's account of where the time goes)."""

    # -- building ------------------------------------------------------------------------
    def add(self, name: str, sim: Simulation) -> None:
        """Add a robot (its simulation built on :attr:`env`) under a unique ``name``."""
        if sim.env is not self.env:
            raise ValueError(f"robot {name!r}: its simulation is not on the fleet's "
                             f"environment")
        if name in self.names:
            raise ValueError(f"two robots are named {name!r}")
        if self._started:
            raise ValueError("robots are added before the fleet runs")
        i = len(self.sims)
        body = body_for(sim.robot)
        start = sim.driver.get_position()
        fp = footprint(start, body)
        for j, other in enumerate(self.sims):
            if footprint(other.driver.get_position(), self._bodies[j]).intersects(fp):
                raise ValueError(f"robot {name!r} starts on robot {self.names[j]!r} at "
                                 f"({start.x:g}, {start.y:g})")
        self.names.append(name)
        self.sims.append(sim)
        self._bodies.append(body)
        self._radius.append(body.radius)
        self._angles.append(sim.ring.angles.tolist())
        self._local.append([(float(x), float(y)) for x, y in body.polygon])
        v, w = sim.timing.v_r, sim.timing.w_r  # the fastest speed level bounds the watch too
        robot = sim.model.robot
        if robot is not None and robot.drive is not None:
            v, w = max(v, robot.drive.fastest[0]), max(w, robot.drive.fastest[1])
        self._speed.append(max(v, w * body.radius))
        self._watch.append(set())
        self._seen.append([])
        trace_segment = sim.driver.on_segment

        def moved(seg: Segment, i: int = i) -> None:
            trace_segment(seg)
            if self._started:
                self._replan(i)

        sim.driver.on_segment = moved
        sim.sightings = lambda firings, values, i=i: self._sightings(i, firings, values)

    # -- the index -----------------------------------------------------------------------
    def _positions(self) -> np.ndarray:
        now = self.env.now
        return np.array([(p.x, p.y) for p in (s.driver.get_position() for s in self.sims)]
                        + [track.position(now) for track in self.tracks])

    def _reach(self) -> tuple[float, float]:
        """(watch distance for contact, seeing distance for the sonar) between centres."""
        r = max(self._radius)
        s = max(self._speed)
        watch = 2 * r + 2 * s * self.refresh
        cycle = max(sim.schedule.cycle for sim in self.sims)
        ymax = max(sim.ring.y_max + sim.ring.mount_radius for sim in self.sims)
        seen = ymax + r + 2 * s * (self.refresh + 2 * cycle)
        return watch, seen

    @staticmethod
    def _near(xy: np.ndarray, cell: float) -> list[list[int]]:
        """Per robot, the others whose centres are within ``cell`` (uniform grid hash)."""
        keys = np.floor(xy / cell).astype(np.int64)
        grid: dict[tuple[int, int], list[int]] = {}
        for k, (cx, cy) in enumerate(keys.tolist()):
            grid.setdefault((cx, cy), []).append(k)
        out: list[list[int]] = []
        c2 = cell * cell
        xs, ys = xy[:, 0].tolist(), xy[:, 1].tolist()
        for k, (cx, cy) in enumerate(keys.tolist()):
            found = []
            x, y = xs[k], ys[k]
            for gx in (cx - 1, cx, cx + 1):
                for gy in (cy - 1, cy, cy + 1):
                    for j in grid.get((gx, gy), ()):
                        if j != k and (xs[j] - x) ** 2 + (ys[j] - y) ** 2 <= c2:
                            found.append(j)
            found.sort()
            out.append(found)
        return out

    def _rebuild(self) -> None:
        xy = self._positions()
        watch, seen = self._reach()
        n = len(self.sims)
        near = self._near(xy, watch)[:n]  # movers are watched from their robots
        for i, now in enumerate(near):
            keep = set(now)
            for j in self._watch[i] - keep:  # out of reach until the next rebuild
                key = (min(i, j), max(i, j))
                self._gen[key] = self._gen.get(key, 0) + 1
            for j in sorted(keep - self._watch[i]):
                if j > i:  # the pair's other robot finds it too (the distance is symmetric)
                    self._plan(i, j)
            self._watch[i] = keep
        self._seen = self._near(xy, seen)[:n]
        # where the robots were at this rebuild: a robot's centre is within its top speed
        # times the time since (or before) of these, which rules out most sightings unseen
        # (a millimetre to spare over any rounding of the exact poses)
        self._ref_t = self.env.now
        pos = xy.tolist()
        radius, speed = self._radius, self._speed
        self._seen_ref = [[(j, pos[j][0], pos[j][1], radius[j] + 1e-3, speed[j])
                           for j in s if j < n] for s in self._seen]
        self._seen_movers = [[(j, None, 0.0, 0.0, 0.0) for j in s if j >= n]
                             for s in self._seen]

    def _index(self) -> Any:
        while True:
            self._rebuild()
            yield self.env.timeout(self.refresh)

    # -- touching ------------------------------------------------------------------------
    def _replan(self, i: int) -> None:
        for j in sorted(self._watch[i]):
            self._plan(min(i, j), max(i, j))

    def _mover_moved(self, j: int) -> None:
        """Mover ``j`` started a segment: re-predict its contacts with the robots near it."""
        for i, watched in enumerate(self._watch):
            if j in watched:
                self._plan(i, j)

    def _plan(self, i: int, j: int) -> None:
        key = (i, j)
        gen = self._gen[key] = self._gen.get(key, 0) + 1
        n = len(self.sims)
        a = self.sims[i].driver.segment
        if j < n:
            b, body_j = self.sims[j].driver.segment, self._bodies[j]
        else:
            track = self.tracks[j - n]
            b = track.segment
            body_j = track.body_for(b)
            if key in self._touching:  # a mover that keeps going: not while they touch
                fi = footprint(self.sims[i].driver.get_position(), self._bodies[i])
                if shapely.distance(fi, track.footprint_at(self.env.now)) <= TOUCHING:
                    return
                self._touching.discard(key)
        still_a = a.motion.v == 0.0 and a.motion.w == 0.0
        still_b = b.motion.v == 0.0 and b.motion.w == 0.0
        if still_a and still_b:
            return
        now = self.env.now
        left = min(a.t0 + a.duration - now, b.t0 + b.duration - now)
        if not left > 0:
            return  # a segment ends now: its successor plans again
        self.pair_checks += 1
        pa = pose_at(a.pose, a.motion, now - a.t0)
        pb = pose_at(b.pose, b.motion, now - b.t0)
        hit = pair_contact(pa, a.motion, self._bodies[i], pb, b.motion, body_j, left)
        if hit is None:
            return
        ev = self.env.timeout(hit)
        ev.callbacks.append(lambda _e: self._touch(i, j) if self._gen.get(key) == gen
                            else None)

    def _touch(self, i: int, j: int) -> None:
        if j >= len(self.sims):
            self._touch_mover(i, self.tracks[j - len(self.sims)])
            return
        di, dj = self.sims[i].driver, self.sims[j].driver
        pi, pj = di.get_position(), dj.get_position()
        fi, fj = footprint(pi, self._bodies[i]), footprint(pj, self._bodies[j])
        touch_i = touch_at(pi, self._bodies[i], fj)
        touch_j = touch_at(pj, self._bodies[j], fi)
        self.contacts += 1
        di.touch(touch_i, self.names[j])
        dj.touch(touch_j, self.names[i])

    def _touch_mover(self, i: int, track: MoverTrack) -> None:
        """Robot ``i`` and a mover touch: the robot stops as for a robot; the mover's rule."""
        di = self.sims[i].driver
        pi = di.get_position()
        touch = touch_at(pi, self._bodies[i], track.footprint_at(self.env.now))
        self.mover_contacts += 1
        if track.mover.on_contact == "stop":
            track.halt(self.names[i])
        else:
            self._touching.add((i, track.index))
        di.touch(touch, track.name)

    def _pose_of(self, j: int, t: float) -> Pose:
        n = len(self.sims)
        return self.sims[j].driver.pose_at_time(t) if j < n else \
            self.tracks[j - n].pose_at_time(t)

    # -- seeing --------------------------------------------------------------------------
    def _sightings(self, i: int, firings: list[tuple[float, Pose, Sequence[int]]],
                   values: np.ndarray) -> None:
        seen = self._seen[i]
        if not seen:
            return
        ring = self.sims[i].ring
        reach = ring.mount_radius
        radius = self._radius
        outlines = self._outlines
        cands = self._candidates(i, firings, values, reach)
        if not cands:
            return
        t_ref = self._ref_t
        for t, pose, group in firings:
            memo = outlines.get(t)
            if memo is None:  # rings that fire at the same instants share the outlines
                if len(outlines) > 64:
                    for old in sorted(outlines)[:32]:
                        del outlines[old]
                memo = outlines[t] = {}
            readings = values[list(group)].tolist()
            far = max(readings) + reach
            axes = None
            rows: list[tuple[float, float, float, float]] = []
            for j, rx, ry, slack, speed in cands:
                if rx is not None:  # the bound of _candidates, for this firing alone
                    lim = far + slack + speed * abs(t - t_ref)
                    if (pose.x - rx) ** 2 + (pose.y - ry) ** 2 >= lim * lim:
                        continue
                pj = memo.get(j)
                if pj is None:
                    pj = memo[j] = self._pose_of(j, t)
                dx, dy = pj.x - pose.x, pj.y - pose.y
                d = math.hypot(dx, dy)
                rj = radius[j]
                # nearer than the farthest reading of the group, or it cannot change one
                if d - rj >= far:
                    continue
                if d > rj + reach:
                    # a cone sees only within theta of its axis, seen from the robot's
                    # centre (the wedge at the apex lies inside the one at the centre), and
                    # j's disc spans asin(r / d) round its bearing
                    cos_a = math.cos(min(math.pi, ring.theta + math.asin(rj / d)))
                    if axes is None:
                        h = pose.heading
                        angles = self._angles[i]
                        axes = [(math.cos(h + angles[k]), math.sin(h + angles[k]))
                                for k in group]
                    ux, uy = dx / d, dy / d
                    near = d - rj - reach
                    if not any(y > near and ax * ux + ay * uy >= cos_a
                               for (ax, ay), y in zip(axes, readings, strict=True)):
                        continue
                rows += self._outline(j, pj)
            if rows:
                ring.lower_into(np.array(rows), pose, group, values)

    def _candidates(self, i: int, firings: list[tuple[float, Pose, Sequence[int]]],
                    values: np.ndarray, reach: float) -> list[_Ref]:
        """The entities robot ``i``'s ``firings`` might see: a superset, in index order.

        Each as ``(j, x, y, slack, speed)``: where robot ``j`` was at the last rebuild, its
        radius plus a millimetre, its top speed (a mover's ``x`` is ``None``: no bound).

        Robot ``j`` was at ``ref_j`` at the last rebuild and its centre moves no faster than
        its top speed, so at each firing it is at least ``dist(box, ref_j) - speed_j dt``
        from the firing's centre (``box`` holds the firings' centres, ``dt`` the longest
        time between a firing and the rebuild); if that, less its radius, is not nearer
        than the longest reading plus the mount radius, no point of it is nearer any apex
        than its reading, and the exact test of :meth:`_sightings` drops it too. Movers
        (a script may change their speed) always go to the exact test.
        """
        refs = self._seen_ref[i]
        movers = self._seen_movers[i]
        if not refs:
            return movers
        t_ref = self._ref_t
        dt = max(abs(t - t_ref) for t, _, _ in firings)
        xs = [p.x for _, p, _ in firings]
        ys = [p.y for _, p, _ in firings]
        x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
        far = float(values.max()) + reach  # not shorter than any fired group's longest
        if not far < math.inf:  # a reading not a number: no bound, the exact test for all
            refs = refs + movers
            return sorted(refs, key=lambda r: r[0]) if movers else refs
        keep: list[_Ref] = []
        for j, rx, ry, slack, speed in refs:
            ddx = x0 - rx if rx < x0 else (rx - x1 if rx > x1 else 0.0)
            ddy = y0 - ry if ry < y0 else (ry - y1 if ry > y1 else 0.0)
            lim = far + slack + speed * dt
            if ddx * ddx + ddy * ddy < lim * lim:
                keep.append((j, rx, ry, slack, speed))
        if movers:
            return sorted(keep + movers, key=lambda r: r[0])
        return keep

    def _outline(self, j: int, p: Pose) -> list[tuple[float, float, float, float]]:
        """Entity ``j``'s outline (a robot's, a mover's) at pose ``p``: edges (x1, y1, x2, y2)."""
        c, s = math.cos(p.heading), math.sin(p.heading)
        pts = [(p.x + c * x - s * y, p.y + s * x + c * y) for x, y in self._local[j]]
        return [(*pts[k], *pts[(k + 1) % len(pts)]) for k in range(len(pts))]

    # -- running -------------------------------------------------------------------------
    def start(self) -> None:
        """Start the index and the world's movers (:meth:`run` does; once only).

        Raises
        ------
        ValueError
            If no robot was added, or a mover starts on a robot (naming both).
        """
        if self._started:
            return
        if not self.sims:
            raise ValueError("a fleet needs at least one robot")
        n = len(self.sims)
        for k, mover in enumerate(self.world.movers):
            shape = mover.outline(*mover.path[0])
            for j, sim in enumerate(self.sims):
                if footprint(sim.driver.get_position(), self._bodies[j]).intersects(shape):
                    raise ValueError(f"mover {mover.name!r} starts on robot "
                                     f"{self.names[j]!r}")
            self.tracks.append(MoverTrack(self, n + k, mover))
            self._radius.append(mover.body.radius)
            self._local.append([(float(x), float(y)) for x, y in mover.body.polygon])
            self._speed.append(mover.top_speed)
        self._started = True
        if self.tracks:  # the movers are seen from the first firing on
            self._rebuild()
        movers = {t.name: t for t in self.tracks}
        for script in self.scripts:
            self.env.process(script(self.env, movers))
        self.env.process(self._index())
        for track in self.tracks:
            self.env.process(track.run())

    def mover(self, name: str) -> MoverTrack:
        """The running mover called ``name`` (ValueError naming the known ones)."""
        for track in self.tracks:
            if track.name == name:
                return track
        raise ValueError(f"no mover {name!r}; known: {[t.name for t in self.tracks]}")

    def stopped(self, exc: BaseException) -> RunStopped:
        """Write the ``end`` records of a fleet stopped from outside; the error to raise.

        Each robot built so far writes its own (as a one-robot run does); a fleet stopped
        before its first robot was built writes one ``end`` record naming no robot. Used
        when the run is stopped and when the build is (a signal while robots are added).
        """
        errors = [sim._stopped(exc) for sim in self.sims]
        return errors[0] if errors else stopped_unbuilt(self.trace, self.env.now, exc)

    def run(self, until: float, *, progress: Callable[[float], None] | None = None,
            chunk: float = 1.0, wall_limit: float | None = None,
            stall: float | None = None) -> None:
        """Run every robot to simulated time ``until``, calling ``progress(t)`` per chunk.

        The chunk is one simulated second (a fleet of 1,000 robots takes seconds of wall
        time for it): the progress bar moves and the trace file is flushed that often.

        A robot that reaches its goal stops where it is; the others go on. Errors are those
        of :meth:`Simulation.run <des_robot.runtime.system.Simulation.run>`.
        """
        if not self.sims:
            raise ValueError("a fleet needs at least one robot")
        if not until > 0 or not math.isfinite(until):
            raise ValueError(f"until must be a positive number of seconds, got {until!r}")
        self.start()
        # the simulations built so far live as long as the run: the collector need not
        # walk them again and again while the records pile up (undone at the end)
        gc.freeze()
        try:
            with wall_clock(self.env, limit=wall_limit, stall=stall,
                            locate=self.sims[0]._locate):
                t = self.env.now
                while t < until:
                    t = min(until, t + chunk)
                    try:
                        self.env.run(until=t)
                    except DesRobotError as exc:
                        cause = exc.__cause__
                        raise (cause if isinstance(cause, type(exc)) else exc) from None
                    self.trace.flush()
                    if progress is not None:
                        progress(self.env.now)
            for sim in self.sims:
                p = sim.driver.get_position()
                sim.trace.emit(self.env.now, kinds.END, state=sim.controller.state, x=p.x,
                               y=p.y, heading=p.heading)
        except (StopSignal, KeyboardInterrupt) as exc:
            raise self.stopped(exc) from None
        except SimulationError:
            raise
        finally:
            gc.unfreeze()
            for sim in self.sims:
                sim.trace.close()
            self.trace.close()


def stopped_unbuilt(trace: Trace, t: float, exc: BaseException) -> RunStopped:
    """Write the ``end`` record of a fleet stopped before any robot was built; the error.

    The record names no robot: the signal came while the scenario was being resolved or
    its first robot built.
    """
    signal = exc if isinstance(exc, StopSignal) else None
    reason = signal.reason if signal is not None else "SIGINT"
    trace.emit(t, kinds.END, reason=reason)
    return RunStopped(signal.message if signal is not None else "interrupted (SIGINT)",
                      reason=reason, t=t)
