"""Which side an edge is on: the paper's small turns either way after an approach finds an edge.

After an approach by ``dy`` whose second reading is farther than ``y - dy`` ("we encountered an
edge or a door way", paper, Section 4.1) the point lies in one of the two side strips of the
first footprint that the narrower cone no longer covers, each ``dx = dy tan(theta)`` wide.
"To determine on which side the edge is located ... rotating the robot clockwise and
counter-clockwise using small angles, and combining the readings": this module chooses those
angles from the geometry; :func:`~des_robot.studies.requests.fusion.fuse` combines the
readings (``side=``) and the request client carries the turns out through the server.

A turn of ``phi`` about the robot's centre moves the cone's edge, at depth ``y`` from the
apex, by ``s(phi) = r sin(phi) + (y + r (1 - cos phi)) tan(theta + phi) - y tan(theta)``
(:func:`edge_shift`), about ``phi (r + y / cos^2 theta)`` for small turns, i.e. roughly
``y tan(phi)`` plus the apex's own swing ``r phi``. Covering a strip of width ``dx`` needs
``s(phi) >= dx``: ``phi ~ dx / (r + y / cos^2 theta)`` (:func:`side_angle_small`).
:func:`side_turn` solves the exact condition for the ring at hand (its mount points
included): the smallest turn after which the turned cone holds the strip's outer end, the
first cone's edge on the first reading's arc, by an angular margin.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from des_robot.analysis.tolerance import Move, Plan, SonarParams, max_rotation
from des_robot.analysis.tolerance.rotation import rotation_footprints
from des_robot.geometry import Pose, SonarRing
from des_robot.studies.requests.compile import MIN_MOVE
from des_robot.studies.requests.frames import Frame

__all__ = ["MARGIN", "SideTest", "approach_distance", "edge_shift", "side_angle_small",
           "side_test", "side_turn", "strip_end"]

MARGIN = math.radians(1.0)
"""Angle (rad) by which the turned cone must hold the strip's outer end (rounding of the
robot's commands to their units, and the arc's slight curvature, stay inside it)."""
_LIMIT = math.radians(60.0)
_BISECT = 60


def edge_shift(params: SonarParams, y: float, phi: float) -> float:
    """How far (m) a turn of ``phi`` (rad, > 0) moves the cone's edge on that side, at depth ``y``.

    Exact for a transducer mounted radially at ``params.r`` from the turning centre, from
    the tolerance analysis's rotated footprint (``rotation_footprints``).

    Examples
    --------
    >>> p = SonarParams(r=0.38)
    >>> round(edge_shift(p, 1.5, math.radians(4)), 4)   # about phi (r + y / cos^2 theta)
    0.1371
    """
    (_, hi), (_, hi_turned) = rotation_footprints(params, y, -phi)  # -phi: to the right
    return hi_turned - hi


def side_angle_small(params: SonarParams, y: float, dx: float) -> float:
    """Small-angle turn (rad) moving the cone's edge by ``dx`` at depth ``y``.

    ``phi = dx / (r + y / cos^2 theta)``, the first-order solution of ``edge_shift = dx``.

    Examples
    --------
    >>> p = SonarParams(r=0.38)
    >>> round(math.degrees(side_angle_small(p, 1.5, 0.1371)), 2)
    4.06
    """
    return dx / (params.r + y / math.cos(params.theta) ** 2)


def strip_end(frame: Frame, y: float, theta: float, side: int) -> tuple[float, float]:
    """Outer end of a side strip: the cone's edge on the arc (``side`` -1 left, +1 right)."""
    return frame.to_world(side * y * math.sin(theta), y * math.cos(theta))


def _off_axis(frame: Frame, point: tuple[float, float]) -> float:
    lat, dep = frame.local(point)
    return math.atan2(lat, dep)


def side_turn(ring: SonarRing, pose: Pose, transducer: int, point: tuple[float, float],
              side: int, *, margin: float = MARGIN) -> float:
    """Smallest turn (rad, >= 0) towards ``side`` after which ``transducer``'s cone holds ``point``.

    ``side`` is -1 for the left (the robot turns counter-clockwise), +1 for the right; the
    robot turns about its centre ``pose``. The turned cone must hold ``point`` by
    ``margin`` radians inside its edge.

    Raises
    ------
    ValueError
        If no turn up to 60 degrees brings the point inside the cone.
    """
    if side not in (-1, 1):
        raise ValueError(f"side must be -1 (left) or +1 (right), got {side!r}")
    inside = ring.theta - margin

    def beyond(phi: float) -> float:  # > 0 while the point is still outside the turned cone
        turned = Pose(pose.x, pose.y, pose.heading - side * phi)
        return side * _off_axis(Frame.of(ring, turned, transducer), point) - inside

    if beyond(0.0) <= 0.0:
        return 0.0
    if beyond(_LIMIT) > 0.0:
        raise ValueError(f"no turn up to {math.degrees(_LIMIT):g} degrees brings the point "
                         f"({point[0]:.3g}, {point[1]:.3g}) into transducer {transducer}'s cone")
    lo, hi = 0.0, _LIMIT
    for _ in range(_BISECT):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if beyond(mid) > 0.0 else (lo, mid)
    return hi


@dataclass(frozen=True)
class SideTest:
    """The turns telling which strip holds an edge, as headings from where the approach ended.

    ``left`` and ``right`` are the turns (rad, > 0) after which the robot reads, in order:
    usually one each, the smallest turn whose cone holds that strip's outer end. When a
    strip is wider than what one turned cone can cover beside the approach's cone (the
    approach drove more than two thirds of the way, ``dx > 2 z'``), it takes several turns
    in equal steps, each within the analysis's ``max_rotation`` so that successive cones
    overlap. The robot turns left, reads, ..., turns over to the right, reads, ...; it is
    left turned right (the request is answered there; a later request starts from a new
    reading anyway).
    """

    left: tuple[float, ...]
    right: tuple[float, ...]

    def headings(self) -> tuple[float, ...]:
        """Heading offsets (rad, + left) at each reading."""
        return (*self.left, *(-a for a in self.right))

    def turns(self) -> tuple[float, ...]:
        """The signed turns (rad, + left) the robot makes, one before each reading."""
        at = (0.0, *self.headings())
        return tuple(b - a for a, b in itertools.pairwise(at))

    def time(self, params: SonarParams, *, command: float, query: float, read: float) -> float:
        """Worst-case seconds of the test on the robot at hand.

        The turns, each command and position query, each reading and each decision
        (``read``: the longest wait for a reading, one ring cycle plus ``t_m``).
        """
        turns = self.turns()
        turning = sum(abs(t) for t in turns) / params.w_r
        return turning + len(turns) * (command + query + read + params.t_d)


def side_test(ring: SonarRing, params: SonarParams, pose: Pose, transducer: int,
              first: Frame, y: float, *, margin: float = MARGIN) -> SideTest:
    """The turns from ``pose`` (after the approach) whose cones cover each strip of ``first``'s arc.

    ``first`` and ``y`` are the first reading's frame and range: each strip's outer end is
    where that reading's arc meets its cone's edge (:func:`strip_end`); :func:`side_turn`
    gives the turn holding it. ``params`` gives ``max_rotation``, the largest step between
    two cones that still overlap at the strips' depth.
    """
    theta = ring.theta
    ends = [strip_end(first, y, theta, side) for side in (-1, 1)]
    here = Frame.of(ring, pose, transducer)
    depth = min(here.local(end)[1] for end in ends)
    step = 0.9 * max_rotation(params, min(max(depth, params.y_min), params.y_max))

    def ladder(total: float) -> tuple[float, ...]:
        n = max(1, math.ceil(total / step - 1e-9))
        return tuple(total * (i + 1) / n for i in range(n))

    left, right = (side_turn(ring, pose, transducer, end, side, margin=margin)
                   for end, side in zip(ends, (-1, 1), strict=True))
    return SideTest(ladder(left), ladder(right))


def approach_distance(plan: Plan) -> float:
    """The distance (m) the plan's approach drives, 0 if it has none worth driving.

    Examples
    --------
    >>> from des_robot.analysis.tolerance import plan as make_plan
    >>> round(approach_distance(make_plan(SonarParams(), 2.0, tolerance=0.3)), 3)
    1.228
    """
    if not plan.strategy.startswith("approach"):
        return 0.0
    move = next((s for s in plan.steps if isinstance(s, Move)), None)
    return move.amount if move is not None and move.amount >= MIN_MOVE else 0.0
