"""Closed-form tolerance of one sonar reading and of approaching the measured point."""

from __future__ import annotations

import math
from dataclasses import dataclass

from des_robot.analysis.tolerance.params import SonarParams
from des_robot.analysis.tolerance.regions import Interval, Region

__all__ = [
    "Approach",
    "approach",
    "approach_regions",
    "check_reading",
    "footprint",
    "half_width",
    "measurement_time",
    "min_width",
    "region_width",
    "x_min",
]

ATOL = 1e-9
"""Relative tolerance for deciding that two readings are equal."""


def check_reading(params: SonarParams, y: float, name: str = "y") -> float:
    """Return ``y`` as a float if it is a range the sensor can return, else raise.

    Raises
    ------
    ValueError
        If ``y`` is outside ``[y_min, y_max]``; the message names the range.

    Examples
    --------
    >>> check_reading(SonarParams(), 2)
    2.0
    >>> check_reading(SonarParams(), 12.0)
    Traceback (most recent call last):
    ...
    ValueError: reading y = 12 m is outside the sensor range [y_min, y_max] = [0.15, 10.7] m
    """
    value = float(y)
    if not params.y_min <= value <= params.y_max:
        raise ValueError(
            f"reading {name} = {value:g} m is outside the sensor range "
            f"[y_min, y_max] = [{params.y_min:g}, {params.y_max:g}] m"
        )
    return value


def half_width(params: SonarParams, y: float) -> float:
    """Half-width ``z = y tan(theta)`` of the tolerance region of a reading ``y``.

    Examples
    --------
    >>> round(half_width(SonarParams(), 2.0), 4)
    0.3888
    """
    return check_reading(params, y) * math.tan(params.theta)


def region_width(params: SonarParams, y: float) -> float:
    """Full width ``2z = 2 y tan(theta)`` of the tolerance region of a reading ``y``.

    Examples
    --------
    >>> round(region_width(SonarParams(), 2.0), 4)
    0.7775
    """
    return 2.0 * half_width(params, y)


def footprint(params: SonarParams, y: float, offset: float = 0.0) -> Interval:
    """Lateral interval ``(offset - z, offset + z)`` seen at range ``y`` by a sensor at ``offset``.

    Examples
    --------
    >>> lo, hi = footprint(SonarParams(), 1.0)
    >>> round(lo, 4), round(hi, 4)
    (-0.1944, 0.1944)
    """
    z = half_width(params, y)
    return (offset - z, offset + z)


def x_min(params: SonarParams) -> float:
    """Best half-width the sensor can give: ``x_min = y_min tan(theta)`` (paper, Sec. 4.1).

    Examples
    --------
    >>> round(x_min(SonarParams()), 5)
    0.02916
    """
    return params.y_min * math.tan(params.theta)


def min_width(params: SonarParams) -> float:
    """Physical limit of one sensor on the tolerance (full width): ``2 x_min``.

    Examples
    --------
    >>> round(min_width(SonarParams()), 4)
    0.0583
    """
    return 2.0 * x_min(params)


def measurement_time(params: SonarParams) -> float:
    """Longest time of one reading: ``t_m = 2 y_max / v_s`` (the echo's round trip).

    Examples
    --------
    >>> round(measurement_time(SonarParams()), 5)
    0.06235
    """
    return 2.0 * params.y_max / params.v_s


@dataclass(frozen=True)
class Approach:
    """Moving ``dy`` towards the measured point (paper, "Translation in the y direction")."""

    y: float
    """First reading (m)."""
    dy: float
    """Distance moved towards the point (m)."""
    y_new: float
    """Reading expected after the move if the point is still seen: ``y - dy`` (m)."""
    shrink: float
    """Decrease of the half-width, ``dx = dy tan(theta)`` (m); the width shrinks by ``2 dx``."""
    width: float
    """Full width of the region after the move, ``2 (y - dy) tan(theta)`` (m)."""
    edge_tolerance: float
    """Total width ``2 dx`` of the two strips holding an edge if the reading is not ``y - dy``."""
    move_time: float
    """The paper's time ``dy / v_r + t_d`` (moving and deciding, no reading) (s)."""
    time: float
    """``move_time + t_m``: the move plus the second reading (s)."""


def approach(params: SonarParams, y: float, dy: float) -> Approach:
    """Tolerance and time of moving ``dy`` towards the point seen at range ``y``.

    Parameters
    ----------
    params : SonarParams
        Sensor and robot parameters.
    y : float
        First reading, in m, within ``[y_min, y_max]``.
    dy : float
        Distance to drive towards the point, in m, with ``0 < dy <= y - y_min``.

    Returns
    -------
    Approach
        New width, shrink ``dx = dy tan(theta)``, edge tolerance ``2 dx`` and times.

    Raises
    ------
    ValueError
        If ``y`` is out of range, ``dy <= 0``, or the point would come closer than ``y_min``.

    Examples
    --------
    >>> a = approach(SonarParams(), 2.0, 1.0)
    >>> round(a.width, 4), round(a.shrink, 4), round(a.time, 4)
    (0.3888, 0.1944, 3.4457)
    """
    y = check_reading(params, y)
    if not dy > 0.0:
        raise ValueError(f"approach dy must be > 0 m, got {dy:g} m")
    if y - dy < params.y_min - ATOL * y:  # slack: dy = y - y_min must pass despite rounding
        raise ValueError(
            f"approach dy = {dy:g} m brings the point closer than y_min = {params.y_min:g} m: "
            f"dy must be <= y - y_min = {y - params.y_min:g} m"
        )
    tan = math.tan(params.theta)
    move_time = dy / params.v_r + params.t_d
    return Approach(
        y=y,
        dy=dy,
        y_new=max(y - dy, params.y_min),
        shrink=dy * tan,
        width=2.0 * max(y - dy, params.y_min) * tan,
        edge_tolerance=2.0 * dy * tan,
        move_time=move_time,
        time=move_time + measurement_time(params),
    )


def approach_regions(params: SonarParams, y: float, dy: float, y_new: float) -> tuple[Region, ...]:
    """Where the point (or an edge) lies after approaching by ``dy`` and reading ``y_new``.

    Coordinates are those of the first pose at depth ``y``. If ``y_new == y - dy`` the point
    is in the new, narrower footprint; if ``y_new > y - dy`` the surface ends (an edge) in one
    of the two side strips of width ``dx`` that the new cone no longer covers.

    Parameters
    ----------
    params : SonarParams
        Sensor and robot parameters.
    y, dy : float
        First reading and distance driven towards the point, in m.
    y_new : float
        Reading after the move, in m.

    Returns
    -------
    tuple of Region
        One region, with probability 1.

    Raises
    ------
    ValueError
        If ``y_new < y - dy``: the forward cone lies inside the first one, so in a static
        scene nothing nearer can appear.

    Examples
    --------
    >>> [round(r.width, 4) for r in approach_regions(SonarParams(), 2.0, 1.0, 1.0)]
    [0.3888]
    >>> [round(r.width, 4) for r in approach_regions(SonarParams(), 2.0, 1.0, 3.0)]
    [0.3888]
    """
    a = approach(params, y, dy)
    y_new = check_reading(params, y_new, "y_new")
    z = half_width(params, y)
    if abs(y_new - a.y_new) <= ATOL * max(1.0, y):
        inner = z - a.shrink
        return (Region("same point, narrower footprint", ((-inner, inner),), y, 1.0),)
    if y_new < a.y_new:
        raise ValueError(
            f"reading y_new = {y_new:g} m < y - dy = {a.y_new:g} m is impossible in a static "
            "scene: the cone after moving forward lies inside the first cone"
        )
    strips = ((-z, -z + a.shrink), (z - a.shrink, z))
    return (Region("edge in one of the two side strips", strips, y, 1.0),)
