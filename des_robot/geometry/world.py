"""Worlds: outer walls and named obstacles as shapely polygons, indexed for fast queries.

The walls and obstacles are static; a world may also carry movers (moving obstacles,
:mod:`des_robot.geometry.movers`), which the run moves and its sonar sees. Worlds are
usually read from JSON files (:mod:`des_robot.geometry.world_io` documents the format).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely import Polygon, STRtree
from shapely.geometry.base import BaseGeometry

from des_robot.errors import InvalidWorld
from des_robot.geometry.kinematics import Pose
from des_robot.geometry.movers import Mover

__all__ = ["Obstacle", "World"]


@dataclass(frozen=True)
class Obstacle:
    """A named static obstacle (table, chair, wall, door frame, ...)."""

    name: str
    """Unique name within its world, used in every message about it."""
    polygon: Polygon
    """Its outline (m)."""
    kind: str = ""
    """Free label (``"table"``, ``"chair"``, ...) for renderers; may be empty."""


class World:
    """A static world: a boundary polygon, named obstacles and named poses, indexed once.

    On construction the world checks every polygon, builds an :class:`shapely.STRtree` over all
    wall and obstacle boundary segments, prepares the static geometry and stores the segments as
    an ``(M, 4)`` array ``x1, y1, x2, y2`` (:attr:`segments`) for the sonar hot path. The free
    space is the boundary minus the obstacles; touching a wall or an obstacle is not free.

    Parameters
    ----------
    name : str
        Name of the world.
    boundary : shapely.Polygon
        Outer walls; the robot must stay inside.
    obstacles : sequence of Obstacle, optional
        Obstacles, each covered by the boundary, with unique names.
    poses : mapping of str to Pose, optional
        Named poses (start, goal, ...), each at a free point.
    movers : sequence of Mover, optional
        Moving obstacles (:class:`~des_robot.geometry.movers.Mover`); their paths stay in
        free space, they do not start on a named pose or on one another, and their names
        are unique among the movers and the obstacles. Not part of :attr:`free`,
        :attr:`segments` or any static query: the run moves them.

    Raises
    ------
    TypeError
        If ``boundary`` is not a polygon or an obstacle is not an :class:`Obstacle`.
    InvalidWorld
        Listing every invalid polygon, duplicate name, obstacle outside the boundary, pose
        outside free space and mover whose path leaves free space.

    Examples
    --------
    >>> table = Obstacle("table", shapely.box(2.0, 2.0, 3.5, 2.75))
    >>> w = World("room", shapely.box(0.0, 0.0, 6.0, 5.0), [table])
    >>> w.segments.shape, w.collides(shapely.box(1.0, 1.0, 2.5, 2.5))
    ((8, 4), True)
    >>> round(w.clearance(shapely.box(0.5, 0.5, 1.0, 1.0)), 3)
    0.5
    """

    def __init__(
        self,
        name: str,
        boundary: Polygon,
        obstacles: Sequence[Obstacle] = (),
        poses: Mapping[str, Pose] | None = None,
        movers: Sequence[Mover] = (),
    ) -> None:
        if not isinstance(boundary, Polygon):
            raise TypeError(f"world {name!r}: boundary must be a shapely Polygon, "
                            f"got {type(boundary).__name__}")
        for item in obstacles:
            if not isinstance(item, Obstacle):
                raise TypeError(f"world {name!r}: obstacles must be Obstacle objects, "
                                f"got {type(item).__name__}")
        for m in movers:
            if not isinstance(m, Mover):
                raise TypeError(f"world {name!r}: movers must be Mover objects, "
                                f"got {type(m).__name__}")
        poses = dict(poses or {})
        problems = _check_geometry(boundary, obstacles, poses, movers)
        if problems:
            raise InvalidWorld(problems, subject=name)
        self.name = name
        """Name of the world."""
        self.boundary = boundary
        """Outer walls (the robot must stay inside)."""
        self.obstacles: tuple[Obstacle, ...] = tuple(obstacles)
        """The obstacles, in file order."""
        self.poses: Mapping[str, Pose] = MappingProxyType(poses)
        """Named poses (read-only mapping)."""
        self.movers: tuple[Mover, ...] = tuple(movers)
        """The moving obstacles, in file order (empty for a static world)."""
        polys = [boundary] + [o.polygon for o in self.obstacles]
        parts = [_ring_segments(p) for p in polys]
        self.segments: NDArray[np.float64] = np.vstack(parts)
        """All wall and obstacle boundary segments, shape (M, 4): x1, y1, x2, y2 (read-only)."""
        self.segment_owner: NDArray[np.intp] = np.repeat(
            np.arange(-1, len(self.obstacles)), [len(s) for s in parts])
        """Owner of each segment: -1 for the boundary, k for ``obstacles[k]`` (read-only)."""
        self.all_segments: NDArray[np.intp] = np.arange(len(self.segments))
        """Indices of every segment (what a query covering the whole world returns)."""
        self.segments.flags.writeable = False
        self.segment_owner.flags.writeable = False
        self.all_segments.flags.writeable = False
        self.segment_lines = shapely.linestrings(self.segments.reshape(-1, 2, 2))
        """The segments as an array of shapely LineStrings."""
        self.walls = shapely.multilinestrings(self.segment_lines)
        """All segments as one MultiLineString (for reference computations)."""
        self.tree = STRtree(self.segment_lines)
        """STRtree over :attr:`segment_lines`; queries return segment indices."""
        self.free = boundary.difference(shapely.union_all([o.polygon for o in self.obstacles]))
        """Free space: the boundary minus the obstacles."""
        shapely.prepare([self.free, self.boundary, *[o.polygon for o in self.obstacles]])
        shapely.prepare(self.segment_lines)

    def __repr__(self) -> str:
        return (f"World({self.name!r}, {len(self.obstacles)} obstacles, "
                f"{len(self.segments)} segments, bounds={self.bounds})")

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """Bounding box of the boundary: ``(xmin, ymin, xmax, ymax)``."""
        xmin, ymin, xmax, ymax = self.boundary.bounds
        return (xmin, ymin, xmax, ymax)

    def obstacle(self, name: str) -> Obstacle:
        """Return the obstacle called ``name``; ValueError listing the known names otherwise.

        Parameters
        ----------
        name : str
            An obstacle's name.

        Returns
        -------
        Obstacle
            The first obstacle of that name.

        Raises
        ------
        ValueError
            If the world has no obstacle of that name.
        """
        for item in self.obstacles:
            if item.name == name:
                return item
        known = sorted(o.name for o in self.obstacles)
        raise ValueError(f"world {self.name!r} has no obstacle {name!r}; known: {known}")

    def pose(self, name: str) -> Pose:
        """Return the named pose; ValueError listing the known pose names otherwise.

        Parameters
        ----------
        name : str
            A pose's name (``"start"``, ``"goal"``, ...).

        Returns
        -------
        Pose
            The pose.

        Raises
        ------
        ValueError
            If the world has no pose of that name.
        """
        if name not in self.poses:
            raise ValueError(f"world {self.name!r} has no pose {name!r}; "
                             f"known: {sorted(self.poses)}")
        return self.poses[name]

    def segments_near(
        self, geometry: BaseGeometry | Sequence[float], *, distance: float = 0.0
    ) -> NDArray[np.intp]:
        """Return sorted indices into :attr:`segments` near a geometry or a bounding box.

        A geometry selects the segments it intersects, or, with ``distance > 0``, those within
        ``distance`` of it. A box ``(xmin, ymin, xmax, ymax)`` selects, from the STRtree alone,
        the segments whose bounding boxes meet it (a fast superset, used by the sonar).

        Parameters
        ----------
        geometry : shapely geometry or (xmin, ymin, xmax, ymax)
            What to search near.
        distance : float, default 0.0
            With a geometry: select the segments within this distance (m) instead of those
            it intersects. Ignored for a box.

        Returns
        -------
        numpy.ndarray of int
            Sorted indices into :attr:`segments`.

        Examples
        --------
        >>> w = World("room", shapely.box(0.0, 0.0, 4.0, 3.0))
        >>> w.segments_near((3.5, 1.0, 4.5, 2.0)).tolist()
        [0]
        >>> w.segments_near(shapely.Point(0.2, 0.2), distance=0.5).tolist()
        [2, 3]
        """
        if isinstance(geometry, BaseGeometry):
            if distance > 0:
                found = self.tree.query(geometry, predicate="dwithin", distance=distance)
            else:
                found = self.tree.query(geometry, predicate="intersects")
        else:
            found = self.tree.query(shapely.box(*geometry))
        return np.sort(found)

    def collides(self, polygon: BaseGeometry) -> bool:
        """Return True if ``polygon`` touches an obstacle or a wall, or leaves the boundary.

        Parameters
        ----------
        polygon : shapely geometry
            A footprint (or any geometry) in world coordinates.

        Returns
        -------
        bool
            Whether it is not properly inside free space.
        """
        return not bool(shapely.contains_properly(self.free, polygon))

    def contains_free(self, geometry: Any) -> Any:
        """Return True where a geometry (or each of an array) lies in free space, untouching.

        Parameters
        ----------
        geometry : shapely geometry or array_like of geometries
            What to test.

        Returns
        -------
        bool or numpy.ndarray of bool
            One answer per geometry.

        Examples
        --------
        >>> w = World("room", shapely.box(0.0, 0.0, 4.0, 3.0))
        >>> w.contains_free([shapely.Point(1.0, 1.0), shapely.Point(0.0, 1.0)]).tolist()
        [True, False]
        """
        return shapely.contains_properly(self.free, geometry)

    def clearance(self, polygon: BaseGeometry) -> float:
        """Return the smallest distance from ``polygon`` to any wall or obstacle (0 if it collides).

        Parameters
        ----------
        polygon : shapely geometry
            A footprint (or any geometry) in world coordinates.

        Returns
        -------
        float
            The distance (m).

        Examples
        --------
        >>> w = World("room", shapely.box(0.0, 0.0, 4.0, 3.0))
        >>> w.clearance(shapely.Point(1.0, 2.5))
        0.5
        """
        if self.collides(polygon):
            return 0.0
        _, dist = self.tree.query_nearest(polygon, return_distance=True, all_matches=False)
        return float(dist[0])

    def to_dict(self) -> dict[str, Any]:
        """Return the world in the JSON file format (metres, headings in degrees; holes dropped)."""
        def ring(p: Polygon) -> list[list[float]]:
            return [list(map(float, c)) for c in p.exterior.coords[:-1]]

        obstacles = []
        for o in self.obstacles:
            entry: dict[str, Any] = {"name": o.name, "polygon": ring(o.polygon)}
            if o.kind:
                entry["kind"] = o.kind
            obstacles.append(entry)
        poses = {k: [p.x, p.y, p.heading_deg] for k, p in self.poses.items()}
        out: dict[str, Any] = {"name": self.name, "units": "m",
                               "boundary": ring(self.boundary), "obstacles": obstacles,
                               "poses": poses}
        if self.movers:
            out["movers"] = [_mover_dict(m) for m in self.movers]
        return out


def _mover_dict(m: Mover) -> dict[str, Any]:
    """A mover in the JSON file format (its outline as a polygon)."""
    entry: dict[str, Any] = {"name": m.name}
    if m.kind:
        entry["kind"] = m.kind
    entry["polygon"] = [list(p) for p in m.body.polygon]
    entry["path"] = [list(p) for p in m.path]
    entry["speed"] = list(m.speeds)
    if m.start:
        entry["start"] = m.start
    if m.stop is not None:
        entry["stop"] = m.stop
    if m.loop:
        entry["loop"] = True
    entry["on_contact"] = m.on_contact
    return entry


def _ring_segments(polygon: Polygon) -> NDArray[np.float64]:
    rings = [polygon.exterior, *polygon.interiors]
    parts = []
    for r in rings:
        c = shapely.get_coordinates(r)
        parts.append(np.hstack((c[:-1], c[1:])))
    segs = np.vstack(parts)
    keep = (segs[:, 0] != segs[:, 2]) | (segs[:, 1] != segs[:, 3])
    return segs[keep]


def _check_geometry(
    boundary: Polygon, obstacles: Sequence[Obstacle], poses: Mapping[str, Pose],
    movers: Sequence[Mover] = (),
) -> list[str]:
    problems = []
    boundary_ok = bool(boundary.is_valid) and not boundary.is_empty
    if not boundary_ok:
        problems.append(f"boundary is invalid: {_reason(boundary)}")
    seen: dict[str, int] = {}
    for o in obstacles:
        seen[o.name] = seen.get(o.name, 0) + 1
    problems += [f"obstacle name {k!r} is used {n} times" for k, n in seen.items() if n > 1]
    for o in obstacles:
        if not o.polygon.is_valid or o.polygon.is_empty:
            problems.append(f"obstacle {o.name!r} is invalid: {_reason(o.polygon)}")
        elif boundary_ok and not boundary.covers(o.polygon):
            where = "lies" if boundary.disjoint(o.polygon) else "extends"
            problems.append(f"obstacle {o.name!r} {where} outside the boundary")
    if boundary_ok:
        valid = [o.polygon for o in obstacles if o.polygon.is_valid]
        free = boundary.difference(shapely.union_all(valid))
        for key, p in poses.items():
            if not free.contains(shapely.Point(p.x, p.y)):
                problems.append(f"pose {key!r} at ({p.x:g}, {p.y:g}) is not in free space")
    if movers:
        problems += _check_movers(boundary if boundary_ok else None, obstacles, poses, movers)
    return problems


def _check_movers(boundary: Polygon | None, obstacles: Sequence[Obstacle],
                  poses: Mapping[str, Pose], movers: Sequence[Mover]) -> list[str]:
    """Movers' names, paths in free space, starts clear of poses and of one another."""
    problems = []
    names = [o.name for o in obstacles]
    seen: dict[str, int] = {}
    for m in movers:
        seen[m.name] = seen.get(m.name, 0) + 1
    problems += [f"mover name {k!r} is used {n} times" for k, n in seen.items() if n > 1]
    problems += [f"mover name {m.name!r} is also an obstacle's" for m in movers
                 if m.name in names]
    if boundary is not None:
        valid = [o.polygon for o in obstacles if o.polygon.is_valid]
        free = boundary.difference(shapely.union_all(valid))
        spots = [(k, p.x, p.y) for k, p in poses.items()]
        for m in movers:
            problems += m.check_in(boundary, free, spots)
    for a, m in enumerate(movers):
        for other in movers[a + 1:]:
            if m.outline(*m.path[0]).intersects(other.outline(*other.path[0])):
                problems.append(f"movers {m.name!r} and {other.name!r} start on each other")
    return problems


def _reason(polygon: Polygon) -> str:
    return "empty polygon" if polygon.is_empty else str(shapely.is_valid_reason(polygon))
