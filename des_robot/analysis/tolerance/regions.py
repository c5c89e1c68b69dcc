"""Tolerance regions: lateral intervals at a given range, each with its probability."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "FARTHER",
    "NEARER",
    "Interval",
    "Region",
    "difference",
    "intersection",
    "pair_regions",
    "span",
]

Interval = tuple[float, float]
"""A closed lateral interval ``(lo, hi)`` in metres, ``lo <= hi``."""

FARTHER = "edge: first point in the strip the second cone left"
"""Label of the region when the second reading is farther (``y' > y``)."""
NEARER = "edge: nearer object in the strip only the second cone covers"
"""Label of the region when the second reading is nearer (``y' < y``)."""


@dataclass(frozen=True)
class Region:
    """Where the measured point (or an edge) lies after combining two readings.

    The intervals are lateral coordinates (m) on the line perpendicular to a sensor axis
    at ``depth`` metres along it; ``frame`` says which sensor pose that axis belongs to.

    Examples
    --------
    >>> reg = Region("overlap", ((-0.1, 0.3),), depth=2.0, probability=0.5)
    >>> round(reg.width, 6)
    0.4
    """

    label: str
    """What the region means, e.g. ``"same reading, in overlap"``."""
    intervals: tuple[Interval, ...]
    """Disjoint lateral intervals making up the region (m)."""
    depth: float
    """Axial distance from the sensor of ``frame`` to the line holding the region (m)."""
    probability: float
    """Probability that the point lies in this region, given the outcome's assumptions."""
    frame: str = "first"
    """``"first"`` (pose of the first reading) or ``"second"`` (pose of the second)."""

    @property
    def width(self) -> float:
        """Total width of the region (sum of its intervals), in m."""
        return sum(hi - lo for lo, hi in self.intervals)


def intersection(a: Interval, b: Interval) -> Interval | None:
    """Common part of two intervals, or ``None`` when they do not overlap.

    Examples
    --------
    >>> intersection((0.0, 2.0), (1.0, 3.0))
    (1.0, 2.0)
    >>> intersection((0.0, 1.0), (2.0, 3.0)) is None
    True
    """
    lo, hi = max(a[0], b[0]), min(a[1], b[1])
    return (lo, hi) if lo < hi else None


def span(a: Interval, b: Interval) -> Interval:
    """Smallest interval holding both (their union when they overlap).

    Examples
    --------
    >>> span((0.0, 2.0), (1.0, 3.0))
    (0.0, 3.0)
    """
    return (min(a[0], b[0]), max(a[1], b[1]))


def difference(a: Interval, b: Interval) -> tuple[Interval, ...]:
    """Parts of ``a`` outside ``b`` (zero, one or two intervals), left to right.

    Examples
    --------
    >>> difference((0.0, 4.0), (1.0, 3.0))
    ((0.0, 1.0), (3.0, 4.0))
    >>> difference((0.0, 2.0), (1.0, 3.0))
    ((0.0, 1.0),)
    """
    parts = [(a[0], min(a[1], b[0])), (max(a[0], b[1]), a[1])]
    return tuple((lo, hi) for lo, hi in parts if lo < hi)


def pair_regions(f1: Interval, f2: Interval, depth: float) -> tuple[Region, ...]:
    """Same-reading case of two overlapping footprints (Figure 8 of the paper).

    The point lies in the overlap with probability ``overlap / union`` (uniform over the
    union), else in the rest of the union.

    Raises
    ------
    ValueError
        If the footprints do not overlap.

    Examples
    --------
    >>> [(r.width, r.probability) for r in pair_regions((0.0, 2.0), (1.0, 3.0), 1.0)]
    [(1.0, 0.3333333333333333), (2.0, 0.6666666666666667)]
    """
    common = intersection(f1, f2)
    if common is None:
        raise ValueError("the two footprints do not overlap at this range")
    union = span(f1, f2)
    p = (common[1] - common[0]) / (union[1] - union[0])
    return (
        Region("same reading, in overlap", (common,), depth, p),
        Region("same reading, outside overlap", difference(union, common), depth, 1.0 - p),
    )
