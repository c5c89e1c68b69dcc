"""Geometry and physics: worlds, robot kinematics, contact times and the sonar ring (no SimPy)."""

from des_robot.geometry.cone import cone_distances
from des_robot.geometry.contact import first_contact, random_free_poses, swept
from des_robot.geometry.firing import FiringSchedule
from des_robot.geometry.kinematics import (
    LABMATE,
    Body,
    Motion,
    Pose,
    footprint,
    footprints,
    pose_at,
)
from des_robot.geometry.sonar import Scan, SonarRing
from des_robot.geometry.sonar_noise import (
    Dropout,
    NoiseModel,
    ProportionalGaussian,
    SpecularMiss,
    noisy_ranges,
)
from des_robot.geometry.sonar_reference import ranges_reference
from des_robot.geometry.world import InvalidWorld, Obstacle, World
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
