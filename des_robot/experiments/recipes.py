"""Client recipes: how a scenario names its clients, and how each is built for one run.

A recipe carries a client's name, kind and (optionally) priority, and a factory that makes
its process once the run's model, world and simulation exist (a :class:`Frame`). The stock
recipes wrap the paper's clients of :mod:`des_robot.runtime.clients`; :func:`custom` wraps a
process function of your own.
"""

from __future__ import annotations

import functools
import math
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

BALANCE_TURN = 20.0
"""Degrees of collision avoidance's turns when nothing is close ahead (balancing a side)."""
AHEAD_TURN = 30.0
"""Degrees of collision avoidance's turns when something is close ahead."""
STRAIGHT_IN = 20.0
"""Inches of collision avoidance's straight reactions (GO-BKWD, GO-FRWD): about 0.5 m."""
AHEAD = {"FORWARD": "d_frwd", "BACKWARD": "d_bkwd"}
"""The Table 1 input that looks where the robot goes, per state."""
OPEN_SIDE = 0.3
"""Metres by which one side must read farther for TURN-L/R to turn towards it."""
GOAL_PERIOD = 12.0
"""Seconds between the goal-directed client's updates of the direction."""
GOAL_TOLERANCE_DEG = 20.0
"""Degrees off the goal's bearing the goal-directed client lets pass without a turn."""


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
                        angle: float | None = BALANCE_TURN,
                        straight: float | None = STRAIGHT_IN,
                        balance_once: bool = True, open_side: float | None = OPEN_SIDE,
                        ahead_angle: float | None = AHEAD_TURN,
                        name: str = "collision-avoidance",
                        priority: int | None = None) -> ClientRecipe:
    """The commanding sensor: Table 1 (F) over the four logical sensors through T.

    ``mirror`` turns away from the close side (the printed table turns towards it).
    ``angle`` replaces the table's turning angle (degrees) in the balancing rows (nothing
    close ahead), which ``balance_once`` answers once per entry, and ``ahead_angle`` in the
    rows with something close ahead; ``None`` keeps the table's own angle. ``open_side``
    resolves TURN-L/R towards the more open side (metres; ``None``: the seeded draw), and
    ``straight`` bounds GO-FRWD and GO-BKWD (inches; ``None`` leaves them unbounded). See
    :func:`des_robot.runtime.clients.collision_avoidance`; ``docs/simulation.md`` says how
    the figures were chosen.

    Its priority is ``priority``, else the model's declared one, else 1: the paper's
    Section 5.3 reserves 1 for collision avoidance.
    """

    def make(frame: Frame) -> ClientProcess:
        if table not in frame.model.tables:
            raise ValueError(f"client {name!r}: the model has no table {table!r}; it has "
                             f"{sorted(frame.model.tables)!r}")
        return functools.partial(builtin.collision_avoidance, table=frame.model.tables[table],
                                 mirror=mirror, angle=angle, straight=straight,
                                 ahead=AHEAD if balance_once else None,
                                 open_side=open_side, ahead_angle=ahead_angle)

    return ClientRecipe(name, ClientKind.COMMANDING_SENSOR, make, priority, fallback_priority=1)


def navigator(*, period: float | None = None, name: str = "navigator",
              priority: int | None = None) -> ClientRecipe:
    """The simple navigator: GO-FRWD every ``period`` s (``Timing.navigator_period`` if omitted)."""

    def make(frame: Frame) -> ClientProcess:
        p = frame.sim.timing.navigator_period if period is None else period
        return functools.partial(builtin.navigator, period=p)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority)


def goal_directed(*, reach: float = 0.5, period: float = GOAL_PERIOD,
                  tolerance: float = GOAL_TOLERANCE_DEG, name: str = "goal-directed",
                  priority: int | None = None) -> ClientRecipe:
    """The goal-directed client of experiment 2 (needs the scenario's goal).

    Every ``period`` seconds it turns the robot towards the goal when the bearing is more
    than ``tolerance`` degrees off; it never reads the sonar.
    """

    def make(frame: Frame) -> ClientProcess:
        if frame.goal is None:
            raise ValueError(f"client {name!r} needs a goal: give the scenario goal=")
        return functools.partial(builtin.goal_directed, goal=frame.goal, reach=reach,
                                 period=period, tolerance=math.radians(tolerance),
                                 on_goal=frame.sim.goal_reached)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority)


def custom(name: str, process: ClientProcess, *, priority: int,
           kind: ClientKind = ClientKind.GENERAL_CONTROLLER,
           decision_time: float | None = None) -> ClientRecipe:
    """A client of your own: ``process(ctx)`` is a generator that yields SimPy events."""
    return ClientRecipe(name, kind, lambda frame: process, priority, decision_time)
