"""What a request's readings say: the region holding the point, by the paper's case analysis.

The case (same reading, farther, nearer), its label and its probability come from the
tolerance analysis's own functions (``approach_regions``, ``sideways_regions``,
``rotation_regions``), applied to the frames the robot actually reached. The region itself is
then computed exactly for the simulated sonar, which returns the *radial* distance: the
point lies on the arc of radius ``y`` inside the cone, not on the flat footprint at depth
``y`` that the analysis assumes (its assumption 2). On a reading's arc a direction ``alpha``
off the axis is written as the lateral coordinate ``y tan(alpha)``, so the cone's edges are
at ``-z`` and ``+z`` exactly as in the analysis; flat and exact regions differ by at most
about 0.3 % of the range, and the trace keeps both.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from des_robot.analysis.tolerance import (
    SonarParams,
    approach_regions,
    max_rotation,
    rotation_regions,
    sideways_regions,
)
from des_robot.analysis.tolerance.regions import Interval, Region
from des_robot.geometry.kinematics import wrap_angle
from des_robot.studies.requests.frames import Frame, classify

__all__ = ["Claim", "Reading", "fuse", "split_strategy"]

_DELTA = 1e-3
"""Slack (m) when testing whether a point lies in a region (the arc is sampled finely)."""
_SAMPLES = 4001


@dataclass(frozen=True)
class Reading:
    """One reading taken for a request: where the transducer was and what it returned."""

    frame: Frame
    """The transducer's apex and axis when it fired."""
    y: float
    """The reading (m)."""
    transducer: int
    """Ring index of the transducer."""
    fired: float
    """Simulated time of the firing (s)."""


@dataclass(frozen=True)
class Claim:
    """Where the request says the point is: parts of one reading's arc.

    The intervals are lateral coordinates ``y tan(alpha)`` on the arc of reading ``source``
    (radius ``depth`` round its apex). ``flat`` is the tolerance analysis's own region (on
    the flat footprint), kept for comparison.
    """

    outcome: str
    """``"single"`` (one reading), ``"same"``, ``"farther"`` or ``"nearer"``."""
    label: str
    """The tolerance analysis's name for the region."""
    frame: Frame
    """Frame of the reading the region lies on."""
    depth: float
    """That reading's range (m)."""
    intervals: tuple[Interval, ...]
    """Lateral intervals (m) making up the region."""
    probability: float
    """Probability that the point lies in the region (the analysis's assumption 4)."""
    source: int
    """Index of the reading whose point the claim is about."""
    flat: Region | None = None
    """The analysis's region on the flat footprint (``None`` for a single reading)."""

    @property
    def width(self) -> float:
        """Total width of the intervals (m)."""
        return sum(hi - lo for lo, hi in self.intervals)

    @property
    def span(self) -> float:
        """Width from the first interval's start to the last one's end (m)."""
        return self.intervals[-1][1] - self.intervals[0][0]

    def _arc(self, lateral: float) -> tuple[float, float]:
        alpha = math.atan2(lateral, self.depth)
        return self.frame.to_world(self.depth * math.sin(alpha), self.depth * math.cos(alpha))

    def estimate(self) -> tuple[float, float]:
        """The estimated point: on the arc, in the middle of the region's span."""
        return self._arc(0.5 * (self.intervals[0][0] + self.intervals[-1][1]))

    def lateral(self, point: tuple[float, float]) -> float | None:
        """The lateral coordinate of a world point's direction (``None`` if behind the apex)."""
        lat, dep = self.frame.local(point)
        return None if dep <= 0.0 else self.depth * lat / dep

    def contains(self, point: tuple[float, float]) -> bool:
        """Whether the direction of ``point`` lies in the region (to within 1 mm)."""
        lat = self.lateral(point)
        return lat is not None and any(lo - _DELTA <= lat <= hi + _DELTA
                                       for lo, hi in self.intervals)

    def segments(self) -> list[list[float]]:
        """The intervals as world chords ``[x0, y0, x1, y1]`` of the arc."""
        return [[*self._arc(lo), *self._arc(hi)] for lo, hi in self.intervals]

    def as_dict(self) -> dict[str, Any]:
        """The claim's fields for the trace."""
        out: dict[str, Any] = {
            "outcome": self.outcome, "label": self.label, "frame": self.frame.as_list(),
            "depth": self.depth, "intervals": [list(iv) for iv in self.intervals],
            "segments": self.segments(), "width": self.width, "span": self.span,
            "probability": self.probability}
        if self.flat is not None:
            out["flat"] = {"frame": self.flat.frame, "depth": self.flat.depth,
                           "intervals": [list(iv) for iv in self.flat.intervals],
                           "width": self.flat.width}
        return out


def split_strategy(name: str) -> tuple[bool, str]:
    """``(starts with an approach, what follows)`` for a strategy name.

    Examples
    --------
    >>> split_strategy("approach"), split_strategy("approach+rotate"), split_strategy("neighbour")
    ((True, 'none'), (True, 'rotate'), (False, 'neighbour'))
    """
    if name in ("repeat", "approach"):
        return name == "approach", "none"
    head, _, tail = name.rpartition("+")
    return head == "approach", tail


def _in_cone(px: np.ndarray, py: np.ndarray, f: Frame, theta: float,
             within: float = math.inf) -> np.ndarray:
    """Which points lie in ``f``'s cone and closer than ``within`` to its apex."""
    dx, dy = px - f.x, py - f.y
    dist = np.hypot(dx, dy)
    ux, uy = f.u
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_off = (dx * ux + dy * uy) / dist
    return (cos_off >= math.cos(theta)) & (dist < within)


def _arc_intervals(r: Reading, theta: float, keep: Any) -> tuple[Interval, ...]:
    """Runs of the arc of ``r`` where ``keep(px, py)`` holds, as lateral intervals."""
    alpha = np.linspace(-theta, theta, _SAMPLES)
    (ux, uy), (rx, ry) = r.frame.u, r.frame.right
    ca, sa = np.cos(alpha), np.sin(alpha)
    px = r.frame.x + r.y * (ca * ux + sa * rx)
    py = r.frame.y + r.y * (ca * uy + sa * ry)
    mask = np.asarray(keep(px, py), dtype=bool)
    lat = r.y * np.tan(alpha)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return tuple((float(lat[s]), float(lat[e - 1])) for s, e in zip(edges[::2], edges[1::2],
                                                                     strict=True))


def _exact(outcome: str, readings: Sequence[Reading], a: int, b: int, theta: float,
           slack: float) -> tuple[int, tuple[Interval, ...]]:
    """The exact region of a two-reading outcome: ``(source reading, intervals)``."""
    ra, rb = readings[a], readings[b]
    if outcome == "same":  # where the point a saw can be if b saw it too
        return a, _arc_intervals(ra, theta, lambda x, y: _in_cone(x, y, rb.frame, theta))
    if outcome == "farther":  # b saw nothing in its cone nearer than y_b
        return a, _arc_intervals(ra, theta, lambda x, y: ~_in_cone(
            x, y, rb.frame, theta, rb.y + slack))
    # nearer: a saw nothing in its cone nearer than y_a, so b's point is elsewhere
    return b, _arc_intervals(rb, theta, lambda x, y: ~_in_cone(x, y, ra.frame, theta,
                                                               ra.y - slack))


def _single(readings: Sequence[Reading], i: int, params: SonarParams, outcome: str,
            label: str) -> Claim:
    r = readings[i]
    z = r.y * math.tan(params.theta)
    return Claim(outcome, label, r.frame, r.y, ((-z, z),), 1.0, i)


def _claim(region: Region, outcome: str, readings: Sequence[Reading], a: int, b: int,
           params: SonarParams, slack: float) -> Claim:
    source, intervals = _exact(outcome, readings, a, b, params.theta, slack)
    if not intervals:  # cannot happen for a consistent outcome; keep the analysis's region
        return Claim(outcome, region.label, readings[a].frame, region.depth, region.intervals,
                     region.probability, a, region)
    r = readings[source]
    return Claim(outcome, region.label, r.frame, r.y, intervals, region.probability, source,
                 region)


def _second(y_a: float, y_b: float, outcome: str, params: SonarParams) -> float | None:
    """The second reading as the analysis's functions must see it to take the same case."""
    if outcome == "same":
        return None
    bump = 1e-6 * max(1.0, y_a)
    y = max(y_b, y_a + bump) if outcome == "farther" else min(y_b, y_a - bump)
    return min(max(y, params.y_min), params.y_max)


def _edge_side(region: Region, readings: Sequence[Reading], side: Sequence[Reading],
               params: SonarParams, slack: float) -> Claim:
    """One strip after an approach's edge: the first arc outside every cone proved empty.

    The approach's reading proved its cone empty nearer than ``y_b``; each side-test reading
    ``t`` proved its turned cone empty nearer than ``y_t``. The first reading's point is on
    its arc, outside all of them: a turn towards the strip that holds it reads the point (or
    something nearer) and keeps that strip, a turn towards an empty strip reads past it and
    rules it out (the paper's "the side where the reading changes").
    """
    a, b, theta = readings[0], readings[1], params.theta

    def keep(px: np.ndarray, py: np.ndarray) -> np.ndarray:
        mask = ~_in_cone(px, py, b.frame, theta, b.y + slack)
        for t in side:
            mask &= ~_in_cone(px, py, t.frame, theta, t.y - slack)
        return mask

    intervals = _arc_intervals(a, theta, keep)
    if not intervals:  # inconsistent readings (noise, a moving scene): keep both strips
        return _claim(region, "farther", readings, 0, 1, params, slack)
    if intervals[-1][1] < 0.0:
        label, strips = "edge in the left strip", region.intervals[:1]
    elif intervals[0][0] > 0.0:
        label, strips = "edge in the right strip", region.intervals[-1:]
    else:
        label, strips = "edge in both side strips", region.intervals
    flat = Region(label, strips, region.depth, 1.0)
    return Claim("farther", label, a.frame, a.y, intervals, 1.0, 0, flat)


def fuse(strategy: str, readings: Sequence[Reading], params: SonarParams, *,
         slack: float = 0.005, side: Sequence[Reading] = ()) -> Claim:
    """The claim that a plan's readings support (paper, Section 4, case analyses).

    Parameters
    ----------
    strategy : str
        The plan's strategy.
    readings : sequence of Reading
        Every reading of the plan in order, the first one included.
    params : SonarParams
        The analysis's parameters (cone angle, ring radius).
    slack : float
        Allowance (m) when deciding that two readings see the same point.
    side : sequence of Reading
        The side test's readings, taken after an approach found an edge (turned left and
        right, :mod:`~des_robot.studies.requests.edge`); ``readings`` then holds the first
        reading and the approach's only.

    Returns
    -------
    Claim
        ``repeat``: the first reading's arc. An approach whose second reading sees the same
        point: the new, narrower arc (and then the tail's fusion, if any); seeing farther:
        the edge lies in one of the two side strips, or, with the side test's readings, in
        the part of one strip they leave (``"edge in the left strip"``, or the right).
        Two-reading tails: the overlap (same point, with the overlap's probability), or the
        strip holding the edge.
    """
    head, tail = split_strategy(strategy)
    theta = params.theta
    i = 0
    if head:
        a, b = readings[0], readings[1]
        outcome = classify(a.frame, a.y, b.frame, b.y, theta, slack=slack)
        if outcome == "nearer":
            return _single(readings, 1, params, "nearer",
                           "nearer than the first point can be: a new object, or noise")
        if outcome == "farther":
            dy = min(max(a.frame.local((b.frame.x, b.frame.y))[1], 1e-9), a.y - params.y_min)
            y_new = _second(a.y, b.y, "farther", params)
            assert y_new is not None
            region = approach_regions(params, a.y, dy, max(y_new, a.y - dy + 1e-6))[0]
            if side:
                return _edge_side(region, readings, side, params, slack)
            return _claim(region, "farther", readings, 0, 1, params, slack)
        i = 1
    if tail == "none":
        if head:
            return _single(readings, 1, params, "same", "same point, narrower footprint")
        return _single(readings, 0, params, "single", "one reading: the cone's footprint")
    a, b = readings[i], readings[i + 1]
    outcome = classify(a.frame, a.y, b.frame, b.y, theta, slack=slack)
    y_new = _second(a.y, b.y, outcome, params)
    if tail == "sideways":
        dx = a.frame.local((b.frame.x, b.frame.y))[0]
        regions = sideways_regions(params, a.y, dx, y_new)
    else:
        phi = wrap_angle(b.frame.axis - a.frame.axis)
        # the turn was planned just inside its limit; float sums must not push it across
        phi = math.copysign(min(abs(phi), max_rotation(params, a.y) * (1 - 1e-9)), phi)
        regions = rotation_regions(params, a.y, phi, y_new)
    return _claim(regions[0], outcome, readings, i, i + 1, params, slack)
