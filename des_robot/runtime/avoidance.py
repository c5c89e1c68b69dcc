"""Collision avoidance's options: one frozen, validated object for the commanding sensor.

The process (:func:`des_robot.runtime.clients.avoid_collisions`) takes one
:class:`AvoidanceConfig`; the scenario-facing recipe
(:func:`des_robot.experiments.recipes.collision_avoidance`) builds it from its keyword
arguments and the model. Every option is checked here, when the config is made.

Examples
--------
>>> from des_robot.core.table import DecisionTable
>>> t = DecisionTable("t", inputs={"front": ("c", "f")}, rows=[(("c",), "-"), (("f",), "-")])
>>> AvoidanceConfig(t, {"front": "LS-FRWD"}, balance_by="rows")
Traceback (most recent call last):
...
ValueError: collision avoidance: balance_by 'rows' must be one of ['row', 'answer']
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from des_robot.core.interpretation import Bands
from des_robot.core.table import DecisionTable
from des_robot.errors import one_of

__all__ = ["BALANCE_BY", "AvoidanceConfig"]

BALANCE_BY = ("row", "answer")
"""What "answered once" is keyed by in the balancing rows: the table's ``"row"``, or its
``"answer"`` (the command it gives)."""

_WHO = "collision avoidance"


def _number(value: Any, what: str, unit: str, *, least: float = 0.0, strict: bool = True,
            optional: bool = True) -> None:
    """Raise unless ``value`` is a finite number above ``least`` (or ``None``, if optional)."""
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or value < least or (strict and value == least):
        rule = f"{'>' if strict else '>='} {least:g}" + (" or None" if optional else "")
        raise ValueError(f"{_WHO}: {what} must be a finite number of {unit} {rule}, "
                         f"got {value!r}")


def _names(value: Any, what: str) -> None:
    if value is None:
        return
    if not isinstance(value, Mapping) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in value.items()):
        raise ValueError(f"{_WHO}: {what} must map names to names, got {value!r}")


@dataclass(frozen=True)
class AvoidanceConfig:
    """Everything the collision-avoidance process reads, besides its context.

    Every option that changes the table's answers is off by default: the table as written,
    every row after every scan, TURN-L/R by the seeded draw.
    :func:`~des_robot.experiments.recipes.collision_avoidance` fills them from its arguments
    and the model (``mirror`` from the model's :class:`~des_robot.core.reaction.Reaction`).

    Parameters
    ----------
    table : DecisionTable
        The reaction table F; its ``state`` column names the states it reacts in.
    inputs : mapping input -> logical sensor
        The logical sensor that feeds each input of ``table`` but ``state`` (the model's
        wiring, :meth:`~des_robot.core.model.Model.inputs_of`).
    mirror : bool
        Swap the commands the robot binds to ``turn-left`` and ``turn-right`` in the
        table's answers (the printed Table 1 turns towards the close side; the swap turns
        away from it, ``docs/model.md``). ``False``: the table's own turns.
    angle : float, optional
        Degrees replacing the table's turning angle (in the balancing rows only, when
        ``ahead_angle`` is given). ``None``: the table's own angle.
    ahead_angle : float, optional
        Degrees replacing the turning angle of rows with something close ahead (with
        ``ahead``).
    straight : float, optional
        Bound (the command's unit, inches for the LABMATE) given to the straight commands
        (those bound to ``forward`` and ``backward``) that the table gives without a
        distance, so that a reaction ends and the server's hold on its priority is
        released. ``None``: left unbounded.
    reply_timeout : float
        Seconds it waits for the server's answer to a command before reacting again.
    close : mapping input -> label, optional
        The label of each input's lowest band, for the look-ahead and the deadlock record;
        an input it does not name: the first value ``table`` declares for it.
    ahead : mapping state -> input, optional
        The input that looks where the robot goes in each state. A row whose ``ahead``
        input reads far (the sides are being balanced) is answered once, when the readings
        enter it; rows with something ahead after every scan. ``None``: every row after
        every scan.
    balance_by : {"row", "answer"}
        What "answered once" is keyed by (:data:`BALANCE_BY`).
    sides : (str, str), optional
        The left and the right input, for the open-side rules.
    open_side : float, optional
        Metres by which one side's transducers must read farther on average for TURN-L/R
        to turn towards it; otherwise the seeded draw chooses. ``None``: no such rule.
    open_free : float, optional
        Metres a side transducer must read for a blocked front to take the turn that brings
        it ahead sooner (with ``open_order``); ``open_side`` decides a tie.
    open_order : mapping state -> (turn-left transducers, turn-right transducers), optional
        Per state, the side transducers each turn brings ahead, nearest the way ahead first.
    bands : mapping input -> Bands, optional
        Interpretations of the client's own (with their hysteresis) for those inputs,
        instead of the model's.
    at_rest : (state, input), optional
        At rest (the model's rest state), while ``input`` reads close, answer the table's
        rows of ``state`` as if the robot moved in it: a robot at rest facing something
        turns or backs away instead of waiting for a forward command that a supervisor
        refuses (docs/supervisory.md, "Sensor events"). ``None``: no reaction at rest, as
        in the paper.

    Raises
    ------
    ValueError
        Naming the option and what it must be.
    """

    table: DecisionTable
    inputs: Mapping[str, str]
    mirror: bool = False
    angle: float | None = None
    ahead_angle: float | None = None
    straight: float | None = None
    reply_timeout: float = 2.0
    close: Mapping[str, str] | None = None
    ahead: Mapping[str, str] | None = None
    balance_by: str = "row"
    sides: tuple[str, str] | None = None
    open_side: float | None = None
    open_free: float | None = None
    open_order: Mapping[str, tuple[Sequence[int], Sequence[int]]] | None = None
    bands: Mapping[str, Bands] | None = None
    at_rest: tuple[str, str] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.table, DecisionTable):
            raise ValueError(f"{_WHO}: table must be a DecisionTable, got {self.table!r}")
        _names(self.inputs, "inputs")
        if not isinstance(self.mirror, bool):
            raise ValueError(f"{_WHO}: mirror must be True or False, got {self.mirror!r}")
        _number(self.angle, "angle", "degrees")
        _number(self.ahead_angle, "ahead_angle", "degrees")
        _number(self.straight, "straight", "the command's unit")
        _number(self.reply_timeout, "reply_timeout", "seconds", optional=False)
        _number(self.open_side, "open_side", "metres", strict=False)
        _number(self.open_free, "open_free", "metres")
        if self.balance_by not in BALANCE_BY:
            raise ValueError(f"{_WHO}: {one_of('balance_by', self.balance_by, BALANCE_BY)}")
        _names(self.close, "close")
        _names(self.ahead, "ahead")
        if self.sides is not None and not (
                isinstance(self.sides, tuple) and len(self.sides) == 2
                and all(s in self.inputs for s in self.sides)):
            raise ValueError(f"{_WHO}: sides must be (left input, right input), two inputs "
                             f"of {sorted(self.inputs)!r}, got {self.sides!r}")
        if self.at_rest is not None and not (
                isinstance(self.at_rest, tuple) and len(self.at_rest) == 2
                and self.at_rest[0] in self.table.domains.get("state", ())
                and self.at_rest[1] in self.inputs):
            raise ValueError(f"{_WHO}: at_rest must be (a state of the table's state column "
                             f"{list(self.table.domains.get('state', ()))!r}, an input of "
                             f"{sorted(self.inputs)!r}), got {self.at_rest!r}")
        if self.bands is not None and not all(
                isinstance(b, Bands) for b in dict(self.bands).values()):
            raise ValueError(f"{_WHO}: bands must map inputs to Bands, got {self.bands!r}")
