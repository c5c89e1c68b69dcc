"""Tolerance gained by combining a reading with a neighbour's on a ring of sensors (Sec. 4.2).

The paper's ring is even: every pair of neighbours is ``2 pi / N`` apart on a circle of
radius ``r`` (:func:`ring`). A declared ring need not be: :func:`ring_pairs` takes every
transducer's pose (``SonarRing.mounts``: ``(x, y, heading)`` in the robot's frame) and applies
the same formulas to each pair of neighbouring axes with that pair's own angle.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

from des_robot.analysis.tolerance.formulas import half_width, measurement_time
from des_robot.analysis.tolerance.params import SonarParams
from des_robot.analysis.tolerance.rotation import rotate

__all__ = ["Pair", "Ring", "min_ring_sensors", "neighbour", "ring", "ring_pairs"]


def min_ring_sensors(params: SonarParams) -> int:
    """Fewest equally spaced sensors whose neighbours' cones overlap: ``2 pi / N < 2 theta``.

    Examples
    --------
    >>> min_ring_sensors(SonarParams())
    17
    """
    return math.floor(math.pi / params.theta) + 1


@dataclass(frozen=True)
class Ring:
    """Combining a reading with its neighbour's on a ring of ``n_sensors`` (Section 4.2)."""

    n_sensors: int
    """Number of sensors on the ring."""
    phi: float
    """Angle between the two neighbours' axes, ``2 pi / n_sensors`` on an even ring (rad)."""
    d_o: float
    """Range at which neighbouring cones start to overlap (m)."""
    width_single: float
    """Width ``2 y tan(theta)`` of one sensor's region (m)."""
    overlap: float
    """Width of the overlap of the neighbours' footprints at depth ``y`` (m)."""
    probability: float
    """``overlap / union``: chance the point is in the overlap, if uniform over the union."""
    time: float
    """``2 t_m + t_d``: the two readings (fired one after the other) and the fusion (s)."""

    @property
    def gain(self) -> float:
        """How much narrower the overlap is than one sensor's region, in m."""
        return self.width_single - self.overlap


def ring(params: SonarParams, y: float, n_sensors: int) -> Ring:
    """Tolerance gained by combining a reading ``y`` with the neighbouring sensor's.

    Parameters
    ----------
    params : SonarParams
        Sensor and robot parameters (``r`` is the ring radius).
    y : float
        The reading, in m; it must exceed the overlap start ``d_o``.
    n_sensors : int
        Number of equally spaced sensors on the ring.

    Returns
    -------
    Ring
        Angle, ``d_o``, one sensor's width, the neighbours' overlap, its probability, time.

    Raises
    ------
    ValueError
        If ``2 pi / n_sensors >= 2 theta`` or ``y <= d_o`` (each limit is named).

    Examples
    --------
    >>> g = ring(SonarParams(), 2.0, 24)
    >>> round(math.degrees(g.phi), 1), round(g.d_o, 4), round(g.overlap, 3), round(g.gain, 3)
    (15.0, 0.6296, 0.171, 0.607)
    """
    if isinstance(n_sensors, bool) or not isinstance(n_sensors, int) or n_sensors < 2:
        raise ValueError(f"n_sensors must be an integer >= 2, got {n_sensors!r}")
    phi = 2.0 * math.pi / n_sensors
    if phi >= 2.0 * params.theta:
        raise ValueError(
            f"a ring of {n_sensors} sensors has phi = 360/N = {math.degrees(phi):g} degrees, "
            f"beyond the limit 2*theta = {math.degrees(2 * params.theta):g} degrees: "
            f"neighbouring cones never overlap (need N >= {min_ring_sensors(params)})"
        )
    return neighbour(params, y, phi, n_sensors)


def neighbour(params: SonarParams, y: float, phi: float, n_sensors: int = 2) -> Ring:
    """Tolerance gained by combining ``y`` with a neighbour whose axis is ``phi`` away.

    The neighbour sits, as the paper's ring has it, on the same circle of radius
    ``params.r`` about the robot's centre, its axis turned by ``phi``: the geometry of a
    rotation by ``phi`` (:func:`~des_robot.analysis.tolerance.rotation.rotate`), read by a
    second transducer instead of after a turn.

    Raises
    ------
    ValueError
        If ``phi >= 2 theta`` (the cones never overlap) or ``y <= d_o``.

    Examples
    --------
    >>> g = neighbour(SonarParams(), 2.0, math.radians(15), 24)
    >>> g == ring(SonarParams(), 2.0, 24)
    True
    """
    rot = rotate(params, y, phi)
    return Ring(
        n_sensors=n_sensors,
        phi=abs(phi),
        d_o=rot.d_o,
        width_single=2.0 * half_width(params, y),
        overlap=rot.overlap,
        probability=rot.probability,
        time=2.0 * measurement_time(params) + params.t_d,
    )


@dataclass(frozen=True)
class Pair:
    """One pair of neighbouring transducers of a declared ring, and what combining gives."""

    first: int
    """Index of the transducer whose axis comes first, counter-clockwise."""
    second: int
    """Index of its counter-clockwise neighbour."""
    phi: float
    """Angle from the first's axis to the second's, counter-clockwise, in (0, 2 pi] (rad)."""
    r: float
    """Radius the formulas take for the pair: the mean distance of the two transducers from
    the robot's centre (m); the mount radius on a ring of radial transducers."""
    result: Ring | None
    """The figures of combining the two readings, or ``None`` where they do not combine."""
    reason: str = ""
    """Why they do not combine (empty when they do)."""


def ring_pairs(params: SonarParams, y: float,
               mounts: Sequence[tuple[float, float, float]]) -> list[Pair]:
    """Every pair of neighbouring axes of a declared ring, each with its own angle.

    The transducers are ordered by their axes' headings (counter-clockwise, from straight
    behind on the right round to straight behind on the left); each is paired with the next,
    the last with the first. Each pair gets the paper's even-ring figures
    (:func:`neighbour`) with its own angle ``phi`` and, as radius, the mean distance of its
    two transducers from the centre: exact for radial transducers on one circle (every even
    ring, and an uneven one declared with ``angles``); for transducers off the mount circle
    or not pointing radially (declared poses) an approximation that keeps the angle between
    the axes and ignores how far each axis passes from the centre (``docs/tolerance.md``).

    Parameters
    ----------
    params : SonarParams
        The sensor and robot parameters (``params.r`` is not used: each pair has its own).
    y : float
        The reading (m).
    mounts : sequence of (x, y, heading)
        Every transducer's pose in the robot's frame (``SonarRing.mounts``).

    Returns
    -------
    list of Pair
        In the order of the axes, counter-clockwise.

    Examples
    --------
    >>> fan = [(0.3 * math.cos(a), 0.3 * math.sin(a), a)
    ...        for a in map(math.radians, (-30, -10, 10, 30, 180))]
    >>> pairs = ring_pairs(SonarParams(theta=math.radians(12.5)), 2.0, fan)
    >>> [(p.first, p.second, round(math.degrees(p.phi)), p.result is not None) for p in pairs]
    ... # doctest: +NORMALIZE_WHITESPACE
    [(0, 1, 20, True), (1, 2, 20, True), (2, 3, 20, True), (3, 4, 150, False),
     (4, 0, 150, False)]
    """
    if len(mounts) < 2:
        raise ValueError(f"a ring needs two transducers or more to pair neighbours, got "
                         f"{len(mounts)}")
    order = sorted(range(len(mounts)),
                   key=lambda i: (math.remainder(mounts[i][2], 2 * math.pi), i))
    out = []
    for k, i in enumerate(order):
        j = order[(k + 1) % len(order)]
        phi = (mounts[j][2] - mounts[i][2]) % (2 * math.pi) or 2 * math.pi
        r = 0.5 * (math.hypot(mounts[i][0], mounts[i][1]) + math.hypot(mounts[j][0],
                                                                        mounts[j][1]))
        result, reason = None, ""
        if phi >= 2.0 * params.theta:
            reason = "the cones never overlap (phi >= 2 theta)"
        else:
            try:
                result = neighbour(dataclasses.replace(params, r=r), y, phi, len(mounts))
            except ValueError as exc:
                reason = str(exc)
        out.append(Pair(i, j, phi, r, result, reason))
    return out
