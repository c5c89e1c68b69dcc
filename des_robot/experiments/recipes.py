"""Client recipes: how a scenario names its clients, and how each is built for one run.

A recipe carries a client's name, kind and (optionally) priority, and a factory that makes
its process once the run's model, world and simulation exist (a :class:`Frame`). The stock
recipes wrap the paper's clients of :mod:`des_robot.runtime.clients`; :func:`custom` wraps a
process function of your own.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

from des_robot.core.model import Model
from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.geometry import World
from des_robot.runtime import clients as builtin
from des_robot.runtime.system import ClientProcess, Simulation

__all__ = [
    "ClientRecipe",
    "Frame",
    "collision_avoidance",
    "custom",
    "goal_directed",
    "navigator",
]


@dataclass(frozen=True)
class Frame:
    """What a recipe needs to build its client: the model, world, goal and simulation."""

    model: Model
    world: World
    goal: tuple[float, float] | None
    sim: Simulation


@dataclass(frozen=True)
class ClientRecipe:
    """How to make one client: its name, kind, default priority and process factory."""

    name: str
    kind: ClientKind
    make: Callable[[Frame], ClientProcess]
    priority: int | None = None
    decision_time: float | None = None
    fallback_priority: int | None = None
    """The priority when neither ``priority`` is given nor the model declares the client."""

    def spec(self, model: Model) -> ClientSpec:
        """The signature: a given priority, else the model's declared one, else the fallback."""
        if self.priority is not None:
            return ClientSpec(self.name, self.kind, self.priority)
        declared = model.clients.get(self.name)
        if declared is not None:
            return declared
        if self.fallback_priority is None:
            raise ValueError(f"client {self.name!r} has no priority: declare it in the model's "
                             f"clients or pass priority=")
        return ClientSpec(self.name, self.kind, self.fallback_priority)


def collision_avoidance(*, table: str = "table1", mirror: bool = True,
                        angle: float | None = None, name: str = "collision-avoidance",
                        priority: int | None = None,
                        reply_timeout: float = 2.0) -> ClientRecipe:
    """The commanding sensor: Table 1 (F) over the four logical sensors through T.

    Its priority is ``priority``, else the model's declared one, else 1: the paper's
    Section 5.3 reserves 1 for collision avoidance. ``reply_timeout`` is how long it waits
    for the server's answer to a command before reacting again.
    """

    def make(frame: Frame) -> ClientProcess:
        if table not in frame.model.tables:
            raise ValueError(f"client {name!r}: the model has no table {table!r}; it has "
                             f"{sorted(frame.model.tables)!r}")
        return functools.partial(builtin.collision_avoidance, table=frame.model.tables[table],
                                 mirror=mirror, angle=angle, reply_timeout=reply_timeout)

    return ClientRecipe(name, ClientKind.COMMANDING_SENSOR, make, priority, fallback_priority=1)


def navigator(*, period: float | None = None, name: str = "navigator",
              priority: int | None = None) -> ClientRecipe:
    """The simple navigator: always GO-FRWD."""

    def make(frame: Frame) -> ClientProcess:
        p = frame.sim.timing.navigator_period if period is None else period
        return functools.partial(builtin.navigator, period=p)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority)


def goal_directed(*, reach: float = 0.5, period: float = 1.0, name: str = "goal-directed",
                  priority: int | None = None) -> ClientRecipe:
    """The goal-directed client of experiment 2 (needs the scenario's goal)."""

    def make(frame: Frame) -> ClientProcess:
        if frame.goal is None:
            raise ValueError(f"client {name!r} needs a goal: give the scenario goal=")
        return functools.partial(builtin.goal_directed, goal=frame.goal, reach=reach,
                                 period=period, angles=frame.sim.ring.angles,
                                 on_goal=frame.sim.goal_reached)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority)


def custom(name: str, process: ClientProcess, *, priority: int,
           kind: ClientKind = ClientKind.GENERAL_CONTROLLER,
           decision_time: float | None = None) -> ClientRecipe:
    """A client of your own: ``process(ctx)`` is a generator that yields SimPy events."""
    return ClientRecipe(name, kind, lambda frame: process, priority, decision_time)
