"""From a plan's steps to robot actions and the robot's commands (in their own units).

The planner's steps assume the sensor in use faces the robot's heading. On the LABMATE's
ring no transducer does (transducer ``i`` looks ``7.5 + 15 i`` degrees off the heading), so a
move along the sensor's axis becomes: turn by the transducer's offset, drive, turn back.
Turns that follow one another are merged into one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

from des_robot.analysis.tolerance import Move, Plan, Read, Turn
from des_robot.core.commands import Command, CommandSet

__all__ = ["MIN_MOVE", "MIN_TURN", "Action", "command_for", "compile_plan"]

MIN_MOVE = 1e-3
"""Moves shorter than this (m) are skipped: a drive of 0 would mean "until further notice"."""
MIN_TURN = math.radians(0.01)
"""Turns smaller than this (rad) are skipped."""


@dataclass(frozen=True)
class Action:
    """One thing the robot does for a plan: turn in place, drive, or read a transducer.

    Examples
    --------
    >>> Action("turn", math.radians(-90.0), (1,)).describe()
    'turn -90 deg'
    """

    kind: Literal["turn", "go", "read"]
    """What the robot does."""
    amount: float
    """Turn: angle (rad, + left); go: distance (m, + forward); read: ring offset (0 or 1)."""
    steps: tuple[int, ...]
    """Indices of the plan steps this action carries out (into ``Plan.steps``)."""

    def describe(self) -> str:
        """Short text, SI or degrees."""
        if self.kind == "turn":
            return f"turn {math.degrees(self.amount):.4g} deg"
        if self.kind == "go":
            return f"go {self.amount:.4g} m"
        return f"read sensor +{int(self.amount)}"


def _merge(actions: list[Action]) -> list[Action]:
    out: list[Action] = []
    carry: tuple[int, ...] = ()
    for act in actions:
        if out and act.kind == "turn" and out[-1].kind == "turn":
            prev = out.pop()
            act = Action("turn", prev.amount + act.amount, prev.steps + act.steps)
        out.append(act)
    merged: list[Action] = []
    for act in out:  # drop turns that cancel out; their steps go to the next action
        if act.kind == "turn" and abs(act.amount) < 1e-12:
            carry += act.steps
            continue
        merged.append(Action(act.kind, act.amount, carry + act.steps) if carry else act)
        carry = ()
    return merged


def compile_plan(plan: Plan, offset: float) -> list[Action]:
    """The robot actions carrying out ``plan`` after its first reading.

    ``offset`` is the angle (rad) of the transducer's axis from the robot's heading. A plan's
    ``Move`` runs along the sensor's axis: the robot turns by ``offset``, drives and turns back
    (by ``-offset``) so that the same transducer looks the way the plan expects; a move
    shorter than :data:`MIN_MOVE` is dropped with its turns (the planner's combined strategies
    may start with a vanishing approach). ``Turn`` steps turn the robot (and the sensor with
    it) about its centre. Each action lists the plan steps it carries out.

    Examples
    --------
    >>> from des_robot.analysis.tolerance import SonarParams, plan
    >>> p = plan(SonarParams(), 2.0, tolerance=0.3)
    >>> [a.describe() for a in compile_plan(p, math.radians(7.5))]
    ['turn 7.5 deg', 'go 1.228 m', 'turn -7.5 deg', 'read sensor +0']
    """
    actions: list[Action] = []
    carry: tuple[int, ...] = ()
    for i, step in enumerate(plan.steps[1:], start=1):
        steps, carry = (*carry, i), ()
        if isinstance(step, Turn):
            actions.append(Action("turn", step.angle, steps))
        elif isinstance(step, Move):
            if step.amount < MIN_MOVE:  # too short to drive: no drive, no turns around it
                carry = steps
                continue
            sign = 1.0 if step.kind == "forward" else -1.0
            actions += [Action("turn", offset, steps), Action("go", sign * step.amount, steps),
                        Action("turn", -offset, steps)]
        elif isinstance(step, Read):
            actions.append(Action("read", float(step.sensor), steps))
        else:  # pragma: no cover - Step is a closed union
            raise TypeError(f"unknown plan step {step!r}")
    return _merge(actions)


def command_for(action: Action, commands: CommandSet, bindings: Mapping[str, str]
                ) -> Command | None:
    """The command that carries out a motion action, in the model's units; ``None`` if too small.

    ``bindings`` maps each command to the drive action the robot binds it to
    (``Robot.bindings``, or ``ctx.actions`` in a client): a drive is the command bound to
    ``forward`` or ``backward``, a turn the one bound to ``turn-left`` or ``turn-right``.

    Raises
    ------
    ValueError
        If ``action`` is a reading, or the robot binds no command to the drive action.

    Examples
    --------
    >>> from des_robot.core.commands import Arg, CommandSpec
    >>> cs = CommandSet([CommandSpec("GO-FRWD", Arg("d", "in")),
    ...                  CommandSpec("GO-BKWD", Arg("d", "in")),
    ...                  CommandSpec("TURN-LEFT", Arg("a", "deg")),
    ...                  CommandSpec("TURN-RIGHT", Arg("a", "deg"))])
    >>> bound = {"GO-FRWD": "forward", "GO-BKWD": "backward", "TURN-LEFT": "turn-left",
    ...          "TURN-RIGHT": "turn-right"}
    >>> str(command_for(Action("go", 0.254, (1,)), cs, bound))
    'GO-FRWD 10'
    >>> str(command_for(Action("turn", -math.pi / 2, (1,)), cs, bound))
    'TURN-RIGHT 90'
    """
    if action.kind == "read":
        raise ValueError(f"{action.describe()} is not a motion")
    if action.kind == "go":
        if abs(action.amount) < MIN_MOVE:
            return None
        drive = "forward" if action.amount > 0 else "backward"
    else:
        if abs(action.amount) < MIN_TURN:
            return None
        drive = "turn-left" if action.amount > 0 else "turn-right"
    name = next((c for c, a in bindings.items() if a == drive), None)
    if name is None:
        raise ValueError(f"{action.describe()}: the robot binds no command to {drive!r} "
                         f"(Robot.bindings)")
    spec = commands[name]
    factor = spec.arg.si_factor if spec.arg is not None else 1.0
    return commands.make(name, abs(action.amount) / factor)
