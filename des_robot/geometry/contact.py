"""Swept regions, first-contact times, where a body touches, and random free poses.

:func:`swept` gives a polygon covering every footprint position during a motion, and
:func:`first_contact` uses it to find the first time the footprint touches an obstacle or a wall:
a free swept region proves "no contact" at once; otherwise the interval is bisected, so that a
thin wall can never be jumped over between two events. :func:`touch_at` says where, in the
body's own frame, a body touches something (a wall, an obstacle, another robot), and
:func:`world_touch` does so against the world: the one rule for every contact of a run.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely import Polygon

from des_robot.core.robot import BUMPER_SIDES, Body
from des_robot.geometry.kinematics import (
    LABMATE,
    Motion,
    Pose,
    _corners,
    _finite,
    _local,
    footprint,
    footprints,
    pose_at,
)

if TYPE_CHECKING:
    from des_robot.geometry.world import World

__all__ = ["SIDES", "Touch", "first_contact", "first_hit", "random_free_poses",
           "swept", "touch_at", "world_touch"]

_ARC_STEP = math.radians(5.0)


def _check_duration(duration: float) -> None:
    _finite("motion", duration=duration)
    if duration < 0:
        raise ValueError(f"duration must be >= 0, got {duration!r}")


def swept(
    pose: Pose,
    motion: Motion,
    duration: float,
    *,
    body: Body = LABMATE,
    arc_step: float = _ARC_STEP,
) -> Polygon:
    """Return a polygon covering every footprint position during ``motion`` for ``duration`` s.

    A translation sweeps exactly the convex hull of the start and end footprints (the body is
    convex). A rotation in place by ``a = w * duration`` sweeps exactly the union of the two end
    footprints and, for each corner, the circular sector (centre at the pose, radius
    :attr:`Body.radius`) that the corner traverses: a direction no corner passes stays inside one
    edge, whose distance from the centre is largest at an end position. The arcs are drawn as
    tangent polygons with steps of at most ``arc_step`` radians, so the result is conservative:
    it contains the exact region and exceeds it by at most ``radius * (sec(arc_step / 2) - 1)``
    (0.51 mm for the LABMATE with the default 5 degree step). ``|a| >= 2 pi`` gives the full disc.

    Raises
    ------
    ValueError
        If ``duration`` is negative or ``arc_step`` is not in (0, 45] degrees.

    Examples
    --------
    >>> round(swept(Pose(0.0, 0.0), Motion.translate(1.0), 2.0).area, 4)
    2.1046
    >>> swept(Pose(0.0, 0.0), Motion.rotate(1.0), 0.5).contains(footprint(Pose(0.0, 0.0, 0.2)))
    True
    """
    _check_duration(duration)
    if not 0 < arc_step <= math.pi / 4:
        raise ValueError(f"arc_step must be in (0, 45] degrees, got {math.degrees(arc_step):g}")
    if motion.kind == "stop" or duration == 0:
        return footprint(pose, body)
    end = pose_at(pose, motion, duration)
    if motion.kind == "translate":
        points = np.vstack((_corners(pose, body), _corners(end, body)))
        return shapely.convex_hull(shapely.multipoints(points))
    angle = motion.w * duration
    r = body.radius
    if abs(angle) >= 2 * math.pi:
        return _disc(pose.x, pose.y, r, arc_step)
    local = _local(body)
    starts = pose.heading + np.arctan2(local[:, 1], local[:, 0])
    sectors = [_sector(pose.x, pose.y, r, a0, angle, arc_step) for a0 in starts]
    return shapely.union_all([footprint(pose, body), footprint(end, body), *sectors])


def _sector(x: float, y: float, r: float, a0: float, span: float, step: float) -> Polygon:
    k = max(1, math.ceil(abs(span) / step))
    delta = span / k
    mids = a0 + delta * (np.arange(k) + 0.5)
    rr = r / math.cos(delta / 2)
    ring = [(x, y), (x + r * math.cos(a0), y + r * math.sin(a0))]
    ring += list(zip(x + rr * np.cos(mids), y + rr * np.sin(mids), strict=True))
    ring.append((x + r * math.cos(a0 + span), y + r * math.sin(a0 + span)))
    return Polygon(ring)


def _disc(x: float, y: float, r: float, step: float) -> Polygon:
    k = max(8, math.ceil(2 * math.pi / step))
    a = 2 * math.pi * np.arange(k) / k
    rr = r / math.cos(math.pi / k)
    return Polygon(np.column_stack((x + rr * np.cos(a), y + rr * np.sin(a))))


def first_contact(
    world: World,
    pose: Pose,
    motion: Motion,
    duration: float,
    *,
    body: Body = LABMATE,
    tol: float = 1e-6,
) -> float | None:
    """Return the time of the first contact with an obstacle or wall, or ``None`` if there is none.

    Touching counts as contact. The answer ``t`` brackets the true contact time ``t*`` as
    ``t <= t* <= t + tol``; the footprint at ``t`` touches nothing (unless ``t`` is 0 because
    the motion starts in contact). Sub-intervals whose swept region is free are discarded whole,
    the others are halved, earliest first, down to ``tol``; a wall of any thickness is found.

    Parameters
    ----------
    world : World
        The static world.
    pose : Pose
        Pose at the start of the motion (time 0).
    motion : Motion
        The motion primitive.
    duration : float
        Length of the interval to search (s), >= 0.
    body : Body, optional
        Robot body (default the LABMATE).
    tol : float, optional
        Time resolution (s), > 0.

    Returns
    -------
    float or None
        Time of the first contact (s), or ``None`` if the whole motion is free.

    Raises
    ------
    ValueError
        If ``duration`` is negative or ``tol`` is not positive.

    Examples
    --------
    >>> from des_robot.geometry.world import Obstacle, World
    >>> wall = Obstacle("wall", shapely.box(4.0, -2.0, 4.01, 2.0))
    >>> w = World("demo", shapely.box(-5.0, -5.0, 10.0, 5.0), [wall])
    >>> t = first_contact(w, Pose(0.0, 0.0), Motion.translate(10.0), 10.0)
    >>> abs(t - (4.0 - 0.381) / 10.0) < 1e-6
    True
    """
    _check_duration(duration)
    _finite("first_contact", tol=tol)
    if tol <= 0:
        raise ValueError(f"tol must be > 0, got {tol!r}")
    from des_robot.geometry.sweep import point_clearance, translation_contact

    if len(world.segments) > _LOCAL_ABOVE and motion.kind != "stop":
        return _first_contact_local(world, pose, motion, duration, body, tol)
    # the disc round the centre through the corners: if no wall comes within it and its
    # centre is in free space, the footprint (inside it) is free, and so is every rotation
    # in place; only otherwise is the footprint itself tested
    disc_free = point_clearance(world, pose.x, pose.y) > body.radius and \
        bool(world.contains_free(shapely.Point(pose.x, pose.y)))
    if not disc_free and world.collides(footprint(pose, body)):
        return 0.0
    if motion.kind == "translate":  # exact and vectorised; bisection is for rotations
        hit = translation_contact(world, pose, motion.v, duration, body=body)
        return None if hit is None else max(0.0, hit - tol / 2)
    if motion.kind == "rotate" and disc_free:
        return None  # every point the body can sweep turning in place is free
    return first_hit(lambda a, b: world.collides(
        swept(pose_at(pose, motion, a), motion, b - a, body=body)), duration, tol)


_LOCAL_ABOVE = 512
"""Worlds of more segments (a fleet's tiled labs, say) are searched only near the motion."""


def _first_contact_local(world: World, pose: Pose, motion: Motion, duration: float,
                         body: Body, tol: float) -> float | None:
    """:func:`first_contact` in a large world: only the segments near the motion count.

    Every footprint position of the motion lies in the box round the start and end
    centres grown by the body's radius (a rotation stays in the disc round its centre), so
    a segment whose bounding box misses that box cannot be touched, and every world vertex
    inside it is an end of a segment that meets it.
    """
    from des_robot.geometry.sweep import segments_translation_contact

    r = body.radius
    end = pose_at(pose, motion, duration)
    box = (min(pose.x, end.x) - r, min(pose.y, end.y) - r,
           max(pose.x, end.x) + r, max(pose.y, end.y) + r)
    idx = world.segments_near(box)
    if len(idx) == 0:
        return None  # nothing near (the start is free: the caller checked it when it began)
    segs = np.ascontiguousarray(world.segments[idx])
    if world.collides(footprint(pose, body)):
        return 0.0
    if motion.kind == "translate":
        hit = segments_translation_contact(segs, pose, motion.v, duration, body=body)
        return None if hit is None else max(0.0, hit - tol / 2)
    return first_hit(lambda a, b: world.collides(
        swept(pose_at(pose, motion, a), motion, b - a, body=body)), duration, tol)


def random_free_poses(
    world: World,
    count: int,
    rng: np.random.Generator,
    *,
    body: Body = LABMATE,
    max_tries: int = 100_000,
) -> list[Pose]:
    """Draw ``count`` poses uniformly over the world's bounds whose footprints are free.

    Raises
    ------
    ValueError
        If ``count`` free poses are not found within ``max_tries`` draws.

    Examples
    --------
    >>> from des_robot.geometry.world import World
    >>> w = World("room", shapely.box(0.0, 0.0, 4.0, 3.0))
    >>> poses = random_free_poses(w, 5, np.random.default_rng(1))
    >>> len(poses), all(not w.collides(footprint(p)) for p in poses)
    (5, True)
    """
    xmin, ymin, xmax, ymax = world.bounds
    found: list[Pose] = []
    tries = 0
    while len(found) < count:
        if tries >= max_tries:
            raise ValueError(
                f"found only {len(found)} of {count} free poses in world {world.name!r} "
                f"after {max_tries} tries"
            )
        k = min(max(64, 2 * count), max_tries - tries)
        tries += k
        xy = rng.uniform((xmin, ymin), (xmax, ymax), size=(k, 2))
        h = rng.uniform(-math.pi, math.pi, size=k)
        ok = world.contains_free(footprints(xy, h, body))
        found += [Pose(float(x), float(y), float(a)) for (x, y), a in zip(xy[ok], h[ok],
                                                                          strict=True)]
    return found[:count]


def first_hit(hits: Callable[[float, float], bool], duration: float, tol: float
              ) -> float | None:
    """The start of the earliest interval of length ``tol`` in ``[0, duration]`` that ``hits``.

    ``hits(a, b)`` says whether anything is touched between times ``a`` and ``b`` (a swept
    region against the walls or another body); intervals are halved, the earlier half
    searched first, so the answer is at most ``tol`` before the first contact, never after.
    """
    stack = [(0.0, duration)]
    while stack:
        a, b = stack.pop()
        if not hits(a, b):
            continue
        if b - a <= tol:
            return a
        mid = 0.5 * (a + b)
        stack += [(mid, b), (a, mid)]  # earlier half on top: searched first
    return None


# -- where a body touches ---------------------------------------------------------------------

SIDES: tuple[str, ...] = BUMPER_SIDES
"""The four sides of a body, in the order the declarations list them."""

_NEAR = 1e-9
"""Points of the outline within this distance (m) of the nearest one touch as well (a face
flat against a wall touches along its length, and at its middle)."""

@dataclass(frozen=True)
class Touch:
    """Where a body touches something, in its own frame.

    ``side`` is one of :data:`SIDES`; ``bearing`` is the direction of the contact point
    from the robot's centre, in radians from the heading, counter-clockwise, in
    ``(-pi, pi]``; ``x``, ``y`` is the contact point in the world (m).
    """

    side: str
    """``front``, ``back``, ``left`` or ``right``, by the body's extents
    (:meth:`~des_robot.core.robot.Body.side_of`)."""
    bearing: float
    """The contact point's bearing in the body frame (rad, counter-clockwise from ahead)."""
    x: float = 0.0
    """The contact point in the world (m)."""
    y: float = 0.0


def touch_at(pose: Pose, body: Body, other: shapely.Geometry) -> Touch:
    """Where ``body`` at ``pose`` touches ``other`` (a wall, an obstacle, another footprint).

    The contact point is the outline's point nearest ``other``; where a stretch of the
    outline is as near (a face flat against a wall), the middle of that stretch. It is
    taken into the body's frame, its side found by the body's extents (:meth:`Body.side_of`) and
    its bearing measured from the heading. The body need not quite touch: the simulator
    stops it a hair before the contact.

    Examples
    --------
    >>> b = Body.rectangle(0.8, 0.5)
    >>> wall = shapely.LineString([(-5.0, 0.3), (5.0, 0.3)])        # flat against the left
    >>> t = touch_at(Pose(0.0, 0.0, 0.0), b, wall)
    >>> t.side, round(t.bearing, 6)
    ('left', 1.570796)
    >>> post = shapely.Point(-0.5, -0.3).buffer(0.05)               # off the rear corner
    >>> touch_at(Pose(0.0, 0.0, 0.0), b, post).side
    'back'
    """
    fp = footprint(pose, body)
    line = shapely.shortest_line(fp, other)
    x, y = shapely.get_coordinates(line)[0]
    d = float(shapely.length(line))
    near = shapely.line_merge(shapely.intersection(fp.exterior,
                                                   shapely.buffer(other, d + _NEAR)))
    parts = [g for g in shapely.get_parts(near) if not g.is_empty]
    if parts:
        p0 = shapely.Point(x, y)
        part = min(parts, key=lambda g: float(shapely.distance(g, p0)))
        if part.geom_type in ("LineString", "LinearRing") and part.length > 0:
            x, y = shapely.get_coordinates(part.interpolate(0.5, normalized=True))[0]
    c, s = math.cos(pose.heading), math.sin(pose.heading)
    dx, dy = float(x) - pose.x, float(y) - pose.y
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    return Touch(body.side_of(lx, ly), math.atan2(ly, lx), float(x), float(y))


def world_touch(world: World, pose: Pose, body: Body = LABMATE) -> Touch:
    """Where ``body`` at ``pose`` touches the world: :func:`touch_at` its nearest walls.

    The walls and obstacle edges nearest the footprint (within a micrometre of the nearest)
    are what it touches.

    Examples
    --------
    >>> from des_robot.geometry.world import World
    >>> w = World("room", shapely.box(0.0, 0.0, 4.0, 3.0))
    >>> world_touch(w, Pose(3.6, 1.5, 0.0)).side               # the LABMATE's front at x=3.981
    'front'
    """
    fp = footprint(pose, body)
    _, dist = world.tree.query_nearest(fp, return_distance=True, all_matches=False)
    near = world.segments_near(fp, distance=float(dist[0]) + 1e-6)
    return touch_at(pose, body, shapely.multilinestrings(world.segment_lines[near]))
