"""How good a map is: occupancy-grid cells against the world's true geometry."""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from des_robot.geometry import World
from des_robot.studies.mapping.grid import OccupancyGrid

__all__ = ["accuracy", "dilate", "truth"]

_B = NDArray[np.bool_]


def truth(world: World, grid: OccupancyGrid) -> tuple[_B, _B]:
    """Per cell of ``grid``: does a wall or obstacle edge pass through it, is it wholly free.

    Cells that are neither lie inside an obstacle or outside the boundary.
    """
    xs, ys = grid.centres()
    h = grid.cell / 2
    cx, cy = np.meshgrid(xs, ys)
    boxes = shapely.box(cx - h, cy - h, cx + h, cy + h)
    flat = boxes.ravel()
    hit = world.tree.query(flat, predicate="intersects")
    surface = np.zeros(flat.shape, dtype=bool)
    surface[np.unique(hit[0])] = True
    free = np.asarray(world.contains_free(flat), dtype=bool)
    return surface.reshape(boxes.shape), free.reshape(boxes.shape)


def dilate(mask: _B, cells: int = 1) -> _B:
    """``mask`` grown by ``cells`` in every direction (a square neighbourhood).

    Examples
    --------
    >>> m = np.zeros((3, 3), dtype=bool); m[1, 1] = True
    >>> int(dilate(m).sum())
    9
    """
    out = mask.copy()
    padded = np.pad(mask, cells)
    n, m = mask.shape
    for di in range(-cells, cells + 1):
        for dj in range(-cells, cells + 1):
            out |= padded[cells + di:cells + di + n, cells + dj:cells + dj + m]
    return out


def _ratio(a: int, b: int) -> float | None:
    return a / b if b else None


def accuracy(grid: OccupancyGrid, world: World, *, threshold: float = 0.5,
             near: int = 1) -> dict[str, Any]:
    """Compare the map with the world, cell by cell.

    Parameters
    ----------
    grid : OccupancyGrid
        The map.
    world : World
        The truth.
    threshold : float
        Log-odds above ``threshold`` count as occupied, below ``-threshold`` as free.
    near : int
        Cells of slack when matching occupied cells with true surfaces (a reading's arc is
        a cell or so thick, and a surface cell is only partly occupied).

    Returns
    -------
    dict
        ``occupied_precision``: share of cells the map calls occupied that lie within
        ``near`` cells of a true surface. ``occupied_recall``: share of the true surface
        cells the robot's readings reached (a touched cell within ``near``) that have an
        occupied map cell within ``near``. ``free_correct``: share of the truly free cells
        the readings touched that the map calls free. ``free_precision``: share of the
        cells the map calls free that are truly free or hold a surface (never inside an
        obstacle); ``free_in_obstacles`` counts those that are not. ``coverage``: share of
        the free space the readings touched. Counts of cells for each.
    """
    surface, free = truth(world, grid)
    cls = grid.classes(threshold)
    occ_map, free_map = cls == 1, cls == 0
    touched = grid.seen > 0
    near_surface = dilate(surface, near)
    reached = surface & dilate(touched, near)
    found = reached & dilate(occ_map, near)
    wrong_free = free_map & ~free & ~surface
    return {
        "cell": grid.cell, "threshold": threshold, "near_cells": near,
        "readings": grid.readings,
        "occupied_cells": int(occ_map.sum()), "free_cells": int(free_map.sum()),
        "true_surface_cells": int(surface.sum()), "true_free_cells": int(free.sum()),
        "occupied_precision": _ratio(int((occ_map & near_surface).sum()), int(occ_map.sum())),
        "occupied_recall": _ratio(int(found.sum()), int(reached.sum())),
        "surfaces_reached": _ratio(int(reached.sum()), int(surface.sum())),
        "free_correct": _ratio(int((free_map & free & touched).sum()),
                               int((free & touched).sum())),
        "free_precision": _ratio(int((free_map & (free | surface)).sum()), int(free_map.sum())),
        "free_in_obstacles": int(wrong_free.sum()),
        "coverage": _ratio(int((free & touched).sum()), int(free.sum())),
    }
