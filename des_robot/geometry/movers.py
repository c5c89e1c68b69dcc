"""Moving obstacles: outlines that follow a scripted path, closed-form in time.

A :class:`Mover` (a person, a cart) is a convex outline carried along a polyline of
waypoints at a speed per leg, without turning: its outline keeps the orientation it is
declared in (world axes), so between waypoints its footprint translates and its pose at any
instant is closed-form (:meth:`Mover.position_at`). It stands at its first waypoint until
``start``, walks the legs (again and again with ``loop``), and stands from ``stop`` on, or
from its last waypoint. A mover that waits and then leaves (the "external help" of the
paper's deadlock) is a two-waypoint path with ``start`` at the moment it leaves.

Movers are declared in world files (``movers``, :mod:`des_robot.geometry.world_io`); the
run's fleet (:class:`des_robot.runtime.fleet.Fleet`, also the single run with movers) lets
the sonar see them at each firing's instant and predicts their contacts with the robots
exactly as between two robots. Movers do not see or touch one another.

Examples
--------
>>> m = Mover("cart", Body.rectangle(0.6, 0.4), ((0.0, 0.0), (2.0, 0.0), (2.0, 1.0)),
...           (0.5, 0.25), start=1.0)
>>> m.position_at(0.5), m.position_at(3.0), m.position_at(7.0), m.position_at(99.0)
((0.0, 0.0), (1.0, 0.0), (2.0, 0.5), (2.0, 1.0))
>>> [(leg.t0, leg.duration) for leg in m.legs()]
[(0.0, 1.0), (1.0, 4.0), (5.0, 4.0), (9.0, inf)]
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import shapely
from shapely import Polygon

from des_robot.core.robot import Body
from des_robot.errors import InvalidWorld, one_of

__all__ = ["CONTACT_RULES", "Leg", "Mover"]

CONTACT_RULES = ("stop", "continue")
"""What a mover does when it touches a robot: stop where it is, or keep to its path."""

LOOP_LEGS = 100_000
"""The most legs :meth:`Mover.legs` gives a looping mover (a guard, not a limit one meets)."""


@dataclass(frozen=True)
class Leg:
    """One stretch of a mover's path: from ``(x, y)`` at ``t0`` at velocity ``(vx, vy)``."""

    t0: float
    x: float
    y: float
    vx: float
    vy: float
    duration: float
    """Seconds (``inf`` for the standing leg that ends the path)."""

    @property
    def speed(self) -> float:
        """Metres per second (0 standing)."""
        return math.hypot(self.vx, self.vy)

    @property
    def heading(self) -> float:
        """The direction of travel (radians; 0 standing)."""
        return math.atan2(self.vy, self.vx) if self.speed else 0.0

    def at(self, t: float) -> tuple[float, float]:
        """The reference point at time ``t`` (within the leg)."""
        dt = t - self.t0
        return (self.x + self.vx * dt, self.y + self.vy * dt)


@dataclass(frozen=True)
class Mover:
    """A moving obstacle: an outline, its path, its speeds and when it walks.

    Parameters
    ----------
    name : str
        Unique among the world's movers and obstacles; collision records name it.
    body : Body
        Its outline around its reference point (world axes: it never turns).
    path : sequence of (x, y)
        Waypoints of the reference point (m), at least two; the first is where it starts.
    speeds : sequence of float
        Metres per second on each leg (one per leg; with ``loop``, one more for the leg
        back to the first waypoint).
    start : float
        Seconds it stands at its first waypoint before it walks.
    stop : float, optional
        When it stops for good where it is (default: at the end of its path).
    loop : bool
        Walk back to the first waypoint and round again, until ``stop``.
    on_contact : str
        ``"stop"`` (it stops where it touched a robot, for good) or ``"continue"``.
    kind : str
        A free label (``"person"``, ``"cart"``) for plots.
    """

    name: str
    body: Body
    path: tuple[tuple[float, float], ...]
    speeds: tuple[float, ...]
    start: float = 0.0
    stop: float | None = None
    loop: bool = False
    on_contact: str = "stop"
    kind: str = ""
    _legs: tuple[tuple[float, float, float, float, float], ...] = field(
        default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        problems = self.problems()
        if problems:
            raise InvalidWorld(problems, subject=f"mover {self.name!r}")
        pts = list(self.path) + ([self.path[0]] if self.loop else [])
        legs = []
        for (ax, ay), (bx, by), v in zip(pts[:-1], pts[1:], self.speeds, strict=True):
            d = math.hypot(bx - ax, by - ay)
            legs.append((ax, ay, (bx - ax) / d * v, (by - ay) / d * v, d / v))
        object.__setattr__(self, "_legs", tuple(legs))

    def problems(self) -> list[str]:
        """Every problem of the declaration itself (not against a world), as messages."""
        out: list[str] = []
        who = f"mover {self.name!r}"
        if len(self.path) < 2:
            out.append(f"{who}: path has {len(self.path)} waypoints; it needs at least 2")
        legs = len(self.path) - 1 + (1 if self.loop else 0)
        if len(self.path) >= 2 and len(self.speeds) != legs:
            out.append(f"{who}: {len(self.speeds)} speeds for {legs} legs (one per leg"
                       + (", the loop's leg back included)" if self.loop else ")"))
        for k, v in enumerate(self.speeds):
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                out.append(f"{who}: speed of leg {k} must be > 0 m/s, got {v!r}")
        pts = list(self.path) + ([self.path[0]] if self.loop and self.path else [])
        for k, (a, b) in enumerate(itertools.pairwise(pts)):
            if a == b:
                out.append(f"{who}: leg {k} goes nowhere (waypoints {k} and "
                           f"{(k + 1) % len(self.path)} are both ({a[0]:g}, {a[1]:g}))")
        if not (math.isfinite(self.start) and self.start >= 0):
            out.append(f"{who}: start must be >= 0 seconds, got {self.start!r}")
        if self.stop is not None and not (math.isfinite(self.stop)
                                          and self.stop > self.start):
            out.append(f"{who}: stop must be after start ({self.start:g} s), "
                       f"got {self.stop!r}")
        if self.on_contact not in CONTACT_RULES:
            out.append(one_of(f"{who}: on_contact", self.on_contact, list(CONTACT_RULES)))
        return out

    # -- time --------------------------------------------------------------------------
    @property
    def top_speed(self) -> float:
        """Its fastest speed (m/s)."""
        return max(self.speeds)

    def legs(self) -> Iterator[Leg]:
        """The legs in time order: standing until ``start``, walking, standing for good.

        The last leg stands (``duration`` infinite). A looping mover without ``stop``
        gives at most :data:`LOOP_LEGS` legs, then stands.
        """
        t = 0.0
        x, y = self.path[0]
        if self.start > 0:
            yield Leg(0.0, x, y, 0.0, 0.0, self.start)
            t = self.start
        end = math.inf if self.stop is None else self.stop
        count = 0
        while True:
            for ax, ay, vx, vy, dur in self._legs:
                if t >= end or count >= LOOP_LEGS:
                    yield Leg(t, x, y, 0.0, 0.0, math.inf)
                    return
                d = min(dur, end - t)
                yield Leg(t, ax, ay, vx, vy, d)
                count += 1
                t += d
                x, y = ax + vx * d, ay + vy * d
            if not self.loop:
                yield Leg(t, x, y, 0.0, 0.0, math.inf)
                return

    def position_at(self, t: float) -> tuple[float, float]:
        """Where its reference point is at time ``t`` >= 0 (its scripted path, closed-form)."""
        for leg in self.legs():
            if t < leg.t0 + leg.duration:
                return leg.at(max(t, leg.t0))
        raise AssertionError("the last leg never ends")  # pragma: no cover

    def footprint_at(self, t: float) -> Polygon:
        """Its outline at time ``t`` (scripted path)."""
        x, y = self.position_at(t)
        return self.outline(x, y)

    def outline(self, x: float, y: float) -> Polygon:
        """Its outline with the reference point at ``(x, y)``."""
        return Polygon([(x + px, y + py) for px, py in self.body.polygon])

    def swept_legs(self) -> list[tuple[int, Polygon]]:
        """Each walking leg of the declared path with the region its outline sweeps.

        The outline is convex and only translates, so a leg sweeps the convex hull of the
        outline at its two ends.
        """
        pts = list(self.path) + ([self.path[0]] if self.loop else [])
        out = []
        for k, (a, b) in enumerate(itertools.pairwise(pts)):
            hull = shapely.convex_hull(shapely.union(self.outline(*a), self.outline(*b)))
            out.append((k, hull))
        return out

    def check_in(self, boundary: Polygon, free: shapely.Geometry,
                 poses: Sequence[tuple[str, float, float]]) -> list[str]:
        """Problems of this mover in a world: leaving free space, starting on a pose."""
        out = []
        who = f"mover {self.name!r}"
        for k, region in self.swept_legs():
            if not boundary.covers(region):
                out.append(f"{who}: leg {k} leaves the boundary")
            elif shapely.difference(region, free).area > 1e-9:
                out.append(f"{who}: leg {k} runs through an obstacle")
        start = self.outline(*self.path[0])
        for name, x, y in poses:
            if start.intersects(shapely.Point(x, y)):
                out.append(f"{who}: starts on pose {name!r} at ({x:g}, {y:g})")
        return out
