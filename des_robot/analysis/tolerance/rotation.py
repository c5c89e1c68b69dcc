"""Tolerance gained by rotating the robot about its centre and reading again (Figure 10)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from des_robot.analysis.tolerance.formulas import (
    ATOL,
    check_reading,
    footprint,
    measurement_time,
)
from des_robot.analysis.tolerance.params import SonarParams
from des_robot.analysis.tolerance.regions import (
    FARTHER,
    NEARER,
    Interval,
    Region,
    difference,
    intersection,
    pair_regions,
    span,
)

__all__ = [
    "Rotation",
    "max_rotation",
    "overlap_start",
    "overlap_start_printed",
    "overlap_start_small_angle",
    "rotate",
    "rotation_footprints",
    "rotation_regions",
]


def _check_angle(params: SonarParams, phi: float) -> float:
    """Return ``|phi|`` if ``0 < |phi| < 2 theta`` and the rotated cone still meets the line."""
    if phi == 0.0 or not math.isfinite(phi):
        raise ValueError(f"rotation phi must be a non-zero angle, got {phi!r}")
    a = abs(phi)
    if a >= 2.0 * params.theta:
        raise ValueError(
            f"rotation |phi| = {math.degrees(a):g} degrees is beyond its limit "
            f"2*theta = {math.degrees(2.0 * params.theta):g} degrees: the cones never overlap"
        )
    if a + params.theta >= math.pi / 2:
        raise ValueError(
            f"rotation |phi| = {math.degrees(a):g} degrees is beyond its limit "
            f"90 - theta = {90.0 - params.theta_deg:g} degrees: the rotated footprint is unbounded"
        )
    return a


def overlap_start(params: SonarParams, phi: float) -> float:
    """Exact range ``d_o`` at which the cones before and after a rotation ``phi`` overlap.

    ``d_o = r cos(theta) sin(|phi|/2) / sin(theta - |phi|/2)``, measured along the first
    sensor's axis from the sensor: where the two inner cone edges cross (on the bisector).

    Raises
    ------
    ValueError
        If ``phi == 0`` or ``|phi| >= 2 theta`` (the limit is named).

    Examples
    --------
    >>> round(overlap_start(SonarParams(), math.radians(15)), 4)
    0.6296
    """
    a = _check_angle(params, phi)
    return params.r * math.cos(params.theta) * math.sin(a / 2) / math.sin(params.theta - a / 2)


def overlap_start_small_angle(params: SonarParams, phi: float) -> float:
    """Small-angle form of :func:`overlap_start`: ``d_o ~ r |phi| / (2 tan(theta))``.

    Examples
    --------
    >>> round(overlap_start_small_angle(SonarParams(), math.radians(1)), 4)
    0.0135
    """
    a = _check_angle(params, phi)
    return params.r * a / (2.0 * math.tan(params.theta))


def overlap_start_printed(params: SonarParams, phi: float) -> float:
    """The paper's printed ``d_o = r [sin(phi) tan(phi + pi/2 - theta) + cos(phi) - 1]``.

    Kept for comparison only: it is the range at which the second cone's edge crosses the
    first cone's *axis*, not its edge, so it is about twice the true :func:`overlap_start`
    for small angles and negative for ``phi > theta``.

    Examples
    --------
    >>> p = SonarParams()
    >>> phi = math.radians(0.1)
    >>> round(overlap_start_printed(p, phi) / overlap_start(p, phi), 1)
    2.0
    >>> overlap_start_printed(p, math.radians(15)) < 0
    True
    """
    a = abs(phi)
    return params.r * (math.sin(a) * math.tan(a + math.pi / 2 - params.theta) + math.cos(a) - 1)


def max_rotation(params: SonarParams, y: float) -> float:
    """Largest ``|phi|`` keeping a reading ``y`` beyond the overlap start (``y > d_o``).

    Solving ``d_o(phi) = y`` gives ``phi_max = 2 atan(y tan(theta) / (r + y))``, which tends
    to ``2 theta`` as ``y`` grows.

    Examples
    --------
    >>> round(math.degrees(max_rotation(SonarParams(), 2.0)), 3)
    19.188
    """
    y = check_reading(params, y)
    return 2.0 * math.atan(y * math.tan(params.theta) / (params.r + y))


def rotation_footprints(params: SonarParams, y: float, phi: float) -> tuple[Interval, Interval]:
    """Footprints at depth ``y`` of the first sensor and of the sensor rotated by ``phi``.

    The frame is the first sensor's: sensor at the origin looking along +y, rotation centre
    at ``(0, -r)``, ``phi > 0`` counter-clockwise (to the left, towards -x). The second
    interval is the rotated cone cut by the line at depth ``y`` (exact, not small-angle).

    Examples
    --------
    >>> (a, b), (c, d) = rotation_footprints(SonarParams(), 2.0, math.radians(10))
    >>> round(a, 3), round(b, 3), round(c, 3), round(d, 3)
    (-0.389, 0.389, -0.822, -0.017)
    """
    _check_angle(params, phi)
    y = check_reading(params, y)
    sx = -params.r * math.sin(phi)
    depth = y + params.r * (1.0 - math.cos(phi))
    lo = sx - depth * math.tan(phi + params.theta)
    hi = sx - depth * math.tan(phi - params.theta)
    return footprint(params, y), (lo, hi)


def _check_rotation(params: SonarParams, y: float, phi: float) -> float:
    """Raise unless the footprints of a rotation ``phi`` overlap at range ``y``; return d_o."""
    d_o = overlap_start(params, phi)
    limit = max_rotation(params, y)
    if abs(phi) >= limit:
        raise ValueError(
            f"rotation |phi| = {math.degrees(abs(phi)):g} degrees is beyond its limit "
            f"2*atan(y*tan(theta)/(r+y)) = {math.degrees(limit):g} degrees for reading "
            f"y = {y:g} m: the overlap starts at d_o = {d_o:g} m"
        )
    return d_o


@dataclass(frozen=True)
class Rotation:
    """Rotating the robot by ``phi`` about its centre and reading again (Figure 10)."""

    y: float
    """First reading (m)."""
    phi: float
    """Signed rotation (rad), positive counter-clockwise."""
    d_o: float
    """Range at which the two cones start to overlap (m)."""
    overlap: float
    """Width of the overlap of the two footprints at depth ``y`` (m)."""
    union: float
    """Width of the union of the two footprints at depth ``y`` (m)."""
    probability: float
    """``overlap / union``: chance the point is in the overlap, if uniform over the union."""
    move_time: float
    """The paper's ``|phi| / w_r + t_d`` (s)."""
    time: float
    """``move_time + t_m``: the turn plus the second reading (s)."""


def rotate(params: SonarParams, y: float, phi: float) -> Rotation:
    """Overlap, probability and time of reading again after rotating by ``phi``.

    Parameters
    ----------
    params : SonarParams
        Sensor and robot parameters (``r`` is the sensor's distance from the centre).
    y : float
        First reading, in m.
    phi : float
        Rotation about the robot centre in rad, positive counter-clockwise.

    Returns
    -------
    Rotation
        ``d_o``, overlap and union widths at depth ``y``, the overlap's probability, times.

    Raises
    ------
    ValueError
        If the rotation is beyond its limit: ``|phi| >= 2 theta`` or ``y <= d_o``.

    Examples
    --------
    >>> rot = rotate(SonarParams(), 2.0, math.radians(10))
    >>> round(rot.overlap, 3), round(rot.probability, 3), round(rot.time, 3)
    (0.372, 0.307, 0.461)
    """
    d_o = _check_rotation(params, y, phi)
    f1, f2 = rotation_footprints(params, y, phi)
    common = intersection(f1, f2)
    assert common is not None  # guaranteed by y > d_o
    union = span(f1, f2)
    overlap, total = common[1] - common[0], union[1] - union[0]
    move_time = abs(phi) / params.w_r + params.t_d
    return Rotation(
        y=float(y),
        phi=phi,
        d_o=d_o,
        overlap=overlap,
        union=total,
        probability=overlap / total,
        move_time=move_time,
        time=move_time + measurement_time(params),
    )


def rotation_regions(
    params: SonarParams, y: float, phi: float, y_new: float | None = None
) -> tuple[Region, ...]:
    """Tolerance regions after a rotation ``phi`` and a second reading ``y_new``.

    The case analysis of the sideways move, on the exact rotated footprints: same reading
    -> overlap / rest of the union at depth ``y`` (first frame); ``y_new > y`` -> the part of
    the first footprint the rotated cone left; ``y_new < y`` -> the part of the rotated
    footprint at its depth ``y_new`` that the first cone did not cover (second frame).

    Parameters
    ----------
    params : SonarParams
        Sensor and robot parameters.
    y, phi : float
        First reading (m) and rotation (rad), see :func:`rotate`.
    y_new : float, optional
        Second reading in m; ``None`` means the same as ``y``.

    Returns
    -------
    tuple of Region
        Two regions for the same reading, else one with probability 1.

    Examples
    --------
    >>> regs = rotation_regions(SonarParams(), 2.0, math.radians(10))
    >>> [(r.label, round(r.probability, 3)) for r in regs]
    [('same reading, in overlap', 0.307), ('same reading, outside overlap', 0.693)]
    """
    rotate(params, y, phi)
    f1, f2 = rotation_footprints(params, y, phi)
    if y_new is None or abs(y_new - y) <= ATOL * max(1.0, y):
        return pair_regions(f1, f2, float(y))
    y_new = check_reading(params, y_new, "y_new")
    if y_new > y:
        return (Region(FARTHER, difference(f1, f2), float(y), 1.0),)
    # Seen from the second pose, the first pose is a rotation by -phi.
    own, other = rotation_footprints(params, y_new, -phi)
    return (Region(NEARER, difference(own, other), y_new, 1.0, "second"),)
