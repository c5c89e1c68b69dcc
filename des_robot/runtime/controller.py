"""The low-level controller: executes commands against the model's own automaton."""

from __future__ import annotations

from collections.abc import Callable, Generator, Mapping
from typing import Any

import simpy

from des_robot.core.automaton import Automaton
from des_robot.core.commands import Command
from des_robot.runtime.driver import Driver
from des_robot.runtime.messages import CommandMsg
from des_robot.runtime.params import Timing
from des_robot.trace import kinds
from des_robot.trace.records import Trace

__all__ = ["Controller"]


class Controller:
    """Translates high-level commands into driver calls, enforcing the automaton.

    A command the automaton does not accept in the current state is refused (``reject``
    trace record, a notice to the sender). A motion command that the automaton sends to a
    rest state (the paper's "go to IDLE first") stops the robot, waits ``stop_time``, and is
    applied again from there. With ``stop_before_change`` (the drive's declaration,
    ``Drive.stop_before_change``), any motion command that changes the robot's motion while
    it moves (another direction, or turning instead of translating) stops it and waits
    ``stop_time`` too, whatever the automaton's shape: :meth:`must_stop` is the one place
    that decides a stop. Uncontrollable events (``DONE`` when a motion finishes, ``BUMP``
    from an emergency exit) step the same automaton.

    Parameters
    ----------
    env : simpy.Environment
    automaton : Automaton
        The model's command/state automaton, the very object ``check`` validates.
    driver : Driver
        The robot.
    timing : Timing
        Stop and start times.
    trace : Trace
        Where state changes and refusals are recorded.
    bindings : mapping
        Command name -> (driver action, direction), as the model's robot declares them
        (:meth:`des_robot.core.robot.Robot.actions`).
    rates : mapping, optional
        Command name -> the speed it moves at (m/s or rad/s), for the commands bound at a
        speed level (:meth:`des_robot.core.robot.Robot.rates`); the others move at the
        driver's full speed.
    stop_before_change : bool
        Whether the robot comes to rest (``stop_time``) before any change of motion.
    """

    def __init__(self, env: simpy.Environment, automaton: Automaton, driver: Driver,
                 timing: Timing, trace: Trace,
                 bindings: Mapping[str, tuple[str, int]], *,
                 rates: Mapping[str, float] | None = None,
                 stop_before_change: bool = False) -> None:
        missing = sorted(set(bindings) - set(automaton.events))
        if missing:
            raise ValueError(f"controller bindings name events the automaton lacks: {missing!r}")
        from des_robot.core.rules import nondeterminism

        ambiguous = nondeterminism(automaton)
        if ambiguous is not None:  # the controller must know the one next state
            raise ValueError(f"automaton {automaton.name!r} cannot drive a robot: {ambiguous}")
        self.env = env
        self.aut = automaton
        self.driver = driver
        self.timing = timing
        self.trace = trace
        self.bindings = dict(bindings)
        self.rates = dict(rates or {})
        self.stop_before_change = stop_before_change
        self.motion: tuple[str, int] | None = None
        """The (action, direction) of the motion the controller last started (``None``: at
        rest, as far as it knows; the driver says whether that motion still goes on)."""
        self.state = automaton.initial
        """The current state of the automaton."""
        self.mover: str | None = None
        """The client whose command is moving the robot (``None`` when at rest)."""
        self.event_observers: list[Callable[[str], None]] = []
        """Called with each event the automaton takes, at the instant it takes it: every
        step of an executed command (two for one the automaton routes through a rest state)
        and every uncontrollable event applied. A supervisor follows them, so that it sees a
        command before a bump the command's own motion causes at the same instant."""
        self.step_guards: list[Callable[[str], str | None]] = []
        """Asked, after a delay of a command's execution (a stop, a start), whether its
        remaining step may still be taken: a reason if not (a supervisor that an event
        during the delay, a sensor's band change, has made disable it), else ``None``."""
        self.steps = 0
        """Steps of the automaton taken so far (commands' and uncontrollable events')."""
        self.busy = False
        self.executed = 0
        """Commands executed (selected or emergency, not refused)."""

    # -- state changes -----------------------------------------------------------------
    def _set(self, new: str, cause: str) -> None:
        if new != self.state:
            self.trace.emit(self.env.now, kinds.STATE, **{"from": self.state, "to": new,
                                                      "cause": cause})
            self.state = new

    def _step(self, new: str, event: str) -> None:
        """Take one step of the automaton on ``event`` and tell the observers."""
        self.steps += 1
        self._set(new, event)
        for observer in self.event_observers:
            observer(event)

    def event(self, name: str) -> bool:
        """Apply an uncontrollable event (``DONE``, ``BUMP``); return whether it was enabled."""
        target = self.aut.next_state(self.state, name)
        if target is None:
            return False
        if self.aut.states[target].fault or target == self.aut.initial:
            self.mover = None
        self._step(target, name)
        return True

    # -- commands ------------------------------------------------------------------------
    def _refuse(self, msg: CommandMsg, reply: Callable[[tuple[str, Any]], None]) -> bool:
        reason = f"{msg.command.name} is not accepted in state {self.state}"
        self.trace.emit(self.env.now, kinds.REJECT, client=msg.sender.name,
                        command=msg.command.name, state=self.state, reason=reason)
        reply(("reject", reason))
        return False

    def stops_first(self, name: str, target: str) -> bool:
        """Whether the automaton sends this motion command through a rest state first."""
        action = self.bindings.get(name, ("none", 0))[0]
        return action in ("go", "turn") and target != self.state and \
            self.aut.next_state(target, name) not in (None, target)

    def changes_motion(self, name: str) -> bool:
        """Whether motion command ``name`` changes the motion the robot is making now.

        A change is another direction or another kind (translating, turning); a new speed
        level of the same motion is not. At rest nothing changes.
        """
        motion = self.bindings.get(name, ("none", 0))
        if motion[0] not in ("go", "turn") or self.motion is None:
            return False
        return motion != self.motion and self.driver.moving

    def must_stop(self, name: str, target: str) -> bool:
        """Whether executing motion command ``name`` (into ``target``) first stops the robot.

        The automaton routes it through a rest state (:meth:`stops_first`), or the drive
        declares ``stop_before_change`` and the command changes the robot's motion
        (:meth:`changes_motion`).
        """
        return self.stops_first(name, target) or (
            self.stop_before_change and self.changes_motion(name))

    def waits(self, msg: CommandMsg) -> bool:
        """Whether executing ``msg`` takes simulated time (a stop first, or a start time)."""
        target = self.aut.next_state(self.state, msg.command.name)
        if target is None:
            return False
        action = self.bindings.get(msg.command.name, ("none", 0))[0]
        return self.must_stop(msg.command.name, target) or (
            action in ("go", "turn") and self.timing.start_time > 0)

    def execute_now(self, msg: CommandMsg, reply: Callable[[tuple[str, Any]], None]) -> bool:
        """Execute a command that takes no simulated time (see :meth:`waits`)."""
        target = self.aut.next_state(self.state, msg.command.name)
        if target is None:
            return self._refuse(msg, reply)
        self.executed += 1
        self._finish(msg, target, reply)
        return True

    def execute(self, msg: CommandMsg, reply: Callable[[tuple[str, Any]], None]
                ) -> Generator[simpy.Event, Any, bool]:
        """Process: execute one command; ``reply((kind, payload))`` answers the sender.

        Returns whether the command was accepted.
        """
        cmd = msg.command
        target = self.aut.next_state(self.state, cmd.name)
        if target is None:
            return self._refuse(msg, reply)
        self.executed += 1
        if self.must_stop(cmd.name, target):
            # stop, wait, go on: the automaton stops first (e.g. FORWARD --GO-BKWD--> IDLE:
            # the state becomes the rest state), or the drive must (the state stays)
            rest = self.stops_first(cmd.name, target)
            self._halt()
            if rest:
                self._step(target, cmd.name)
            at = self.state
            yield self.env.timeout(self.timing.stop_time)
            later = self._still(msg, at, reply)
            if later is None:
                return False
            target = later
        action = self.bindings.get(cmd.name, ("none", 0))[0]
        if action in ("go", "turn") and self.timing.start_time > 0:
            at = self.state
            yield self.env.timeout(self.timing.start_time)
            later = self._still(msg, at, reply)
            if later is None:
                return False
            target = later
        self._finish(msg, target, reply)
        return True

    def _still(self, msg: CommandMsg, at: str, reply: Callable[[tuple[str, Any]], None]
               ) -> str | None:
        """After a delay of ``msg``'s execution: its target from the state now, or ``None``.

        While the drive stopped or started, an uncontrollable event (a bumper) may have
        stepped the automaton: the command was accepted in ``at``, and is applied only if
        the state it finds now accepts it too, so that every trace stays a string of the
        automaton (an e-stop is never left by a command decided before the bump), and only
        if no :attr:`step_guards` (the enforced supervisors) now refuses it. A command
        refused gets a ``refused`` record and a refusal to its sender.
        """
        name = msg.command.name
        target = self.aut.next_state(self.state, name)
        reason = None
        if target is not None:
            reason = next((why for why in (g(name) for g in self.step_guards) if why), None)
            if reason is None:
                return target
        else:
            reason = (f"{name} was accepted in state {at}, but the state became {self.state} "
                      f"before it could be executed")
        self.trace.emit(self.env.now, kinds.REFUSED, client=msg.sender.name, command=name,
                        accepted_in=at, state=self.state, reason=reason)
        reply(("reject", reason))
        return None

    def _finish(self, msg: CommandMsg, target: str,
                reply: Callable[[tuple[str, Any]], None]) -> None:
        cmd = msg.command
        action, direction = self.bindings.get(cmd.name, ("none", 0))
        if action in ("go", "turn"):
            self.mover = msg.sender.name
            self._drive(action, direction, cmd)
        elif action == "stop":
            self._halt()
        elif action == "position":
            reply(("position", (self.driver.get_position(), self.env.now)))
        elif action == "sonar":
            reply(("sonar", self.driver.read_sonars()))
        self._step(target, cmd.name)

    def _halt(self) -> None:
        """Stop the driver: the robot is at rest and nobody moves it."""
        self.driver.stop()
        self.mover = None
        self.motion = None

    def _drive(self, action: str, direction: int, cmd: Command) -> None:
        amount = cmd.si or 0.0
        rate = self.rates.get(cmd.name)
        # a full-speed motion is the two-argument call every driver knows (one written
        # before speed levels too); a level's speed is the third
        level = () if rate is None else (rate,)
        self.motion = (action, direction)
        if action == "go":
            self.driver.go(amount, direction, *level)
        else:
            self.driver.turn(amount, direction, *level)

    def emergency(self, source: str, cmd: Command | None, event: str) -> None:
        """An emergency exit: stop now and step ``event`` (e.g. ``BUMP``), bypassing the server.

        ``cmd`` is the robot's stop command, recorded as what the exit executed (``None``
        when the robot binds none: the drive is stopped all the same).
        """
        self.trace.emit(self.env.now, kinds.EMERGENCY, source=source,
                        command=cmd.name if cmd is not None else None)
        self._halt()
        self.event(event)
