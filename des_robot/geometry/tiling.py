"""Worlds for fleets: copies of one room tiled in a grid, joined by doorways.

:func:`tiled` lays ``count`` copies of a rectangular room (the lab, say) in a grid of
``cols`` x ``rows`` tiles separated by walls ``wall`` thick; each wall between two tiles has
one doorway, at a place the caller names (so that no furniture blocks it). Each tile keeps
the room's obstacles (renamed ``<name>@<col>,<row>``) and its poses (``<pose>@<col>,<row>``).
"""

from __future__ import annotations

import math

import shapely

from des_robot.geometry.kinematics import Pose
from des_robot.geometry.world import Obstacle, World

__all__ = ["tile_origin", "tiled"]


def tile_origin(room: World, k: int, cols: int, wall: float = 0.2) -> tuple[float, float]:
    """The offset of tile ``k`` (row-major, ``cols`` to a row) from the room's own frame."""
    x0, y0, x1, y1 = room.bounds
    return ((k % cols) * (x1 - x0 + wall) - x0, (k // cols) * (y1 - y0 + wall) - y0)


def tiled(room: World, count: int, *, door_y: tuple[float, float],
          door_x: tuple[float, float], wall: float = 0.2, name: str | None = None
          ) -> tuple[World, int]:
    """``count`` copies of ``room`` in a near-square grid, joined by doorways.

    Parameters
    ----------
    room : World
        A world whose boundary is a rectangle.
    count : int
        Tiles wanted (the grid is ``cols`` wide and as many rows as needed, all filled).
    door_y : (float, float)
        The doorway's extent along y, in the room's frame, of each wall between two tiles
        side by side.
    door_x : (float, float)
        The doorway's extent along x of each wall between two tiles one above the other.
    wall : float
        Wall thickness (m).
    name : str, optional
        The world's name (default ``<room>-x<count>``).

    Returns
    -------
    (World, int)
        The world and ``cols``.

    Examples
    --------
    >>> room = World("room", shapely.box(0.0, 0.0, 4.0, 3.0), poses={"s": Pose(1.0, 1.0)})
    >>> w, cols = tiled(room, 4, door_y=(1.0, 2.0), door_x=(1.0, 2.0))
    >>> cols, [round(b, 6) for b in w.bounds], w.pose("s@1,1")
    (2, [0.0, 0.0, 8.2, 6.2], Pose(x=5.2, y=4.2, heading=0.0))
    """
    if count < 1:
        raise ValueError(f"count must be >= 1, got {count!r}")
    x0, y0, x1, y1 = room.bounds
    if not shapely.equals(room.boundary, shapely.box(x0, y0, x1, y1)):
        raise ValueError(f"world {room.name!r}: only a rectangular room can be tiled")
    w, h = x1 - x0, y1 - y0
    cols = max(1, math.ceil(math.sqrt(count * h / w)))
    rows = math.ceil(count / cols)
    width, height = cols * w + (cols - 1) * wall, rows * h + (rows - 1) * wall
    obstacles: list[Obstacle] = []
    poses: dict[str, Pose] = {}
    for k in range(cols * rows):
        c, r = k % cols, k // cols
        dx, dy = tile_origin(room, k, cols, wall)
        tag = f"@{c},{r}"
        for ob in room.obstacles:
            obstacles.append(Obstacle(ob.name + tag, shapely.affinity.translate(
                ob.polygon, dx, dy), ob.kind))
        for key, p in room.poses.items():
            poses[key + tag] = Pose(p.x + dx, p.y + dy, p.heading)
        right, top = dx + x1, dy + y1  # the tile's right and top edges
        if c < cols - 1:  # the wall on its right, with a doorway
            lo, hi = dy + door_y[0], dy + door_y[1]
            obstacles.append(Obstacle(f"wall{tag}-e0", shapely.box(right, dy + y0, right + wall,
                                                                   lo), "wall"))
            obstacles.append(Obstacle(f"wall{tag}-e1", shapely.box(right, hi, right + wall,
                                                                   top), "wall"))
        if r < rows - 1:  # the wall above it, with a doorway
            lo, hi = dx + door_x[0], dx + door_x[1]
            obstacles.append(Obstacle(f"wall{tag}-n0", shapely.box(dx + x0, top, lo,
                                                                   top + wall), "wall"))
            obstacles.append(Obstacle(f"wall{tag}-n1", shapely.box(hi, top, right,
                                                                   top + wall), "wall"))
            if c < cols - 1:  # the corner where four tiles meet
                obstacles.append(Obstacle(f"wall{tag}-x", shapely.box(
                    right, top, right + wall, top + wall), "wall"))
    world = World(name or f"{room.name}-x{count}", shapely.box(0.0, 0.0, width, height),
                  obstacles, poses)
    return world, cols
