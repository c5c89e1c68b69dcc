"""Vectorised cone-against-segments distances: the hot path of the sonar model.

For every (cone, segment) pair, the part of the segment inside the cone's 2-D wedge is found by
Liang-Barsky clipping against the wedge's two edge half-planes, and the closest point to the apex
on that part is the clamped minimiser of a convex quadratic. Everything is evaluated for all
pairs at once with two small matrix products in homogeneous coordinates and elementwise numpy.
"""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from des_robot.geometry.world import World

__all__ = ["cone_distances"]

_F = NDArray[np.float64]

_TINY = 1e-300  # added to every n.d so that an exactly parallel segment never divides by +-0
_TABLES: weakref.WeakKeyDictionary[World, tuple[_F, _F]] = weakref.WeakKeyDictionary()


def _cone_rows(apex: _F, axis: _F, theta: float) -> _F:
    """Per-cone rows (3n, 5): the two edge half-planes n.X >= n.A, then -2A, |A|^2, 1."""
    n = len(apex)
    ap, am = axis + theta, axis - theta
    # Inward normals of the upper and lower edge rays: the wedge is where both n.(X - A) >= 0.
    normals = np.concatenate((np.column_stack((np.sin(ap), -np.cos(ap))),
                              np.column_stack((-np.sin(am), np.cos(am)))))
    rows = np.zeros((3 * n, 5))
    rows[: 2 * n, :2] = -normals
    rows[: 2 * n, 2] = (normals * np.vstack((apex, apex))).sum(axis=1)
    rows[: 2 * n, 4] = _TINY
    rows[2 * n :, :2] = -2.0 * apex
    rows[2 * n :, 2] = (apex * apex).sum(axis=1)
    rows[2 * n :, 3] = 1.0
    return rows


def _segment_table(segments: _F, origin: _F) -> _F:
    """Per-segment columns (m, 12): P, 1, |P|^2, 0 | -D, 0, -2 P.D, 1 | D.D, 1 / (2 D.D)."""
    p = segments[:, :2] - origin
    d = segments[:, 2:] - segments[:, :2]
    table = np.zeros((len(segments), 12))
    table[:, 0:2], table[:, 2], table[:, 3] = p, 1.0, (p * p).sum(axis=1)
    table[:, 5:7], table[:, 8], table[:, 9] = -d, -2.0 * (p * d).sum(axis=1), 1.0
    dd = (d * d).sum(axis=1)
    table[:, 10], table[:, 11] = dd, 0.5 / dd
    return table


def _table(world: World) -> tuple[_F, _F]:
    if world not in _TABLES:
        xmin, ymin, xmax, ymax = world.bounds
        origin = np.array([(xmin + xmax) / 2, (ymin + ymax) / 2])  # keeps |P|^2 small
        _TABLES[world] = (origin, _segment_table(world.segments, origin))
    return _TABLES[world]


def _pairs(rows: _F, table: _F, n: int) -> tuple[_F, _F]:
    """Squared distance and parameter of the closest in-cone point, per (cone, segment)."""
    # Two small matrix products give, for every (cone, segment) pair:
    # num = n.A - n.P and nd = n.D for both edges; |P - A|^2; and U = -2 (P - A).D.
    xp = rows @ table[:, :5].T
    xd = rows @ table[:, 5:10].T
    n2 = 2 * n
    nd = xd[:n2]
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = xp[:n2] / nd
    # Liang-Barsky: n.(P - A) + t n.D >= 0 bounds t below if n.D > 0, above otherwise.
    rising = nd > 0
    lower = np.where(rising, bound, -np.inf)
    upper = np.where(rising, np.inf, bound)
    t_lo = np.maximum(np.maximum(lower[:n], lower[n:]), 0.0)
    t_hi = np.minimum(np.minimum(upper[:n], upper[n:]), 1.0)
    u = xd[n2:]
    # |P - A + t D|^2 is convex in t: its minimum over [t_lo, t_hi] is the clamped vertex.
    t = np.minimum(np.maximum(u * table[:, 11], t_lo), t_hi)
    d2 = t * (t * table[:, 10] - u) + xp[n2:]
    d2[t_lo > t_hi] = np.inf  # the segment misses the cone
    return d2, t


def _kernel(rows: _F, table: _F, n: int) -> tuple[_F, NDArray[np.intp], _F]:
    """Squared distance, segment and parameter of the closest in-cone point, per cone."""
    d2, t = _pairs(rows, table, n)
    seg = d2.argmin(axis=1)
    pick = np.arange(n)
    return d2[pick, seg], seg, t[pick, seg]


def _kernel_min(rows: _F, table: _F, n: int) -> _F:
    """Only the squared distance of :func:`_kernel` (the readings' hot path)."""
    return _pairs(rows, table, n)[0].min(axis=1)


def cone_distances(
    apex: _F, axis: _F, theta: float, segments: _F
) -> tuple[_F, NDArray[np.intp], _F]:
    """Return, per cone, the distance from its apex to the closest segment point inside it.

    The wedge is the intersection of two half-planes bounded by its edge rays, so the part of
    a segment inside it is an interval of the segment's parameter, found by Liang-Barsky
    clipping; the squared distance from the apex is convex along the segment, so its minimum over
    that interval is the unconstrained minimiser clamped into it. All (cone, segment) pairs are
    evaluated at once with two matrix products and elementwise array operations.

    Parameters
    ----------
    apex : ndarray, shape (n, 2)
        Cone apexes.
    axis : ndarray, shape (n,)
        Axis angles (rad).
    theta : float
        Half-angle (rad), in (0, pi/2).
    segments : ndarray, shape (m, 4)
        Segments ``x1, y1, x2, y2`` of non-zero length.

    Returns
    -------
    distance : ndarray, shape (n,)
        Smallest distance, ``inf`` where no segment meets the cone.
    segment : ndarray of int, shape (n,)
        Row of ``segments`` attaining it (0 where none).
    t : ndarray, shape (n,)
        Parameter of the closest point along that segment (0 at ``x1, y1``, 1 at ``x2, y2``).

    Examples
    --------
    >>> d, j, t = cone_distances(np.zeros((1, 2)), np.zeros(1), 0.2, np.array([[2.0, -1, 2, 1]]))
    >>> float(d[0]), int(j[0]), float(t[0])
    (2.0, 0, 0.5)
    """
    apex = np.asarray(apex, dtype=float)
    n = len(apex)
    if len(segments) == 0:
        return np.full(n, np.inf), np.zeros(n, np.intp), np.zeros(n)
    origin = apex.mean(axis=0)
    rows = _cone_rows(apex - origin, np.asarray(axis, dtype=float), theta)
    d2, seg, t = _kernel(rows, _segment_table(np.asarray(segments, dtype=float), origin), n)
    return np.sqrt(np.maximum(d2, 0.0)), seg, t
