"""Interpretations T: R -> E: band abstractions of raw readings (close/far), with hysteresis."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

from des_robot.errors import DeclarationError

__all__ = ["Band", "BandTracker", "Bands"]


@dataclass(frozen=True)
class Band:
    """A half-open interval ``[low, high)`` of readings that maps to one event label.

    Parameters
    ----------
    label : str
        The event label of the readings in the band (``"close"``, ``"far"``).
    low, high : float
        The band's limits (m), ``low < high``; checked by :class:`Bands`.

    Examples
    --------
    >>> Band("close", 0.15, 0.9)
    Band(label='close', low=0.15, high=0.9)
    """

    label: str
    low: float
    high: float


class Bands:
    """Threshold bands over a sensor range: the interpretation T as ordered intervals.

    The bands must be ordered, must not overlap and must cover ``range`` exactly (each
    band's ``high`` is the next band's ``low``). A reading maps to the band containing it;
    the last band includes its upper end.

    Parameters
    ----------
    name : str
        Name of the interpretation.
    bands : sequence of Band or (label, low, high)
        The bands, low to high.
    range : (float, float)
        The sensor's range ``[y_min, y_max]`` in metres.
    hysteresis : float
        Width (metres) a reading must pass beyond a boundary before a tracker changes its
        label; 0 disables it. Must be smaller than half of every band.

    Raises
    ------
    DeclarationError
        Listing every problem: bands out of order, overlapping or leaving a gap, not
        covering ``range``, repeated labels, a hysteresis too wide.

    Examples
    --------
    >>> t = Bands("distance", [("c", 0.15, 0.9), ("f", 0.9, 10.7)], range=(0.15, 10.7))
    >>> t.classify(0.5), t.classify(3.0)
    ('c', 'f')
    """

    def __init__(self, name: str, bands: Sequence[Band | tuple[str, float, float]], *,
                 range: tuple[float, float], hysteresis: float = 0.0) -> None:
        self.name = name
        """Name of the interpretation."""
        problems: list[str] = []
        items: list[Band] = []
        for b in bands:
            if isinstance(b, tuple) and len(b) == 3:
                b = Band(*b)
            if not isinstance(b, Band):
                problems.append(f"a band must be Band(label, low, high), got {b!r}")
                continue
            if not (isinstance(b.low, (int, float)) and isinstance(b.high, (int, float))):
                problems.append(f"band {b.label!r}: limits must be numbers")
                continue
            if not b.low < b.high:
                problems.append(f"band {b.label!r}: low {b.low} must be below high {b.high}")
            items.append(b)
        labels = [b.label for b in items]
        if len(set(labels)) != len(labels):
            problems.append(f"band labels repeat: {labels!r}")
        lo, hi = range
        if not lo < hi:
            problems.append(f"range {range!r}: low must be below high")
        for a, b in itertools.pairwise(items):
            if b.low < a.high:
                problems.append(f"bands {a.label!r} [{a.low}, {a.high}) and {b.label!r} "
                                f"[{b.low}, {b.high}) overlap")
            elif b.low > a.high:
                problems.append(f"gap between bands {a.label!r} and {b.label!r}: "
                                f"[{a.high}, {b.low}) is not covered")
        if items and not math.isclose(items[0].low, lo):
            problems.append(f"first band {items[0].label!r} starts at {items[0].low}, "
                            f"not at the range's low end {lo}")
        if items and not math.isclose(items[-1].high, hi):
            problems.append(f"last band {items[-1].label!r} ends at {items[-1].high}, "
                            f"not at the range's high end {hi}")
        if not items:
            problems.append("no bands declared")
        if hysteresis < 0:
            problems.append(f"hysteresis must be >= 0, got {hysteresis}")
        elif any(hysteresis * 2 >= b.high - b.low for b in items):
            problems.append(f"hysteresis {hysteresis} must be below half of every band's width")
        if problems:
            raise DeclarationError(problems, subject=name)
        self.bands: tuple[Band, ...] = tuple(items)
        """The bands, low to high."""
        self.range = (float(lo), float(hi))
        """The covered range of readings."""
        self.hysteresis = float(hysteresis)
        """Hysteresis width in metres."""

    @property
    def labels(self) -> tuple[str, ...]:
        """The event labels, low to high: the domain of the interpretation."""
        return tuple(b.label for b in self.bands)

    def classify(self, reading: float) -> str:
        """The label of ``reading`` (no memory); readings are clipped into the range.

        Parameters
        ----------
        reading : float
            A raw reading (m).

        Returns
        -------
        str
            The label of the band holding it; the last band includes its upper end.

        Examples
        --------
        >>> t = Bands("d", [("c", 0.15, 0.9), ("f", 0.9, 10.7)], range=(0.15, 10.7))
        >>> t.classify(0.0), t.classify(0.9), t.classify(99.0)
        ('c', 'f', 'f')
        """
        x = min(max(reading, self.range[0]), self.range[1])
        for b in self.bands:
            if x < b.high:
                return b.label
        return self.bands[-1].label

    def tracker(self) -> BandTracker:
        """A stateful classifier applying the hysteresis."""
        return BandTracker(self)

    def __repr__(self) -> str:
        parts = ", ".join(f"{b.label}: [{b.low:g}, {b.high:g})" for b in self.bands)
        return f"Bands({self.name!r}, {parts}, hysteresis={self.hysteresis:g})"


class BandTracker:
    """Remembers the last label and changes it only once a reading is clearly past a boundary.

    Made by :meth:`Bands.tracker`.

    Parameters
    ----------
    bands : Bands
        The interpretation, with its hysteresis width.

    Examples
    --------
    >>> t = Bands("d", [("c", 0.15, 0.9), ("f", 0.9, 10.7)], range=(0.15, 10.7),
    ...           hysteresis=0.1)
    >>> tr = t.tracker()
    >>> [tr.update(r) for r in (0.5, 0.95, 1.05, 0.85, 0.75)]
    ['c', 'c', 'f', 'f', 'c']
    """

    def __init__(self, bands: Bands) -> None:
        self.bands = bands
        """The interpretation applied."""
        self.label: str | None = None
        """The current label (``None`` before the first reading)."""

    def update(self, reading: float) -> str:
        """Feed one reading, return the (possibly unchanged) label.

        Parameters
        ----------
        reading : float
            A raw reading (m).

        Returns
        -------
        str
            The band's label, kept while the reading stays within the hysteresis width of
            the current band.
        """
        new = self.bands.classify(reading)
        h = self.bands.hysteresis
        if self.label is None or h == 0.0 or new == self.label:
            self.label = new
            return new
        cur = next(b for b in self.bands.bands if b.label == self.label)
        if cur.low - h <= reading < cur.high + h:
            return self.label
        self.label = new
        return new
