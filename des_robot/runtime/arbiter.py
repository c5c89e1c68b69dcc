"""The arbiter of a run: the controller, the server, and what the robot's events do to them.

One :class:`Arbiter` holds the low-level controller that enforces the model's automaton and
the server (multiplexer) in front of it, with its supervisors, and turns the robot's events
into steps of the automaton and broadcasts: a bounded motion that finished, a contact
(an emergency exit where a bumper is, the robot's touch event elsewhere), the goal. The
simulator and a live run's server process compose the same arbiter: they differ only in
the driver behind it (the simulated robot itself, or the robot process over a transport).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import simpy

from des_robot.core.commands import Command
from des_robot.core.model import Model
from des_robot.geometry import Pose
from des_robot.geometry.contact import Touch
from des_robot.geometry.robot import robot_of
from des_robot.runtime.controller import Controller
from des_robot.runtime.driver import Driver
from des_robot.runtime.messages import ROBOT, Broadcast
from des_robot.runtime.options import RunOptions
from des_robot.runtime.params import Timing
from des_robot.runtime.server import Server
from des_robot.trace import kinds
from des_robot.trace.records import Trace, as_recorded

__all__ = ["Arbiter"]


class Arbiter:
    """The decision side of one robot: controller, server, supervisors, event handling.

    Parameters
    ----------
    env : simpy.Environment
        The environment.
    model : Model
        The robot model: its automaton is enforced, its robot's bindings, bumpers and done
        event say what each command and each event of the robot does.
    driver : Driver
        The robot the controller drives.
    timing : Timing
        The run's time constants.
    trace : Trace
        Where records go.
    options : RunOptions, optional
        The server's policy, faults and supervisors; ``seed`` seeds its tie-breaks.
    seed : int or str
        The run's seed.
    on_goal : callable, optional
        Called once with the time, when the goal is reached (the run ends there).
    """

    def __init__(self, env: simpy.Environment, model: Model, driver: Driver, timing: Timing,
                 trace: Trace, *, options: RunOptions | None = None,
                 seed: int | str = 0, on_goal: Callable[[float], None] | None = None) -> None:
        self.env = env
        self.model = model
        self.robot = robot = robot_of(model)
        self.trace = trace
        self.driver = driver
        self.controller = Controller(
            env, model.automaton, driver, timing, trace, robot.actions(), rates=robot.rates(),
            stop_before_change=robot.drive is not None and robot.drive.stop_before_change)
        self.server = Server(env, self.controller, timing, trace, options=options, seed=seed)
        stop = robot.command_for("stop")
        self._stop_command = Command(stop) if stop is not None else None
        """The command an emergency exit executes (the robot's stop), if it binds one."""
        self.goal_time: float | None = None
        """When the goal was reached (``None``: not yet)."""
        self.on_goal = on_goal
        """Called once, when the goal is reached (the run ends there)."""

    # -- the robot's events --------------------------------------------------------------
    def broadcast_event(self, name: str) -> None:
        """Tell every client that the robot's own event ``name`` stepped the automaton."""
        self.server.broadcast(Broadcast(Command(name), ROBOT, self.controller.state,
                                        self.env.now))

    def done(self) -> None:
        """A bounded motion finished: step the robot's done event (``DONE``), if enabled."""
        done = self.robot.done_event
        if done is not None and self.controller.event(done):
            self.broadcast_event(done)

    def contact(self, touch: Touch, pose: Pose, other: str | None = None) -> None:
        """The body touched the world (or robot ``other``) where ``touch`` says: record, react.

        The driver has stopped the robot already. Where a bumper is (``Bumpers.hit``), it
        is an emergency exit: the robot's stop, bypassing the server, and the bumper event
        steps the automaton and is broadcast. Elsewhere the robot's ``touch_event``, if it
        declares one, steps the automaton and is broadcast, as a bumper's; without one the
        automaton is not stepped. Never the done event: the motion did not run out. Either
        way no client's command moves the robot any more, so the server no longer holds
        the dead motion's priority (:meth:`Server.held`).
        """
        bumpers = self.robot.bumpers
        # the bumper is found from the bearing as the record gives it: a touch a hair
        # outside an arc's edge that the record rounds onto the edge would otherwise be
        # recorded with no bumper at a bearing the bumper holds
        bearing = as_recorded(touch.bearing)
        bumper = bumpers.hit(touch.side, touch.bearing if bearing is None else bearing)
        extra: dict[str, Any] = {} if other is None else {"other": other}
        self.trace.emit(self.env.now, kinds.COLLISION, x=pose.x, y=pose.y, side=touch.side,
                        bumper=bumper, bearing=touch.bearing, **extra)
        if bumper is not None:
            self.controller.emergency(f"{bumper}-bumper", self._stop_command, bumpers.event)
            self.broadcast_event(bumpers.event)
        else:
            event = self.robot.touch_event
            if event is not None and self.controller.event(event):
                self.broadcast_event(event)
        self.controller.mover = None

    def goal(self, t: float) -> bool:
        """Record that the goal was reached at ``t`` (once); whether this was the first time."""
        if self.goal_time is not None:
            return False
        self.goal_time = t
        p = self.driver.get_position()
        self.trace.emit(t, kinds.GOAL, x=p.x, y=p.y)
        if self.on_goal is not None:
            self.on_goal(t)
        return True

    def end(self, **extra: Any) -> None:
        """Write the run's ``end`` record: the state and pose now, and ``extra`` (a reason)."""
        p = self.driver.get_position()
        self.trace.emit(self.env.now, kinds.END, state=self.controller.state, x=p.x, y=p.y,
                        heading=p.heading, **extra)
