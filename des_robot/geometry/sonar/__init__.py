"""The sonar ring: transducer layout, firing schedules, the cone model and its kernels, noise.

:class:`SonarRing` (``ring``) places the transducers and reads a whole ring at once through
the vectorised cone kernel (``cone``), compiled with Numba where it is installed
(``cone_jit``); ``reference`` is the slow, obvious shapely computation that both kernels are
tested against. ``firing`` says which transducers fire together and when; ``noise`` holds the
seeded noise models applied to a firing's readings.
"""

from des_robot.geometry.sonar.cone import cone_distances
from des_robot.geometry.sonar.firing import FiringSchedule
from des_robot.geometry.sonar.noise import (
    Dropout,
    NoiseModel,
    ProportionalGaussian,
    SpecularMiss,
    noisy_ranges,
)
from des_robot.geometry.sonar.reference import ranges_reference
from des_robot.geometry.sonar.ring import Scan, SonarRing

__all__ = [
    "Dropout",
    "FiringSchedule",
    "NoiseModel",
    "ProportionalGaussian",
    "Scan",
    "SonarRing",
    "SpecularMiss",
    "cone_distances",
    "noisy_ranges",
    "ranges_reference",
]
