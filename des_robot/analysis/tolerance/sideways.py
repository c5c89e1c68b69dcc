"""Closed-form tolerance of moving sideways and reading again (paper, Figures 7 to 9)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from des_robot.analysis.tolerance.formulas import (
    ATOL,
    check_reading,
    footprint,
    half_width,
    measurement_time,
)
from des_robot.analysis.tolerance.params import SonarParams
from des_robot.analysis.tolerance.regions import (
    FARTHER,
    NEARER,
    Region,
    difference,
    pair_regions,
)

__all__ = ["Sideways", "sideways", "sideways_regions"]


@dataclass(frozen=True)
class Sideways:
    """Moving ``dx`` perpendicular to the sensor axis (paper, "Translation in the x direction")."""

    y: float
    """First reading (m)."""
    dx: float
    """Signed lateral move (m), positive to the right (+x)."""
    overlap: float
    """Width of the overlap of the two footprints at range ``y``: ``2z - |dx|`` (m)."""
    union: float
    """Width of the union of the two footprints at range ``y``: ``2z + |dx|`` (m)."""
    probability: float
    """``overlap / union``: chance the point is in the overlap, if uniform over the union."""
    move_time: float
    """``pi / w_r + |dx| / v_r + t_d``: turn 90 deg, move, turn back, decide (s)."""
    time: float
    """``move_time + t_m``: the move plus the second reading (s)."""


def sideways(params: SonarParams, y: float, dx: float) -> Sideways:
    """Overlap, probability and time of reading again after a lateral move ``dx``.

    Parameters
    ----------
    params : SonarParams
        Sensor and robot parameters.
    y : float
        First reading, in m.
    dx : float
        Lateral move in m, positive to the right, ``0 < |dx| < 2 y tan(theta)``.

    Returns
    -------
    Sideways
        Overlap and union widths at range ``y``, the overlap's probability, and the times.

    Raises
    ------
    ValueError
        If ``dx == 0`` or ``|dx| >= 2 y tan(theta)`` (the footprints would not overlap).

    Examples
    --------
    >>> s = sideways(SonarParams(), 2.0, 0.2)
    >>> round(s.overlap, 4), round(s.union, 4), round(s.probability, 4)
    (0.5775, 0.9775, 0.5908)
    """
    z = half_width(params, y)
    if dx == 0.0 or not math.isfinite(dx):
        raise ValueError(f"sideways dx must be a non-zero distance, got {dx!r}")
    if abs(dx) >= 2.0 * z:
        raise ValueError(
            f"sideways |dx| = {abs(dx):g} m must be below 2*y*tan(theta) = {2.0 * z:g} m "
            "for the two footprints to overlap"
        )
    move_time = math.pi / params.w_r + abs(dx) / params.v_r + params.t_d
    return Sideways(
        y=float(y),
        dx=dx,
        overlap=2.0 * z - abs(dx),
        union=2.0 * z + abs(dx),
        probability=(2.0 * z - abs(dx)) / (2.0 * z + abs(dx)),
        move_time=move_time,
        time=move_time + measurement_time(params),
    )


def sideways_regions(
    params: SonarParams, y: float, dx: float, y_new: float | None = None
) -> tuple[Region, ...]:
    """Tolerance regions after a sideways move ``dx`` and a second reading ``y_new``.

    ``y_new`` equal to ``y`` (or ``None``): two regions, the overlap and the rest of the
    union, with probabilities ``overlap/union`` and ``2|dx|/union``. ``y_new > y``: the first
    point lies in the strip of width ``|dx|`` the second cone left behind. ``y_new < y``: a
    nearer object lies in the strip of width ``|dx|`` newly covered, at depth ``y_new``.
    Coordinates are those of the first pose (the axes are parallel).

    Parameters
    ----------
    params : SonarParams
        Sensor and robot parameters.
    y, dx : float
        First reading and lateral move, in m (see :func:`sideways`).
    y_new : float, optional
        Second reading in m; ``None`` means the same as ``y``.

    Returns
    -------
    tuple of Region
        Two regions for the same reading, else one with probability 1.

    Examples
    --------
    >>> p = SonarParams()
    >>> [(r.label, round(r.width, 3)) for r in sideways_regions(p, 2.0, 0.2)]
    [('same reading, in overlap', 0.578), ('same reading, outside overlap', 0.4)]
    >>> [(round(lo, 3), round(hi, 3)) for lo, hi in sideways_regions(p, 2.0, 0.2, 2.5)[0].intervals]
    [(-0.389, -0.189)]
    """
    s = sideways(params, y, dx)
    f1, f2 = footprint(params, y), footprint(params, y, dx)
    if y_new is None or abs(y_new - y) <= ATOL * max(1.0, y):
        return pair_regions(f1, f2, s.y)
    y_new = check_reading(params, y_new, "y_new")
    if y_new > y:
        return (Region(FARTHER, difference(f1, f2), y, 1.0),)
    # The axes are parallel, so depth y_new means the same in both frames: report frame one.
    newly_seen = difference(footprint(params, y_new, dx), footprint(params, y_new))
    return (Region(NEARER, newly_seen, y_new, 1.0),)
