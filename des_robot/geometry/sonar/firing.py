"""Sonar firing schedules: which transducers fire together, in what order, and when."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from des_robot.geometry.sonar.ring import SonarRing

__all__ = ["FiringSchedule"]

_F = NDArray[np.float64]


@dataclass(frozen=True)
class FiringSchedule:
    """Which transducers fire together and in what order.

    The ring is split into ``n_groups`` interleaved groups: group ``g`` holds transducers
    ``g, g + n_groups, g + 2 n_groups, ...``. With the default 24 transducers and 4 groups, each
    group is 6 transducers 60 degrees apart (three cone widths, so simultaneous beams do not
    overlap). Groups fire one after another in ``order`` (default ``0, 1, ..., n_groups - 1``),
    each firing lasting ``t_m = 2 y_max / v_s`` (the paper's maximum measurement time), so a
    full cycle takes ``n_groups * t_m``.

    Raises
    ------
    ValueError
        If ``n_groups`` does not divide ``n``, ``order`` is not a permutation of the groups, or
        ``y_max`` or ``v_s`` is not positive.

    Examples
    --------
    >>> fs = FiringSchedule()
    >>> fs.groups[1], round(fs.t_m * 1000, 3), round(fs.cycle, 4)
    ((1, 5, 9, 13, 17, 21), 62.391, 0.2496)
    >>> fs.fire_times(10.0)[:5].round(4).tolist()
    [10.0, 10.0624, 10.1248, 10.1872, 10.0]
    """

    n: int = 24
    """Number of transducers."""
    n_groups: int = 4
    """Number of groups fired one after another."""
    y_max: float = 10.7
    """Longest measurable distance (m); sets the listening time."""
    v_s: float = 343.0
    """Speed of sound (m/s)."""
    order: tuple[int, ...] | None = None
    """Order in which the groups fire (default ascending)."""

    def __post_init__(self) -> None:
        if self.n < 1 or self.n_groups < 1 or self.n % self.n_groups:
            raise ValueError(f"FiringSchedule.n_groups must be >= 1 and divide n={self.n}, "
                             f"got n_groups={self.n_groups}")
        if self.order is not None and sorted(self.order) != list(range(self.n_groups)):
            raise ValueError(f"FiringSchedule.order must be a permutation of "
                             f"0..{self.n_groups - 1}, got {self.order!r}")
        if not (self.y_max > 0 and self.v_s > 0):
            raise ValueError(f"FiringSchedule needs y_max > 0 and v_s > 0, got "
                             f"y_max={self.y_max!r}, v_s={self.v_s!r}")

    @classmethod
    def for_ring(cls, ring: SonarRing, n_groups: int = 4, v_s: float = 343.0) -> FiringSchedule:
        """Return the schedule for ``ring`` (its ``n`` and ``y_max``)."""
        return cls(n=ring.n, n_groups=n_groups, y_max=ring.y_max, v_s=v_s)

    @property
    def t_m(self) -> float:
        """Duration of one firing (s): the round trip to ``y_max``, ``2 y_max / v_s``."""
        return 2 * self.y_max / self.v_s

    @property
    def cycle(self) -> float:
        """Duration of a full ring cycle (s): ``n_groups * t_m``."""
        return self.n_groups * self.t_m

    @property
    def groups(self) -> tuple[tuple[int, ...], ...]:
        """Transducer indices of each group, in firing order."""
        order = self.order if self.order is not None else range(self.n_groups)
        return tuple(tuple(range(g, self.n, self.n_groups)) for g in order)

    def fire_times(self, t0: float = 0.0) -> _F:
        """Return the firing time of each transducer (s) for a cycle starting at ``t0``, (n,)."""
        times = np.empty(self.n)
        for slot, group in enumerate(self.groups):
            times[list(group)] = t0 + slot * self.t_m
        return times
