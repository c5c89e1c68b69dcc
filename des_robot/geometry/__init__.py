"""Geometry and physics: worlds, robot kinematics, contact times and the sonar ring (no SimPy).

Worlds are shapely polygons indexed once (``world``, read from JSON by ``world_io``); the
robot's pose and its two motion primitives are closed-form (``kinematics``, on the model's
own :class:`~des_robot.core.robot.Body`); ``contact`` and
``sweep`` give exact first-contact times of a moving footprint; the ``sonar`` folder holds the
ring, its cone model and kernels. Nothing here knows about SimPy, clients or the server.
"""

from des_robot.core.robot import Body
from des_robot.errors import InvalidWorld
from des_robot.geometry.contact import first_contact, random_free_poses, swept
from des_robot.geometry.kinematics import (
    LABMATE,
    Motion,
    Pose,
    footprint,
    footprints,
    pose_at,
)
from des_robot.geometry.sonar import (
    Dropout,
    FiringSchedule,
    NoiseModel,
    ProportionalGaussian,
    Scan,
    SonarRing,
    SpecularMiss,
    cone_distances,
    noisy_ranges,
    ranges_reference,
)
from des_robot.geometry.world import Obstacle, World
from des_robot.geometry.world_io import known_worlds, load_world, world_from_dict

__all__ = [
    "LABMATE",
    "Body",
    "Dropout",
    "FiringSchedule",
    "InvalidWorld",
    "Motion",
    "NoiseModel",
    "Obstacle",
    "Pose",
    "ProportionalGaussian",
    "Scan",
    "SonarRing",
    "SpecularMiss",
    "World",
    "cone_distances",
    "first_contact",
    "footprint",
    "footprints",
    "known_worlds",
    "load_world",
    "noisy_ranges",
    "pose_at",
    "random_free_poses",
    "ranges_reference",
    "swept",
    "world_from_dict",
]
