"""Scenario glue for experiment 3: the map builder and the monitor as client recipes."""

from __future__ import annotations

import functools
from typing import Any

from des_robot.core.sensors import ClientKind
from des_robot.experiments.recipes import ClientRecipe
from des_robot.studies.mapping.clients import SIDES, map_builder, monitor
from des_robot.studies.mapping.grid import OccupancyGrid

__all__ = ["map_recipe", "monitor_recipe"]


def map_recipe(*, cell: float = 0.1, max_range: float = 3.0, name: str = "map-builder",
               priority: int = 10, **grid: float) -> ClientRecipe:
    """The map builder over the world's bounding box, ``cell`` metres a cell.

    It only ever sends GET-POSITION, at the lowest priority (10) by default, so it never
    wins a selection window against a command that moves the robot.
    """
    def make(frame: Any) -> Any:
        g = OccupancyGrid.covering(frame.world.bounds, cell=cell, theta=frame.ring.theta,
                                   max_range=max_range, **grid)
        return functools.partial(map_builder, grid=g, ring=frame.ring, schedule=frame.schedule,
                                 v_r=frame.timing.v_r)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority)


def monitor_recipe(*, name: str = "monitor", priority: int = 10) -> ClientRecipe:
    """The monitoring process: intelligent sensors in, ``monitor`` records out, no commands.

    It listens to every logical sensor of the model: the LABMATE's four by the side each
    looks to (:data:`~des_robot.studies.mapping.clients.SIDES`, "obstacle close on the
    left"), any other by its name ("obstacle close at FLANK-L").
    """
    def make(frame: Any) -> Any:
        sensors = frame.model.sensors
        if not sensors:
            raise ValueError(f"client {name!r}: the model declares no logical sensors")
        where = {k: v for k, v in SIDES.items() if k in sensors}
        where.update({k: f"at {k}" for k in sensors if k not in where})
        return functools.partial(monitor, sensors=where)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority)
