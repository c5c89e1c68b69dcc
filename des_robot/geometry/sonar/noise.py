"""Seeded sonar noise models: proportional Gaussian error, dropouts and specular misses.

A noise model is any object with ``apply(readings, scan, ring, rng) -> readings`` (the
:class:`NoiseModel` protocol). A model whose ``elementwise`` attribute is true perturbs each
reading from that reading alone; the simulator then computes only the firing group's ideal
readings (the others are ``nan`` in ``readings`` and ``scan``), which is much cheaper than a
full :class:`Scan`. Each model draws exactly ``ring.n`` numbers from ``rng`` per call,
whatever the readings are, so the same seed gives the same readings and one model's draws never
shift another's. :func:`noisy_ranges` scans, applies the models in order and clips the result to
``[y_min, y_max]``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from des_robot.geometry.kinematics import Pose
from des_robot.geometry.sonar.ring import Scan, SonarRing
from des_robot.geometry.world import World

__all__ = ["Dropout", "NoiseModel", "ProportionalGaussian", "SpecularMiss", "noisy_ranges"]

_F = NDArray[np.float64]


@runtime_checkable
class NoiseModel(Protocol):
    """Anything that perturbs a ring's readings using a numpy ``Generator``."""

    def apply(
        self, readings: _F, scan: Scan, ring: SonarRing, rng: np.random.Generator
    ) -> _F:  # pragma: no cover - protocol
        """Return perturbed readings (n,) given the ideal ``scan``; must draw from ``rng`` only."""
        ...


def _probability(owner: str, p: float) -> None:
    if not 0 <= p <= 1:
        raise ValueError(f"{owner}.p must be in [0, 1], got {p!r}")


@dataclass(frozen=True)
class ProportionalGaussian:
    """Gaussian error with standard deviation ``k * range`` (``k`` = 0.01 is 1 % of the range).

    Raises
    ------
    ValueError
        If ``k`` is negative.
    """

    k: float = 0.01
    """Relative standard deviation."""
    elementwise: ClassVar[bool] = True
    """Each reading's error depends on that reading alone (not on the scan's geometry)."""

    def __post_init__(self) -> None:
        if not 0 <= self.k < math.inf:
            raise ValueError(f"ProportionalGaussian.k must be >= 0, got {self.k!r}")

    def apply(self, readings: _F, scan: Scan, ring: SonarRing, rng: np.random.Generator) -> _F:
        """Add ``N(0, (k * reading)^2)`` to each reading."""
        return readings + self.k * readings * rng.standard_normal(ring.n)


@dataclass(frozen=True)
class Dropout:
    """Each reading is lost (reads ``y_max``, no echo) with probability ``p``.

    Raises
    ------
    ValueError
        If ``p`` is outside [0, 1].
    """

    p: float = 0.01
    """Probability that a reading is lost."""
    elementwise: ClassVar[bool] = True
    """Each reading's loss depends on nothing else (not on the scan's geometry)."""

    def __post_init__(self) -> None:
        _probability("Dropout", self.p)

    def apply(self, readings: _F, scan: Scan, ring: SonarRing, rng: np.random.Generator) -> _F:
        """Replace each reading by ``y_max`` with probability ``p``."""
        return np.where(rng.random(ring.n) < self.p, ring.y_max, readings)


@dataclass(frozen=True)
class SpecularMiss:
    """Specular miss: beyond ``max_incidence`` a reading is ``y_max`` with probability ``p``.

    A beam meeting a surface too obliquely is reflected away and no echo returns.

    The incidence is the angle between the ray from the transducer to the hit point and the
    surface normal (:attr:`Scan.incidence`): 0 when the surface's perpendicular foot is in the
    cone, growing as the surface turns away.

    Raises
    ------
    ValueError
        If ``p`` is outside [0, 1] or ``max_incidence`` outside [0, 90] degrees.
    """

    max_incidence: float = math.radians(30.0)
    """Largest incidence angle (rad) that still returns an echo."""
    p: float = 1.0
    """Probability of a miss when the incidence is beyond ``max_incidence``."""

    def __post_init__(self) -> None:
        _probability("SpecularMiss", self.p)
        if not 0 <= self.max_incidence <= math.pi / 2:
            raise ValueError(f"SpecularMiss.max_incidence must be in [0, 90] degrees, got "
                             f"{math.degrees(self.max_incidence):g} degrees")

    def apply(self, readings: _F, scan: Scan, ring: SonarRing, rng: np.random.Generator) -> _F:
        """Replace oblique hits by ``y_max`` with probability ``p``."""
        with np.errstate(invalid="ignore"):
            oblique = scan.incidence > self.max_incidence  # nan (no hit) compares False
        return np.where(oblique & (rng.random(ring.n) < self.p), ring.y_max, readings)


def noisy_ranges(
    ring: SonarRing,
    world: World,
    pose: Pose,
    models: Sequence[NoiseModel],
    rng: np.random.Generator,
) -> _F:
    """Return the ring's readings at ``pose`` with ``models`` applied in order, then clipped.

    Parameters
    ----------
    ring : SonarRing
        The sonar ring.
    world : World
        The world scanned.
    pose : Pose
        Robot pose.
    models : sequence of NoiseModel
        Noise models, applied in order.
    rng : numpy.random.Generator
        Source of randomness (seed it for reproducible readings).

    Returns
    -------
    ndarray, shape (n,)
        Noisy readings in ``[y_min, y_max]``.

    Raises
    ------
    TypeError
        If ``rng`` is not a numpy ``Generator`` or a model has no ``apply`` method.

    Examples
    --------
    >>> import shapely
    >>> room = World("room", shapely.box(-5.0, -5.0, 2.0, 5.0))
    >>> noise = [ProportionalGaussian(0.01), Dropout(0.1)]
    >>> a = noisy_ranges(SonarRing(), room, Pose(0.0, 0.0), noise, np.random.default_rng(7))
    >>> b = noisy_ranges(SonarRing(), room, Pose(0.0, 0.0), noise, np.random.default_rng(7))
    >>> bool((a == b).all())
    True
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    for model in models:
        if not isinstance(model, NoiseModel):
            raise TypeError(f"noise model {model!r} has no apply(readings, scan, ring, rng)")
    scan = ring.scan(world, pose)
    readings = scan.ranges.copy()
    for model in models:
        readings = model.apply(readings, scan, ring, rng)
    return ring.clip(readings)
