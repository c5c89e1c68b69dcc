"""Plain-shapely reference for the sonar cone model, one transducer at a time (slow, obvious)."""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
import shapely
from numpy.typing import NDArray

from des_robot.geometry.kinematics import Pose
from des_robot.geometry.world import World

__all__ = ["Cones", "ranges_reference", "wedge"]


class Cones(Protocol):
    """What the reference reads of a ring: its cones and their clipping.

    :class:`~des_robot.geometry.sonar.ring.SonarRing` is one. Named here as a protocol so
    that the reference, which the ring calls, does not import the ring back.
    """

    @property
    def n(self) -> int:
        """Number of transducers."""
        ...

    @property
    def theta(self) -> float:
        """Cone half-angle, radians."""
        ...

    @property
    def y_max(self) -> float:
        """Maximum range, metres."""
        ...

    def apexes(self, pose: Pose) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The transducer positions (n, 2) and world axis angles (n,) at ``pose``."""
        ...

    def clip(self, distances: NDArray[np.float64]) -> NDArray[np.float64]:
        """The distances clipped to the ring's range."""
        ...


def wedge(x: float, y: float, axis: float, theta: float, reach: float) -> shapely.Polygon:
    """Return the cone of half-angle ``theta`` at ``(x, y)`` as a triangle covering ``reach``.

    The triangle's far edge is at distance ``1.01 * reach`` from the apex along the axis, so it
    holds every wedge point within ``reach`` of the apex.

    Examples
    --------
    >>> w = wedge(0.0, 0.0, 0.0, math.radians(45.0), 1.0)
    >>> round(w.area, 4)
    1.0201
    """
    side = 1.01 * reach / math.cos(theta)
    return shapely.Polygon([
        (x, y),
        (x + side * math.cos(axis - theta), y + side * math.sin(axis - theta)),
        (x + side * math.cos(axis + theta), y + side * math.sin(axis + theta)),
    ])


def ranges_reference(
    world: World, pose: Pose, ring: Cones
) -> NDArray[np.float64]:
    """Return the ring's clipped readings computed with plain shapely, shape (n,).

    For each transducer, the wedge triangle is intersected with all wall and obstacle
    boundaries and the reading is ``shapely.distance`` from the apex to that intersection
    (``y_max`` when it is empty), clipped to ``[y_min, y_max]``. This is the reference that
    :meth:`SonarRing.ranges` must match.

    Examples
    --------
    >>> from des_robot.geometry.sonar.ring import SonarRing
    >>> room = World("room", shapely.box(-5.0, -5.0, 2.0, 5.0))
    >>> ranges_reference(room, Pose(0.0, 0.0), SonarRing(n=4)).round(3).tolist()
    [1.62, 4.62, 4.62, 4.62]
    """
    apex, axis = ring.apexes(pose)
    out = np.empty(ring.n)
    for i in range(ring.n):
        x, y = float(apex[i, 0]), float(apex[i, 1])
        seen = shapely.intersection(wedge(x, y, float(axis[i]), ring.theta, ring.y_max),
                                    world.walls)
        out[i] = ring.y_max if seen.is_empty else shapely.distance(shapely.Point(x, y), seen)
    return ring.clip(out)
