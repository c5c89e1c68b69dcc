"""Plain-shapely reference for the sonar cone model, one transducer at a time (slow, obvious)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import shapely
from numpy.typing import NDArray

from des_robot.geometry.kinematics import Pose
from des_robot.geometry.world import World

if TYPE_CHECKING:  # the ring calls this module; only its type is needed here
    from des_robot.geometry.sonar.ring import SonarRing

__all__ = ["ranges_reference", "wedge"]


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
    world: World, pose: Pose, ring: SonarRing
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
