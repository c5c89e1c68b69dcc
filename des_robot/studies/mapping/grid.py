"""An occupancy grid built from sonar readings and their tolerance regions (log-odds).

Each reading ``y`` of a transducer says two things (paper, Section 4.1): some surface point
lies on the cone's arc at range ``y`` (the tolerance region, ``2 y tan(theta)`` wide), and
nothing lies in the cone nearer than ``y``. The grid adds ``l_occ`` to the log-odds of the
cells on that arc and ``l_free`` to those inside the cone before it, in the manner of
Moravec and Elfes's sonar maps; readings of different poses then agree on the walls and
clear the arcs' wrong parts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["OccupancyGrid"]

_F = NDArray[np.float64]


@dataclass
class OccupancyGrid:
    """A log-odds occupancy grid over a rectangle, cell ``(i, j)`` at row ``i`` (y), column ``j``.

    Parameters
    ----------
    x0, y0 : float
        Lower-left corner of the grid (m).
    cell : float
        Cell size (m).
    nx, ny : int
        Number of columns and rows.
    theta : float
        Cone half-angle (rad).
    l_occ, l_free : float
        Log-odds added to cells on a reading's arc and inside its cone before the arc.
    clamp : float
        Log-odds are kept in ``[-clamp, clamp]`` so the map can still change its mind.
    max_range : float
        Readings are trusted up to this range (m); a longer one (or no echo) only clears
        the cone up to it.
    band : float
        Half-thickness of the arc (m); defaults to 0.75 cell.

    Examples
    --------
    >>> g = OccupancyGrid.covering((0.0, 0.0, 4.0, 4.0), cell=0.1, theta=math.radians(11))
    >>> g.integrate(np.array([[0.5, 2.0]]), np.array([0.0]), np.array([2.0]), y_max=10.7)
    >>> g.state_at(2.5, 2.0), g.state_at(1.5, 2.0), g.state_at(1.5, 3.5)
    ('occupied', 'free', 'unknown')
    """

    x0: float
    y0: float
    cell: float
    nx: int
    ny: int
    theta: float
    l_occ: float = 0.6
    l_free: float = -0.6
    clamp: float = 6.0
    max_range: float = 3.0
    band: float | None = None

    def __post_init__(self) -> None:
        if not (self.cell > 0 and self.nx > 0 and self.ny > 0):
            raise ValueError(f"grid needs cell > 0 and nx, ny > 0, got cell={self.cell!r}, "
                             f"nx={self.nx!r}, ny={self.ny!r}")
        if not (self.l_occ > 0 > self.l_free):
            raise ValueError(f"grid needs l_occ > 0 > l_free, got l_occ={self.l_occ!r}, "
                             f"l_free={self.l_free!r}")
        if self.band is None:
            self.band = 0.75 * self.cell
        self.logodds: _F = np.zeros((self.ny, self.nx))
        """Log-odds of occupancy per cell (0: unknown)."""
        self.seen: NDArray[np.int32] = np.zeros((self.ny, self.nx), dtype=np.int32)
        """How many readings touched each cell."""
        self.readings = 0
        """Readings integrated so far."""

    @classmethod
    def covering(cls, bounds: Sequence[float], *, cell: float = 0.1, theta: float,
                 **kw: float) -> OccupancyGrid:
        """A grid covering ``(xmin, ymin, xmax, ymax)`` with square cells of ``cell`` metres."""
        xmin, ymin, xmax, ymax = bounds
        nx = max(1, math.ceil((xmax - xmin) / cell - 1e-9))
        ny = max(1, math.ceil((ymax - ymin) / cell - 1e-9))
        return cls(float(xmin), float(ymin), cell, nx, ny, theta, **kw)

    def settings(self) -> dict[str, float]:
        """The construction parameters (for the trace; ``OccupancyGrid(**settings)`` rebuilds)."""
        return {"x0": self.x0, "y0": self.y0, "cell": self.cell, "nx": self.nx, "ny": self.ny,
                "theta": self.theta, "l_occ": self.l_occ, "l_free": self.l_free,
                "clamp": self.clamp, "max_range": self.max_range,
                "band": float(self.band or 0.0)}

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the grid."""
        return (self.x0, self.y0, self.x0 + self.nx * self.cell, self.y0 + self.ny * self.cell)

    def centres(self) -> tuple[_F, _F]:
        """Cell-centre coordinates: ``x`` of each column and ``y`` of each row."""
        xs = self.x0 + (np.arange(self.nx, dtype=np.float64) + 0.5) * self.cell
        ys = self.y0 + (np.arange(self.ny, dtype=np.float64) + 0.5) * self.cell
        return np.asarray(xs, dtype=np.float64), np.asarray(ys, dtype=np.float64)

    def integrate(self, apexes: _F, axes: _F, ranges: _F, *, y_max: float) -> None:
        """Add readings: ``apexes`` (n, 2), world ``axes`` (n,) in rad, ``ranges`` (n,) in m.

        A reading at ``y_max`` (no echo) or beyond :attr:`max_range` only clears its cone up
        to :attr:`max_range`.
        """
        xs, ys = self.centres()
        band = float(self.band or 0.0)
        cos_t = math.cos(self.theta)
        for (ax, ay), a, y in zip(np.asarray(apexes, float), np.asarray(axes, float),
                                  np.asarray(ranges, float), strict=True):
            echo = y < y_max and y <= self.max_range
            reach = (y + band) if echo else self.max_range
            bx0, by0, bx1, by1 = _cone_box(ax, ay, a, self.theta, reach)
            j0, j1 = self._span(bx0, bx1, self.x0, self.nx)
            i0, i1 = self._span(by0, by1, self.y0, self.ny)
            if j0 >= j1 or i0 >= i1:
                continue
            dx = xs[None, j0:j1] - ax
            dy = ys[i0:i1, None] - ay
            dist = np.hypot(dx, dy)
            with np.errstate(invalid="ignore", divide="ignore"):
                cone = (dx * math.cos(a) + dy * math.sin(a)) >= cos_t * dist
            if echo:
                free = cone & (dist < y - band)
                occ = cone & (np.abs(dist - y) <= band)
            else:
                free = cone & (dist < self.max_range)
                occ = np.zeros_like(free)
            block = self.logodds[i0:i1, j0:j1]
            block[free] += self.l_free
            block[occ] += self.l_occ
            np.clip(block, -self.clamp, self.clamp, out=block)
            self.seen[i0:i1, j0:j1] += free | occ
            self.readings += 1

    def _span(self, lo: float, hi: float, origin: float, n: int) -> tuple[int, int]:
        """Indices of the cells overlapping ``[lo, hi]`` along one axis, clipped to the grid."""
        a = max(0, math.floor((lo - origin) / self.cell))
        b = min(n, math.ceil((hi - origin) / self.cell))
        return a, b

    def probability(self) -> _F:
        """Occupancy probability per cell, ``1 - 1 / (1 + exp(L))``."""
        return 1.0 - 1.0 / (1.0 + np.exp(self.logodds))

    def classes(self, threshold: float = 0.5) -> NDArray[np.int8]:
        """Per cell: 1 occupied (log-odds above ``threshold``), 0 free (below minus it), -1."""
        out = np.full(self.logodds.shape, -1, dtype=np.int8)
        out[self.logodds > threshold] = 1
        out[self.logodds < -threshold] = 0
        return out

    def state_at(self, x: float, y: float, threshold: float = 0.5) -> str:
        """``"occupied"``, ``"free"`` or ``"unknown"`` for the cell holding ``(x, y)``."""
        j = int((x - self.x0) // self.cell)
        i = int((y - self.y0) // self.cell)
        if not (0 <= i < self.ny and 0 <= j < self.nx):
            raise ValueError(f"({x:g}, {y:g}) is outside the grid {self.bounds}")
        c = int(self.classes(threshold)[i, j])
        return {1: "occupied", 0: "free", -1: "unknown"}[c]


def _cone_box(x: float, y: float, axis: float, theta: float, reach: float
              ) -> tuple[float, float, float, float]:
    """Bounding box of the cone sector of radius ``reach`` (apex, arc ends, arc extremes)."""
    angles = [axis - theta, axis + theta]
    k = math.ceil((axis - theta) / (math.pi / 2))
    while k * math.pi / 2 <= axis + theta:  # the arc's points furthest along x or y
        angles.append(k * math.pi / 2)
        k += 1
    xs = [x] + [x + reach * math.cos(t) for t in angles]
    ys = [y] + [y + reach * math.sin(t) for t in angles]
    return min(xs), min(ys), max(xs), max(ys)
