"""What a request client knows about the robot: planner parameters, firing schedule, truth.

The request reads the ring when its transducer fires (the ring fires on a fixed schedule,
:class:`~des_robot.geometry.FiringSchedule`), so it must know that schedule, as the paper's
dumb-sensor users know "the type, data format and location" of their sensors. The
:class:`Oracle` is not part of what the client knows: it computes, from the world geometry,
what each firing really saw, only so the trace can compare the request's answer with it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from des_robot.analysis.tolerance import Move, Plan, SonarParams, Turn
from des_robot.geometry import FiringSchedule, SonarRing, World
from des_robot.studies.requests.compile import Action
from des_robot.studies.requests.spec import sonar_params

__all__ = ["Oracle", "Rig"]


class Oracle:
    """Ground truth for the trace: the nearest world point in a transducer's cone at a firing.

    Parameters
    ----------
    world : World
    ring : SonarRing
    pose_at_time : callable
        The robot's true pose at a recent instant (the simulated robot's).
    """

    def __init__(self, world: World, ring: SonarRing, pose_at_time: Any) -> None:
        self.world = world
        self.ring = ring
        self.pose_at_time = pose_at_time

    def point(self, t: float, transducer: int) -> tuple[float, float] | None:
        """The point transducer ``transducer`` saw when it fired at ``t`` (``None``: nothing)."""
        scan = self.ring.scan(self.world, self.pose_at_time(t))
        p = scan.points[transducer]
        if not np.isfinite(p).all():
            return None
        return (float(p[0]), float(p[1]))


@dataclass(frozen=True)
class Rig:
    """The ring, its firing schedule, the planner's parameters and (optionally) the oracle."""

    ring: SonarRing
    schedule: FiringSchedule
    params: SonarParams
    oracle: Oracle | None = None
    slack: float = 0.005
    """Allowance (m) when deciding that two readings see the same point."""
    command_time: float = 0.0
    """Seconds a motion command costs on top of the motion: to the server, its selection
    window and latency, to the controller, and the news of its end back (``3c + W + L``)."""
    query_time: float = 0.0
    """Seconds from asking GET-POSITION to its answer (``4c + W + L``)."""

    @classmethod
    def of(cls, frame: Any, *, decision_time: float | None = None, truth: bool = True,
           slack: float = 0.005) -> Rig:
        """The rig of a run's frame (:class:`~des_robot.experiments.recipes.Frame`).

        With ``truth``, the :class:`Oracle` follows the robot's true pose where the frame
        has it (the simulator's); a live run's frame has none, and the rig goes without.
        """
        t = frame.timing
        t_d = t.decision_time if decision_time is None else decision_time
        truth = truth and frame.pose_at_time is not None
        oracle = Oracle(frame.world, frame.ring, frame.pose_at_time) if truth else None
        c, w, lat = t.message_latency, t.server_window, t.server_latency
        return cls(frame.ring, frame.schedule, sonar_params(frame.ring, t, t_d), oracle, slack,
                   3 * c + w + lat, 4 * c + w + lat)

    def overhead(self, plan: Plan, actions: Sequence[Action]) -> float:
        """Worst-case seconds the simulated robot needs beyond the planner's ``plan.time``.

        The planner's time model (``docs/tolerance.md``, assumption 5) fires a sonar on
        demand and moves without delay. Here every later reading may wait up to one ring
        cycle for its transducer's slot, every motion command costs :attr:`command_time`
        and is followed by a GET-POSITION (:attr:`query_time`), and a move along a
        transducer's axis needs the turns to and from it (:func:`compile_plan`).
        """
        p = self.params
        planned = sum(s.amount / p.v_r if isinstance(s, Move) else abs(s.angle) / p.w_r
                      for s in plan.steps if isinstance(s, (Move, Turn)))
        moves = [a for a in actions if a.kind != "read"]
        done = sum(abs(a.amount) / (p.v_r if a.kind == "go" else p.w_r) for a in moves)
        reads = sum(1 for a in actions if a.kind == "read")
        return (done - planned + len(moves) * (self.command_time + self.query_time)
                + reads * self.schedule.cycle)

    def slot(self, transducer: int) -> int:
        """Position, in the firing order, of the group holding ``transducer``."""
        for k, group in enumerate(self.schedule.groups):
            if transducer in group:
                return k
        raise ValueError(f"transducer {transducer} is not on the ring (0..{self.ring.n - 1})")

    def next_echo(self, transducer: int, after: float) -> float:
        """Echo time of the first firing of ``transducer`` at or after ``after`` (s)."""
        t_m, cycle = self.schedule.t_m, self.schedule.cycle
        offset = self.slot(transducer) * t_m
        k = max(0, math.ceil((after - offset) / cycle - 1e-9))
        return k * cycle + offset + t_m

    def last_firing(self, transducer: int, now: float) -> float:
        """Firing time of the latest firing of ``transducer`` whose echo is back by ``now``."""
        t_m, cycle = self.schedule.t_m, self.schedule.cycle
        offset = self.slot(transducer) * t_m
        k = math.floor((now - offset - t_m) / cycle + 1e-9)
        return k * cycle + offset
