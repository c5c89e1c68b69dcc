"""Compiled contact kernels (imported only where Numba is installed; see :mod:`.cone_jit`).

The same arithmetic, in the same order, as the numpy versions in
:mod:`des_robot.geometry.sweep`, one loop instead of a dozen array operations on a few
hundred elements.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

__all__ = ["clearance", "translation_min"]

_jit = numba.njit(cache=True, nogil=True)


@_jit
def _ray_min(ox: float, oy: float, ux: float, uy: float, segs: Any,
             best: float) -> float:  # pragma: no cover - compiled; tested through callers
    """``min(best, ray distances)`` from ``(ox, oy)`` along ``u`` to each row of ``segs``."""
    for j in range(segs.shape[0]):
        ax, ay = segs[j, 0], segs[j, 1]
        ex, ey = segs[j, 2] - ax, segs[j, 3] - ay
        denom = ux * ey - uy * ex
        if abs(denom) > 1e-15:
            wx, wy = ax - ox, ay - oy
            s = (wx * ey - wy * ex) / denom
            t = (wx * uy - wy * ux) / denom
            if t >= -1e-12 and t <= 1 + 1e-12 and s >= -1e-12:
                d = max(s, 0.0)
                if d < best:
                    best = d
    return best


@_jit
def _edges(corners: Any) -> Any:  # pragma: no cover - compiled
    """Rows ``corner i, corner i + 1`` (the polygon's edges, closing back to the first)."""
    k = corners.shape[0]
    edges = np.empty((k, 4))
    for i in range(k):
        j = (i + 1) % k
        edges[i, 0], edges[i, 1] = corners[i, 0], corners[i, 1]
        edges[i, 2], edges[i, 3] = corners[j, 0], corners[j, 1]
    return edges


@_jit
def translation_min(corners: Any, ux: float, uy: float, segs: Any,
                    verts: Any) -> float:  # pragma: no cover - compiled; tested via callers
    """Shortest ray from a corner along ``u`` to a segment, or from a vertex back to an edge."""
    best = math.inf
    k = corners.shape[0]
    for i in range(k):
        best = _ray_min(corners[i, 0], corners[i, 1], ux, uy, segs, best)
    edges = _edges(corners)
    for v in range(verts.shape[0]):
        best = _ray_min(verts[v, 0], verts[v, 1], -ux, -uy, edges, best)
    return best


@_jit
def clearance(x: float, y: float, segs: Any) -> float:  # pragma: no cover - compiled
    """Distance from ``(x, y)`` to the nearest row of ``segs``."""
    best = math.inf
    for j in range(segs.shape[0]):
        ax, ay = segs[j, 0], segs[j, 1]
        dx, dy = segs[j, 2] - ax, segs[j, 3] - ay
        px, py = x - ax, y - ay
        t = (px * dx + py * dy) / (dx * dx + dy * dy)
        t = min(max(t, 0.0), 1.0)
        qx, qy = px - t * dx, py - t * dy
        q2 = qx * qx + qy * qy
        if q2 < best:
            best = q2
    return math.sqrt(best)
