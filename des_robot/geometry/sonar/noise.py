"""Seeded sonar noise models: proportional Gaussian error, dropouts and specular misses.

A noise model is any object with ``apply(readings, scan, ring, rng) -> readings`` (the
:class:`NoiseModel` protocol). A model whose ``elementwise`` attribute is true perturbs each
reading from that reading alone; the simulator then computes only the firing group's ideal
readings (the others are ``nan`` in ``readings`` and ``scan``), which is much cheaper than a
full :class:`Scan`. Each model draws exactly ``ring.n`` numbers from ``rng`` per call,
whatever the readings are, so the same seed gives the same readings and one model's draws never
shift another's. :func:`noisy_ranges` scans, applies the models in order and clips the result to
``[y_min, y_max]``.

The ``apply`` methods are the reference implementation. A run's hot path
(:class:`~des_robot.runtime.plant.Plant`) applies :class:`ProportionalGaussian` and
:class:`Dropout` through :class:`FusedNoise` instead: the same draws (the same ``Generator``
methods called in the same order for the same number of values) and the same arithmetic,
operation for operation, inside the compiled sonar kernel, so the readings are equal to the
bit without numpy's per-call overhead on arrays of a handful of elements
(``tests/test_noise_fast.py`` holds them equal).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from des_robot.geometry.kinematics import Pose
from des_robot.geometry.sonar.cone_jit import NOISE_DROPOUT, NOISE_GAUSSIAN, noise_kernel
from des_robot.geometry.sonar.ring import Scan, SonarRing
from des_robot.geometry.world import World

__all__ = ["Dropout", "FusedNoise", "NoiseModel", "ProportionalGaussian", "SpecularMiss",
           "noisy_ranges"]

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

    def fused(self, rng: np.random.Generator) -> tuple[int, float, Callable[..., Any]]:
        """The compiled kernel's code and parameter for this model, and its sampler of ``rng``."""
        return NOISE_GAUSSIAN, self.k, rng.standard_normal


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

    def fused(self, rng: np.random.Generator) -> tuple[int, float, Callable[..., Any]]:
        """The compiled kernel's code and parameter for this model, and its sampler of ``rng``."""
        return NOISE_DROPOUT, self.p, rng.random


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


class FusedNoise:
    """Elementwise noise models applied inside the compiled sonar kernel, with the same draws.

    For each firing, in order, each model fills ``ring.n`` numbers from ``rng`` with the method
    its ``apply`` calls (``standard_normal``, ``random``; into a row of a kept buffer through
    the method's ``out=``, which fills the same values as a fresh array of that size); the
    kernel then computes the ideal readings and applies the models operation for operation as
    their ``apply`` does, and writes the clipped readings of the firing's transducers.
    Build one with :meth:`of`, which declines what it cannot apply to the bit.

    Parameters
    ----------
    models : sequence of ProportionalGaussian or Dropout
        The models, in the order they apply.
    n : int
        Transducers in the ring (numbers each model draws per firing).
    rng : numpy.random.Generator
        The generator the models draw from.

    Examples
    --------
    >>> import shapely
    >>> from des_robot.geometry.sonar.ring import SonarRing
    >>> room = World("room", shapely.box(-5.0, -5.0, 2.0, 5.0))
    >>> ring, models = SonarRing(), [ProportionalGaussian(0.01), Dropout(0.1)]
    >>> fast = FusedNoise.of(models, ring.n, np.random.default_rng(7))
    >>> if fast is not None:  # the compiled kernels are available
    ...     out = np.full(ring.n, ring.y_max)
    ...     fast.read_into(ring, room, [(Pose(0.0, 0.0), range(ring.n))], out)
    ...     ref = noisy_ranges(ring, room, Pose(0.0, 0.0), models, np.random.default_rng(7))
    ...     assert (out == ref).all()
    """

    def __init__(self, models: Sequence[ProportionalGaussian | Dropout], n: int,
                 rng: np.random.Generator) -> None:
        parts = [m.fused(rng) for m in models]
        self.models = tuple(models)
        self.n = n
        self.codes = np.array([c for c, _, _ in parts], dtype=np.intp)
        self.params = np.array([p for _, p, _ in parts], dtype=float)
        self._samplers = [s for _, _, s in parts]
        self._draws = np.empty((0, len(parts), n))
        self._fills: list[tuple[Callable[..., Any], _F]] = []
        """Per firing, per model, in the order of the draws: the sampler and its row."""

    @classmethod
    def of(cls, models: Sequence[NoiseModel], n: int, rng: np.random.Generator
           ) -> FusedNoise | None:
        """The fused models, or ``None`` where the reference path must apply them.

        ``None`` when there are no models, when one is not exactly a
        :class:`ProportionalGaussian` or a :class:`Dropout` (a subclass may change
        ``apply``), or when the compiled noise kernel is unavailable
        (:func:`~des_robot.geometry.sonar.cone_jit.noise_kernel`).
        """
        if not models or any(type(m) not in (ProportionalGaussian, Dropout) for m in models):
            return None
        if noise_kernel() is None:
            return None
        return cls([m for m in models if isinstance(m, (ProportionalGaussian, Dropout))], n, rng)

    def read_into(self, ring: SonarRing, world: World,
                  firings: Sequence[tuple[Pose, Sequence[int]]], out: _F) -> None:
        """Draw for each firing in order, then write the noisy readings into ``out``.

        The same numbers in ``out`` (at each firing's transducers, a later firing
        overwriting an earlier one) as applying the models' ``apply`` to each firing's
        readings in turn and clipping, and the same state of ``rng`` afterwards.
        """
        m = len(self._samplers)
        k = len(firings) * m
        if k > len(self._fills):
            self._draws = np.empty((len(firings), m, self.n))
            self._fills = [(self._samplers[j % m], self._draws[j // m, j % m])
                           for j in range(k)]
        for sample, values in self._fills[:k]:
            sample(out=values)
        ring.read_noisy_into(world, firings, self._draws, self.codes, self.params, out)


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
