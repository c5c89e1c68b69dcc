"""Client recipes: how a scenario names its clients, and how each is built for one run.

A recipe carries a client's name, kind and (optionally) priority, and a factory that makes
its process from a narrow, typed view of the run (a :class:`Frame`, built by the simulator
and by a live client process alike). The stock
recipes wrap the paper's clients of :mod:`des_robot.runtime.clients`; :func:`custom` wraps a
process function of your own.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from des_robot.core.commands import Command
from des_robot.core.interpretation import Bands
from des_robot.core.model import Model
from des_robot.core.reaction import Reaction
from des_robot.core.sensors import ClientKind, ClientSpec, check_priority
from des_robot.core.table import OneOf
from des_robot.geometry import FiringSchedule, Pose, SonarRing, World
from des_robot.geometry.kinematics import wrap_angle
from des_robot.runtime import clients as builtin
from des_robot.runtime.avoidance import AvoidanceConfig
from des_robot.runtime.params import Timing
from des_robot.runtime.system import ClientProcess

__all__ = [
    "ClientRecipe",
    "Frame",
    "collision_avoidance",
    "custom",
    "goal_directed",
    "navigator",
    "reaction_table",
]

GOAL_PERIOD = 12.0
"""Seconds between the goal-directed client's updates of the direction."""
GOAL_TOLERANCE_DEG = 20.0
"""Degrees off the goal's bearing the goal-directed client lets pass without a turn."""


@dataclass(frozen=True)
class Frame:
    """What a recipe may use to build its client: a narrow, typed view of the run.

    The simulator (:func:`~des_robot.experiments.build.build_simulation`) and a live run's
    client process (:mod:`des_robot.live.roles`) build the same frame, so every recipe that
    uses only these names runs in both.

    Parameters
    ----------
    model : Model
        The robot model.
    world : World
        The world (a live client knows the map as the simulator's does).
    goal : (x, y), optional
        The run's goal, for clients that need one.
    timing : Timing
        The run's time constants.
    ring : SonarRing
        The robot's sonar ring (its geometry: angles, cone, ranges).
    schedule : FiringSchedule
        The ring's firing schedule.
    seed : int
        The run's seed.
    report_goal : callable
        ``report_goal(t)``: the client says the goal is reached; the run records it and ends.
    pose_at_time : callable, optional
        ``pose_at_time(t)``: the robot's true pose at a recent instant, for ground truth in
        the trace (the simulator's only: ``None`` in a live run).
    """

    model: Model
    world: World
    goal: tuple[float, float] | None
    timing: Timing
    ring: SonarRing
    schedule: FiringSchedule
    seed: int
    report_goal: Callable[[float], None]
    pose_at_time: Callable[[float], Pose] | None = None


@dataclass(frozen=True)
class ClientRecipe:
    """How to make one client: its name, kind, default priority and process factory.

    A scenario's ``clients`` holds these; the recipe functions (:func:`navigator`,
    :func:`collision_avoidance`, :func:`goal_directed`, :func:`custom`) make them, and a
    scenario file rarely calls this constructor itself.

    Parameters
    ----------
    name : str
        The client's name (its key in the model's ``clients``, if declared there).
    kind : ClientKind
        Its kind in the paper's Figure 2.
    make : callable
        ``make(frame)``: the client's process function, from the run's :class:`Frame`.
    priority : int, optional
        1..10 (1 highest); by default the model's declared priority, else
        ``fallback_priority``.
    decision_time : float, optional
        Seconds the client takes to decide; by default ``Timing.decision_time``.
    fallback_priority : int, optional
        The priority when neither ``priority`` is given nor the model declares the client.
    factory : callable, optional
        The stock recipe function that made the recipe (``None`` for :func:`custom`), so
        that :meth:`with_args` can make a variant.
    args : mapping, optional
        The keyword arguments ``factory`` was given.

    Examples
    --------
    >>> r = navigator(period=2.0)
    >>> r.name, r.kind.value, r.args["period"]
    ('navigator', 'general controller', 2.0)
    """

    name: str
    kind: ClientKind
    make: Callable[[Frame], ClientProcess]
    priority: int | None = None
    decision_time: float | None = None
    fallback_priority: int | None = None
    """The priority when neither ``priority`` is given nor the model declares the client."""
    factory: Callable[..., ClientRecipe] | None = None
    """The stock recipe function that made this recipe (``None`` for :func:`custom`)."""
    args: Mapping[str, Any] = field(default_factory=dict)
    """The keyword arguments it was given."""

    def with_args(self, **changes: Any) -> ClientRecipe:
        """The same stock recipe with some of its arguments changed (the ablations' variants).

        Parameters
        ----------
        **changes
            Arguments of the recipe function that made this recipe, with their new values.

        Returns
        -------
        ClientRecipe
            A new recipe from the same function and the merged arguments.

        Raises
        ------
        TypeError
            If the recipe was not made by a stock recipe function (a :func:`custom` one),
            or a change names an argument the function does not take.

        Examples
        --------
        >>> navigator(period=2.0).with_args(period=0.5).args["period"]
        0.5
        """
        if self.factory is None:
            raise TypeError(f"client {self.name!r}: a custom recipe cannot be varied; "
                            f"build a new one")
        return self.factory(**{**self.args, **changes})

    def spec(self, model: Model) -> ClientSpec:
        """The signature: a given priority, else the model's declared one, else the fallback.

        Parameters
        ----------
        model : Model
            The run's model; its ``clients`` may declare this client.

        Returns
        -------
        ClientSpec
            The client's name, kind and priority.

        Raises
        ------
        ValueError
            If there is no priority at all: none given, none declared, no fallback.

        Examples
        --------
        >>> from des_robot import (Automaton, ClientKind, ClientSpec, CommandSet, CommandSpec,
        ...                        Model)
        >>> cmds = CommandSet([CommandSpec("GO"), CommandSpec("STOP")])
        >>> aut = Automaton("cart", states={"IDLE": {"initial": True, "marked": True}, "FWD": {}},
        ...                 events=cmds.events(),
        ...                 transitions=[("IDLE", "GO", "FWD"), ("FWD", "STOP", "IDLE")])
        >>> nav = ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 9)
        >>> cart = Model("cart", aut, cmds, clients={"navigator": nav})
        >>> navigator().spec(cart).priority, navigator(priority=3).spec(cart).priority
        (9, 3)
        """
        if self.priority is not None:
            return ClientSpec(self.name, self.kind, self.priority)
        declared = model.clients.get(self.name)
        if declared is not None:
            return declared
        if self.fallback_priority is None:
            raise ValueError(f"client {self.name!r} has no priority: declare it in the model's "
                             f"clients or pass priority=")
        return ClientSpec(self.name, self.kind, self.fallback_priority)


def reaction_table(model: Model, client: str, table: str | None = None) -> str:
    """The table a reaction client uses, checked to be usable as the paper's Table 1 is.

    ``table`` if given, else the one the model's ``reactions`` names for ``client``, else the
    model's only wired table. The table must be wired (every input but ``state`` fed by a
    logical sensor), have a ``state`` input whose values are states of the automaton (the
    states it reacts in), and output only commands the robot binds to a drive action.

    Raises
    ------
    ValueError
        Naming the client, the table and what is missing.
    """
    if table is None:
        table = model.reactions.get(client)
    if table is None:
        wired = list(model.wiring)
        if len(wired) != 1:
            raise ValueError(f"client {client!r}: the model names no table for it (declare "
                             f"Model(reactions={{{client!r}: TABLE}})); wired tables: "
                             f"{sorted(wired)!r}")
        table = wired[0]
    if table not in model.tables:
        raise ValueError(f"client {client!r}: the model has no table {table!r}; it has "
                         f"{sorted(model.tables)!r}")
    tab = model.tables[table]
    problems = []
    if table not in model.wiring:
        problems.append("no wiring (Model(wiring=...): which logical sensor feeds each "
                        f"input of {list(tab.columns)!r})")
    states = tab.domains.get("state")
    if states is None:
        problems.append("no 'state' input (the broadcast state the table reacts in)")
    else:
        unknown = sorted(set(states) - set(model.automaton.states))
        if unknown:
            problems.append(f"its 'state' values {unknown!r} are not states of the automaton")
    bound = model.robot.bindings if model.robot is not None else {}
    outputs = sorted({c.name for row in tab.rows for c in _commands(row.output)})
    unbound = [c for c in outputs if c not in bound]
    if unbound:
        problems.append(f"its commands {unbound!r} are bound to no drive action "
                        f"(Robot.bindings)")
    if problems:
        raise ValueError(f"client {client!r}, table {table!r}: " + "; ".join(problems))
    return table


def _commands(out: object) -> tuple[Command, ...]:
    if isinstance(out, OneOf):
        return tuple(out.options)
    return (out,) if isinstance(out, Command) else ()


def collision_avoidance(*, table: str | None = None, mirror: bool | None = None,
                        angle: float | None = None,
                        straight: float | None = None,
                        balance_once: bool = False, open_side: float | None = None,
                        ahead_angle: float | None = None,
                        open_free: float | None = None,
                        balance_by: str = "row",
                        sides: tuple[str, str] | None = None,
                        ahead: Mapping[str, str] | None = None,
                        close: float | Mapping[str, float] | None = None,
                        at_rest: str | None = None,
                        name: str = "collision-avoidance",
                        priority: int | None = None,
                        reply_timeout: float = 2.0) -> ClientRecipe:
    """The commanding sensor: a reaction table (F) over the logical sensors through T.

    By default it answers with the table **as written**: its own commands, turns and
    arguments, every row after every scan, TURN-L/R by the seeded draw. Every option that
    changes an answer is off unless given (the paper's reading); the figures experiments 1
    and 2 were tuned with live in ``sim/tuned.py`` and are passed by the scenarios that use
    them (``docs/scenarios.md`` lists the options, ``docs/simulation.md`` how the figures
    were chosen).

    Parameters
    ----------
    table : str, optional
        The reaction table; else the one the model's ``reactions`` names for this client.
        The model's ``wiring`` says which logical sensor feeds each of its inputs; both are
        checked when the run is built (:func:`reaction_table`).
    mirror : bool, optional
        Swap the commands the robot binds to ``turn-left`` and ``turn-right`` in the
        table's answers. ``None``: what the model's
        :class:`~des_robot.core.reaction.Reaction` for the table declares (``mirror=True``
        on the LABMATE, whose printed Table 1 turns towards the close side), else no swap.
    angle : float, optional
        Degrees replacing the table's turning angle (in the balancing rows only, when
        ``ahead_angle`` is given too). ``None``: the table's own angle.
    straight : float, optional
        Bound (the command's unit) given to the straight commands (bound to ``forward``
        and ``backward``) the table gives without a distance, so that a reaction ends and
        the server's hold on its priority is released. ``None``: left as the table says.
    balance_once : bool
        Answer a balancing row (its ``ahead`` input reads far) once, when the readings enter
        it, and not again until they leave it; rows with something close ahead are answered
        after every scan. Needs the look-ahead input per state (``ahead``). ``False``: every
        row after every scan.
    open_side : float, optional
        Metres by which one side's transducers must read farther on average for TURN-L/R to
        turn towards it (needs ``sides``). ``None``: no such rule.
    ahead_angle : float, optional
        Degrees replacing the turning angle of the rows with something close ahead (with
        ``balance_once``). ``None``: ``angle``, else the table's own.
    open_free : float, optional
        Metres a side transducer must read for TURN-L/R to take the smaller turn that brings
        it ahead (needs ``sides`` and ``ahead``; ``open_side`` decides a tie). ``None``: no
        such rule.
    balance_by : {"row", "answer"}
        What ``balance_once`` keys "answered" by: the table's row, or its answer (so that a
        change of an input the answer does not depend on does not count as a new row).
    sides : (str, str), optional
        The left and the right input; else the model's ``Reaction`` declaration.
    ahead : mapping state -> input, optional
        The input that looks where the robot goes in each state; else the model's
        ``Reaction`` declaration.
    close : float or mapping input -> float, optional
        Metres: moves the upper edge of the lowest band of each input's interpretation for
        this client only (hysteresis kept); a mapping moves it for those inputs only.
        ``None``: the model's bands as they are.
    at_rest : str, optional
        A state of the table's ``state`` column (``"FORWARD"`` on the LABMATE): at rest,
        while that state's look-ahead input (``ahead``, else the model's ``Reaction``)
        reads close, the table's rows of that state answer, so that a robot at rest facing
        something turns or backs away (a stop is not sent: it is at rest already).
        ``None``: no reaction at rest (the paper's). Meant beside a supervisor that
        refuses the forward command while the front is close (``sim/hold_stop.py``).
    name : str
        The client's name.
    priority : int, optional
        Its priority; else the model's declared one, else 1 (the paper's Section 5.3
        reserves 1 for collision avoidance).
    reply_timeout : float
        Seconds it waits for the server's answer to a command before reacting again.

    Returns
    -------
    ClientRecipe
        Its factory checks the names against the model (a name that is not an input of the
        table, or a state it does not react in, stops the run before it starts) and builds
        one :class:`~des_robot.runtime.avoidance.AvoidanceConfig` for
        :func:`des_robot.runtime.clients.avoid_collisions`.

    Examples
    --------
    >>> collision_avoidance().args["mirror"] is None  # the model's reading
    True
    >>> collision_avoidance(angle=20.0).with_args(angle=None).args["angle"] is None
    True
    """

    def make(frame: Frame) -> ClientProcess:
        model = frame.model
        tname = reaction_table(model, name, table)
        labels = {}
        own: dict[str, Bands] = {}
        for col, feed in model.wiring[tname].items():
            bands = model.bands_for(feed)
            if bands is not None:
                labels[col] = bands.bands[0].label
                edge = close.get(col) if isinstance(close, Mapping) else close
                if edge is not None:
                    own[col] = _moved(bands, edge, name, col)
        if isinstance(close, Mapping) and set(close) - set(labels):
            raise ValueError(f"client {name!r}: close names {sorted(set(close) - set(labels))!r}"
                             f", which are not inputs of table {tname!r} ({sorted(labels)!r})")
        side, look = _roles(model, tname, name, sides, ahead)
        order = (_open_order(model, tname, look, side)
                 if open_free is not None and side is not None else None)
        declared = _reaction_for(model, name, tname)
        swap = mirror if mirror is not None else (declared is not None and declared.mirror)
        turns = [a for a in builtin.TURNS if model.robot is None
                 or model.robot.command_for(a) is None]
        if swap is True and turns:
            raise ValueError(f"client {name!r}: mirror swaps the turns, but the robot binds no "
                             f"command to {turns!r} (Robot.bindings); give mirror=False")
        rest = None
        if at_rest is not None:
            reacting = list(model.tables[tname].domains.get("state", ()))
            if at_rest not in reacting:
                raise ValueError(f"client {name!r}: at_rest={at_rest!r} is not a state table "
                                 f"{tname!r} reacts in ({reacting!r})")
            if at_rest not in look:
                raise ValueError(f"client {name!r}: at_rest={at_rest!r} needs the input that "
                                 f"looks ahead in it (ahead=, or the model's Reaction); it "
                                 f"has them for {sorted(look)!r}")
            rest = (at_rest, look[at_rest])
        try:
            config = AvoidanceConfig(
                model.tables[tname], model.inputs_of(tname), mirror=swap, angle=angle,
                ahead_angle=ahead_angle, straight=straight, reply_timeout=reply_timeout,
                close=labels, ahead=look if balance_once and look else None,
                balance_by=balance_by, sides=side, open_side=open_side, open_free=open_free,
                open_order=order, bands=own or None, at_rest=rest)
        except ValueError as exc:
            raise ValueError(f"client {name!r}: {exc}") from None
        return functools.partial(builtin.avoid_collisions, config=config)

    return ClientRecipe(name, ClientKind.COMMANDING_SENSOR, make, priority, fallback_priority=1,
                        factory=collision_avoidance, args=_given(locals(), make))


def _moved(bands: Bands, close: float, client: str, column: str) -> Bands:
    """``bands`` with the boundary between its first two bands moved to ``close`` metres.

    Raises
    ------
    ValueError
        If ``close`` is not inside the second band's span (naming the client and input).
    """
    items = list(bands.bands)
    if len(items) < 2 or not items[0].low < close < items[1].high:
        raise ValueError(f"client {client!r}: close={close!r} m is not between the low end "
                         f"of {bands.name!r} and the top of its second band (input {column!r})")
    first, second = items[0], items[1]
    moved = [(first.label, first.low, close), (second.label, close, second.high),
             *((b.label, b.low, b.high) for b in items[2:])]
    return Bands(f"{bands.name}@{close:g}", moved, range=bands.range,
                 hysteresis=bands.hysteresis)


def _roles(model: Model, table: str, client: str, sides: tuple[str, str] | None,
           ahead: Mapping[str, str] | None
           ) -> tuple[tuple[str, str] | None, dict[str, str]]:
    """The side inputs (left, right) and the look-ahead input per state of a reaction table.

    From the recipe's arguments, else from the model's :class:`~des_robot.core.reaction.
    Reaction` for ``table``: the client's own, else any that names the table.

    Raises
    ------
    ValueError
        Naming the client, the table and the name that is not an input (or state) of it.
    """
    where = ("the recipe's arguments" if sides is not None or ahead is not None else
             "the model's reactions")
    declared = _reaction_for(model, client, table)
    if sides is None and declared is not None:
        sides = declared.sides
    if ahead is None:
        ahead = declared.ahead if declared is not None else {}
    if not isinstance(ahead, Mapping):
        raise ValueError(f"client {client!r}, table {table!r}: ahead must map a state to an "
                         f"input, got {ahead!r}")
    inputs = set(model.inputs_of(table))
    states = set(model.tables[table].domains.get("state", ()))
    problems = []
    if sides is not None:
        if len(sides) != 2:
            problems.append(f"sides must be (left input, right input), got {sides!r}")
        else:
            problems += [f"{role} side {i!r} is not an input" for role, i in
                         zip(("left", "right"), sides, strict=True) if i not in inputs]
    for state, i in ahead.items():
        if state not in states:
            problems.append(f"ahead names state {state!r}, which the table does not react in "
                            f"(its states: {sorted(states)!r})")
        if i not in inputs:
            problems.append(f"ahead input {i!r} (in {state}) is not an input")
    if problems:
        raise ValueError(f"client {client!r}, table {table!r} ({where}): "
                         + "; ".join(problems) + f"; its inputs are {sorted(inputs)!r}")
    return (tuple(sides) if sides is not None else None), dict(ahead)  # type: ignore[return-value]


def _reaction_for(model: Model, client: str, table: str) -> Reaction | None:
    """The model's declared reaction of ``client`` if it uses ``table``, else any on it."""
    own = model.reactions.of(client)
    if own is not None and own.table == table:
        return own
    return next((r for r in model.reactions.declarations().values() if r.table == table),
                None)


def _open_order(model: Model, table: str, ahead: Mapping[str, str],
                sides: tuple[str, str]
                ) -> dict[str, tuple[tuple[int, ...], tuple[int, ...]]] | None:
    """Per state, the side transducers each turn brings ahead, nearest the way ahead first.

    ``sides`` names the table's left and right inputs. The first tuple holds those a
    counter-clockwise turn (turn-left) brings ahead, the second those a clockwise one
    does; ``None`` when the robot has no ring.
    """
    wiring = model.inputs_of(table)
    if model.robot is None or model.robot.sonar is None:
        return None
    axes = model.robot.sonar.axes
    side = [i for k in sides for i in model.sensors[wiring[k]].sensors]
    out = {}
    for state, look in ahead.items():
        idx = model.sensors[wiring[look]].sensors
        a = math.atan2(sum(math.sin(axes[i]) for i in idx), sum(math.cos(axes[i]) for i in idx))
        off = {i: wrap_angle(axes[i] - a) for i in side}
        ccw = sorted((i for i in side if off[i] > 0), key=lambda i: off[i])
        cw = sorted((i for i in side if off[i] < 0), key=lambda i: -off[i])
        if ccw and cw:
            out[state] = (tuple(ccw), tuple(cw))
    return out or None


def navigator(*, period: float | None = None, name: str = "navigator",
              priority: int | None = None, command: str | None = None) -> ClientRecipe:
    """The simple navigator: sends a forward command every ``period`` s, whatever the state.

    Parameters
    ----------
    period : float, optional
        Seconds between commands; ``Timing.navigator_period`` if omitted.
    name : str, default "navigator"
        The client's name.
    priority : int, optional
        1..10 (1 highest); by default the model's declared priority.
    command : str, optional
        The command sent; by default the one the model's robot binds to ``forward``
        (GO-FRWD on the LABMATE).

    Returns
    -------
    ClientRecipe
        The recipe, for a scenario's ``clients``. Building the run refuses it, naming the
        client, if the robot binds no command to ``forward`` and none is given, or
        ``command`` is not a command of the model.

    Examples
    --------
    >>> r = navigator(period=0.5, priority=9)
    >>> r.name, r.priority, r.args["period"]
    ('navigator', 9, 0.5)
    """

    def make(frame: Frame) -> ClientProcess:
        p = frame.timing.navigator_period if period is None else period
        cmd = command
        if cmd is None:
            robot = frame.model.robot
            cmd = robot.command_for("forward") if robot is not None else None
            if cmd is None:
                raise ValueError(f"client {name!r}: the robot binds no command to 'forward' "
                                 f"(Robot.bindings); give navigator(command=...)")
        if cmd not in frame.model.commands:
            raise ValueError(f"client {name!r}: command {cmd!r} is not a command of the model")
        return functools.partial(builtin.navigator, period=p, command=cmd)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority,
                        factory=navigator, args=_given(locals(), make))


GOAL_ACTIONS = ("get-position", "turn-left", "turn-right", "stop")
"""The drive actions the goal-directed client sends the robot's commands for."""


def goal_directed(*, reach: float = 0.5, period: float = GOAL_PERIOD,
                  tolerance: float = GOAL_TOLERANCE_DEG, step: float | None = None,
                  name: str = "goal-directed",
                  priority: int | None = None, near: float | None = None,
                  near_priority: int | None = None) -> ClientRecipe:
    """The goal-directed client of experiment 2 (needs the scenario's goal).

    Every ``period`` seconds it turns the robot towards the goal when the bearing is more
    than ``tolerance`` degrees off: by the whole bearing, or by at most ``step`` degrees when
    given; it never reads the sonar. It sends the commands the robot binds to
    :data:`GOAL_ACTIONS`. With ``near`` (metres) and ``near_priority``, it sends with
    ``near_priority`` while the robot is within ``near`` of the goal, with its own priority
    farther away (a dynamic priority: sim/priorities.py).

    Parameters
    ----------
    reach : float, default 0.5
        Distance to the goal (m) at which the goal counts as reached and the run ends.
    period : float, default 12.0
        Seconds between its updates of the direction (:data:`GOAL_PERIOD`).
    tolerance : float, default 20.0
        Degrees off the goal's bearing let pass without a turn (:data:`GOAL_TOLERANCE_DEG`).
    step : float, optional
        The largest turn (degrees) of one update; by default the whole bearing.
    name : str, default "goal-directed"
        The client's name.
    priority : int, optional
        1..10 (1 highest); by default the model's declared priority.
    near : float, optional
        Distance to the goal (m) within which it sends with ``near_priority``.
    near_priority : int, optional
        1..10, its priority within ``near`` of the goal (give both or neither).

    Returns
    -------
    ClientRecipe
        The recipe. Building the run refuses it, naming the client, if the scenario has no
        goal or the robot binds no command to one of :data:`GOAL_ACTIONS`.

    Raises
    ------
    ValueError
        If only one of ``near`` and ``near_priority`` is given, ``near`` is not a positive
        number, or ``near_priority`` is outside 1..10.

    Examples
    --------
    >>> r = goal_directed(reach=0.3, step=30)
    >>> r.name, r.args["reach"], r.args["step"], r.args["tolerance"]
    ('goal-directed', 0.3, 30, 20.0)
    """
    if (near is None) != (near_priority is None):
        raise ValueError(f"client {name!r}: give near and near_priority together, got "
                         f"near={near!r}, near_priority={near_priority!r}")
    if near is not None:
        if isinstance(near, bool) or not isinstance(near, (int, float)) or not near > 0:
            raise ValueError(f"client {name!r}: near must be a positive number of metres, "
                             f"got {near!r}")
        check_priority(near_priority, f"client {name!r}: near_priority")

    def make(frame: Frame) -> ClientProcess:
        if frame.goal is None:
            raise ValueError(f"client {name!r} needs a goal: give the scenario goal=")
        # the client sends the commands the robot binds to these actions: a robot that
        # lacks one is refused before the run, not in it
        robot = frame.model.robot
        lacking = [a for a in GOAL_ACTIONS if robot is None or robot.command_for(a) is None]
        if lacking:
            raise ValueError(f"client {name!r}: the robot binds no command to "
                             f"{lacking!r}, which it needs (Robot.bindings)")
        return functools.partial(builtin.goal_directed, goal=frame.goal, reach=reach,
                                 period=period, tolerance=math.radians(tolerance),
                                 step=None if step is None else math.radians(step),
                                 on_goal=frame.report_goal, near=near,
                                 near_priority=near_priority)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority,
                        factory=goal_directed, args=_given(locals(), make))


def _given(scope: Mapping[str, Any], make: object) -> dict[str, Any]:
    """A recipe function's arguments, from its ``locals()`` (without the inner ``make``)."""
    return {k: v for k, v in scope.items() if v is not make}


def custom(name: str, process: ClientProcess, *, priority: int,
           kind: ClientKind = ClientKind.GENERAL_CONTROLLER,
           decision_time: float | None = None) -> ClientRecipe:
    """A client of your own: ``process(ctx)`` is a generator that yields SimPy events.

    Parameters
    ----------
    name : str
        The client's name.
    process : callable
        ``process(ctx)``, a generator function: ``ctx`` is the client's
        :class:`~des_robot.runtime.context.ClientContext` (``ctx.decide()``,
        ``ctx.send(command, arg)``, ``ctx.env``, the logical sensors' readings).
    priority : int
        1..10 (1 highest).
    kind : ClientKind, default ClientKind.GENERAL_CONTROLLER
        Its kind in the paper's Figure 2.
    decision_time : float, optional
        Seconds it takes to decide; by default ``Timing.decision_time``.

    Returns
    -------
    ClientRecipe
        The recipe; it cannot be varied with :meth:`ClientRecipe.with_args`.

    Raises
    ------
    TypeError
        If ``name`` is not a string or ``process`` is not callable (refused here, in the
        scenario file, rather than when the run starts).

    Examples
    --------
    >>> def forward_every_second(ctx):
    ...     while True:
    ...         yield ctx.decide()
    ...         ctx.send(ctx.bound("forward"), 0)
    ...         yield ctx.env.timeout(1.0)
    >>> custom("pusher", forward_every_second, priority=8).priority
    8
    >>> custom("pusher", "forward", priority=8)
    Traceback (most recent call last):
    ...
    TypeError: custom client 'pusher': process must be a generator function process(ctx), \
got 'forward' (str)
    """
    if not isinstance(name, str) or not name:
        raise TypeError(f"custom client: name must be a non-empty string, got {name!r}")
    if not callable(process):
        raise TypeError(f"custom client {name!r}: process must be a generator function "
                        f"process(ctx), got {process!r} ({type(process).__name__})")
    return ClientRecipe(name, kind, lambda frame: process, priority, decision_time)
