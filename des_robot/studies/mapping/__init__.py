"""Map building and monitoring for experiment 3: an occupancy grid from sonar arcs.

:class:`OccupancyGrid` turns readings and their tolerance regions into a log-odds map;
:func:`map_builder` is the general controller that feeds it from the raw ring (dumb
sensors), :func:`monitor` the monitoring process on intelligent sensors; :func:`accuracy`
scores a map against the world. Scenario recipes are in :mod:`.recipes`, the outputs
(``map.png``, ``map.json``, ``monitor.log``) in :mod:`.reports`.
"""

from des_robot.studies.mapping.accuracy import accuracy, dilate, truth
from des_robot.studies.mapping.clients import (
    SIDES,
    firing_poses,
    integrate,
    map_builder,
    monitor,
    straight_speeds,
)
from des_robot.studies.mapping.grid import OccupancyGrid

__all__ = [
    "SIDES",
    "OccupancyGrid",
    "accuracy",
    "dilate",
    "firing_poses",
    "integrate",
    "map_builder",
    "monitor",
    "straight_speeds",
    "truth",
]
