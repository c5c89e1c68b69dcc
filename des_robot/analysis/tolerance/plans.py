"""Plans of the tolerance planner: the steps a robot takes, the plan, and the infeasible error."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from des_robot.errors import InfeasibleRequest

__all__ = ["STRATEGIES", "InfeasibleRequest", "Move", "Plan", "Read", "Step", "Turn"]

STRATEGIES: tuple[str, ...] = (
    "repeat",
    "approach",
    "sideways",
    "rotate",
    "neighbour",
    "approach+sideways",
    "approach+rotate",
    "approach+neighbour",
)
"""Every strategy the planner knows, in its tie-breaking order."""


@dataclass(frozen=True)
class Read:
    """Fire one sonar and wait for its echo (``t_m``)."""

    sensor: int = 0
    """Ring index relative to the sensor in use: 0 itself, 1 its counter-clockwise neighbour."""


@dataclass(frozen=True)
class Move:
    """Drive straight (``amount / v_r``)."""

    kind: Literal["forward", "backward"]
    """Direction of travel along the robot's heading."""
    amount: float
    """Distance in m (>= 0)."""


@dataclass(frozen=True)
class Turn:
    """Turn on the spot (``|angle| / w_r``)."""

    angle: float
    """Angle in rad, positive counter-clockwise (left)."""


Step = Read | Move | Turn
"""One action of a plan."""


@dataclass(frozen=True)
class Plan:
    """A sensing plan: what to do, how long it takes, and how well it locates the point.

    The steps assume the sensor in use faces the robot's heading. ``tolerance`` is always
    the full width of the predicted region (``2z`` for one reading), in m.

    Examples
    --------
    >>> Plan("repeat", (Read(),), time=0.06, tolerance=0.78, probability=1.0).strategy
    'repeat'
    """

    strategy: str
    """Name of the strategy, one of :data:`STRATEGIES`."""
    steps: tuple[Step, ...]
    """Moves, turns and readings in order; the first reading is the one giving ``y``."""
    time: float
    """Predicted time in s, counting every reading (``t_m``), motion and decision (``t_d``)."""
    tolerance: float
    """Predicted full width of the region holding the point, in m."""
    probability: float
    """Probability the point lies in that region (1.0 for deterministic plans)."""


