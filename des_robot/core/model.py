"""A model: one robot's automaton, commands, tables, sensors, clients and declared checks."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from des_robot.core.automaton import Automaton
from des_robot.core.check import Check, CheckResult, valid
from des_robot.core.commands import CommandSet
from des_robot.core.interpretation import Bands
from des_robot.core.reaction import Reaction
from des_robot.core.robot import Feed, Robot
from des_robot.core.sensors import ClientSpec, LogicalSensor
from des_robot.core.table import Command, DecisionTable, OneOf
from des_robot.errors import DeclarationError

__all__ = ["Model", "Reactions", "ring_parameters"]

_RING_KEYS = ("n_sensors", "first_angle", "theta", "y_min", "y_max", "mount_radius")


def ring_parameters(robot: Robot) -> dict[str, Any]:
    """The ring's figures under the keys of :attr:`Model.parameters` (for older readers)."""
    s = robot.sonar
    if s is None:
        return {}
    out: dict[str, Any] = {"n_sensors": s.n, "theta": s.theta,
                           "y_min": s.y_min, "y_max": s.y_max,
                           "mount_radius": s.reach}
    if s.even:
        out["first_angle"] = s.first_angle
    return out


class Reactions(Mapping[str, str]):
    """A model's reaction clients: client -> table name, with each one's declaration.

    Read as a mapping it gives the table each client answers from (``reactions[client]``);
    :meth:`of` gives the whole :class:`~des_robot.core.reaction.Reaction`, with the roles of
    the table's inputs. Built by :class:`Model` from what the model file declares (a
    ``Reaction``, or a bare table name for a reaction with no roles).
    """

    def __init__(self, declared: Mapping[str, Reaction]) -> None:
        self._declared = dict(declared)

    def of(self, client: str) -> Reaction | None:
        """The declaration of ``client``'s reaction, or ``None`` if the model has none."""
        return self._declared.get(client)

    def declarations(self) -> dict[str, Reaction]:
        """Every client's declaration."""
        return dict(self._declared)

    def __getitem__(self, client: str) -> str:
        return self._declared[client].table

    def __iter__(self) -> Iterator[str]:
        return iter(self._declared)

    def __len__(self) -> int:
        return len(self._declared)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Reactions):
            return self._declared == other._declared
        return super().__eq__(other)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"Reactions({self._declared!r})"


@dataclass(frozen=True)
class Model:
    """Everything a model file declares about one robot, cross-checked at construction.

    Parameters
    ----------
    name : str
        Name of the robot model.
    automaton : Automaton
        The command/state automaton the low-level controller enforces.
    commands : CommandSet
        The commands; each must be an event of ``automaton``.
    tables : mapping name -> DecisionTable
        Decision functions (F); their output commands must be declared in ``commands``.
    interpretations : mapping name -> Bands
        Interpretations (T).
    sensors : mapping name -> LogicalSensor
        The logical sensors.
    clients : mapping name -> ClientSpec
        Client signatures with their priorities.
    checks : iterable of Check
        Properties the model must satisfy, besides every object's own validation.
    parameters : mapping
        Free-form figures for your own clients. With a ``robot`` that has a sonar ring, the
        ring's figures are added under ``n_sensors``, ``first_angle``, ``theta``, ``y_min``,
        ``y_max`` and ``mount_radius`` (and may not be given here too).
    robot : Robot, optional
        The robot itself: body, drive, sonar ring, bumpers and command bindings
        (:mod:`des_robot.core.robot`). The simulator, plots and analyses read it.
    wiring : mapping table -> (mapping input -> Feed or sensor name)
        Which logical sensor, through which interpretation, feeds each input of a table;
        every input but ``state`` of a wired table must be fed.
    reactions : mapping client -> Reaction or table name
        The table each reaction client (``collision_avoidance``) answers from and the roles
        of its inputs (:class:`~des_robot.core.reaction.Reaction`); a bare table name is a
        reaction with no roles. Kept as :class:`Reactions`: ``model.reactions[client]`` is
        the table's name, ``model.reactions.of(client)`` the declaration.
    supervisors : mapping name -> Supervisor
        Supervisors on this robot (:class:`des_robot.supervisory.Supervisor`): ``check``
        runs their checks, the runtime can enforce them.

    Raises
    ------
    DeclarationError
        Listing every problem found across the parts: a command missing from the
        automaton's alphabet, a table output that is not a command, a binding, wiring or
        reaction naming what the model lacks, a sensor index outside the ring.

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
    >>> cart.rest_state, [r.passed for r in cart.run_checks()]
    ('IDLE', [True])
    >>> Model("cart", cart.automaton, CommandSet([CommandSpec("GO"), CommandSpec("JUMP")]))
    Traceback (most recent call last):
    ...
    des_robot.errors.DeclarationError: invalid declaration in 'cart': commands missing from \
the automaton's alphabet: ['JUMP']
    """

    name: str
    automaton: Automaton
    commands: CommandSet
    tables: Mapping[str, DecisionTable] = field(default_factory=dict)
    interpretations: Mapping[str, Bands] = field(default_factory=dict)
    sensors: Mapping[str, LogicalSensor] = field(default_factory=dict)
    clients: Mapping[str, ClientSpec] = field(default_factory=dict)
    checks: tuple[Check, ...] = ()
    parameters: Mapping[str, Any] = field(default_factory=dict)
    robot: Robot | None = None
    wiring: Mapping[str, Mapping[str, Feed | str]] = field(default_factory=dict)
    reactions: Reactions = field(default_factory=lambda: Reactions({}))
    supervisors: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "checks", tuple(self.checks))
        problems: list[str] = []
        if self.robot is not None:
            if not isinstance(self.robot, Robot):
                problems.append(f"robot must be a Robot, got {self.robot!r}")
            else:
                problems += self._robot_problems(self.robot)
        problems += self._wiring_problems()
        problems += self._reaction_problems()
        if not isinstance(self.automaton, Automaton):
            problems.append(f"automaton must be an Automaton, got {self.automaton!r}")
        else:
            missing = sorted(set(self.commands) - set(self.automaton.events))
            if missing:
                problems.append(f"commands missing from the automaton's alphabet: {missing!r}")
        for tname, table in self.tables.items():
            for n, row in enumerate(table.rows, start=1):
                out = row.output
                named = out.options if isinstance(out, OneOf) else (
                    (out,) if isinstance(out, Command) else ())
                for c in named:
                    if c.name not in self.commands:
                        problems.append(f"table {tname!r} row {n}: output command {c.name!r} "
                                        f"is not declared")
        for sname, sup in self.supervisors.items():
            if not callable(getattr(sup, "checks", None)) or not isinstance(
                    getattr(sup, "automaton", None), Automaton):
                problems.append(f"supervisor {sname!r} must be a Supervisor, got {sup!r}")
        for check in self.checks:
            if not isinstance(check, Check):
                problems.append(f"checks must be Check objects, got {check!r}")
        n_sensors = self.parameters.get("n_sensors")
        if isinstance(n_sensors, int):
            for s in self.sensors.values():
                bad = [i for i in s.sensors if not 0 <= i < n_sensors]
                if bad:
                    problems.append(f"logical sensor {s.name!r} names sensors {bad!r} outside "
                                    f"0..{n_sensors - 1}")
        if problems:
            raise DeclarationError(problems, subject=self.name)

    @property
    def rest_state(self) -> str:
        """The state of a robot at rest: the automaton's initial state (the LABMATE's IDLE).

        The runtime asks this instead of naming a state: a motion that ends leaves the robot
        here, clients wait for it before a new manoeuvre, plots draw it grey.
        """
        return self.automaton.initial

    @property
    def fault_states(self) -> tuple[str, ...]:
        """The automaton's fault states (the LABMATE's FAULT), in declaration order."""
        return self.automaton.fault_states

    def _robot_problems(self, robot: Robot) -> list[str]:
        problems = []
        for cmd in robot.bindings:
            if cmd not in self.commands:
                problems.append(f"robot.bindings[{cmd!r}] names no command of the model; "
                                f"commands: {list(self.commands)!r}")
        events = set(self.automaton.events) if isinstance(self.automaton, Automaton) else set()
        bumpers = robot.bumpers
        if bumpers.sides or bumpers.arcs:
            problems += self._uncontrollable("robot.bumpers.event", bumpers.event)
        if robot.touch_event is not None:
            problems += self._uncontrollable("robot.touch_event", robot.touch_event)
        if robot.done_event is not None and robot.done_event not in events:
            problems.append(f"robot.done_event {robot.done_event!r} is not an event of the "
                            f"automaton")
        ring = ring_parameters(robot)
        twice = sorted(k for k in _RING_KEYS if k in self.parameters
                       and self.parameters[k] != ring.get(k))
        if ring and twice:
            problems.append(f"parameters {twice!r} repeat the robot's sonar ring; declare "
                            f"them once, in robot.sonar")
        elif ring:
            object.__setattr__(self, "parameters", {**self.parameters, **ring})
        return problems

    def _uncontrollable(self, what: str, event: str) -> list[str]:
        """A problem unless ``event`` is an uncontrollable event of the automaton."""
        aut = self.automaton
        if not isinstance(aut, Automaton):
            return []
        if event not in aut.events:
            return [f"{what} {event!r} is not an event of the automaton; events: "
                    f"{sorted(aut.events)!r}"]
        if aut.events[event].controllable:
            return [f"{what} {event!r} must be an uncontrollable event of the automaton "
                    f"(declare it Event({event!r}, controllable=False)): a contact is not "
                    f"the controller's to cause or prevent"]
        return []

    def _wiring_problems(self) -> list[str]:
        problems = []
        wiring: dict[str, dict[str, Feed]] = {}
        fed: dict[str, str | None] = {}
        for tname, inputs in self.wiring.items():
            table = self.tables.get(tname)
            if table is None:
                problems.append(f"wiring[{tname!r}]: no such table; tables: "
                                f"{sorted(self.tables)!r}")
                continue
            feeds = {k: Feed(v) if isinstance(v, str) else v for k, v in inputs.items()}
            wiring[tname] = feeds
            for col in table.columns:
                if col != "state" and col not in feeds:
                    problems.append(f"wiring[{tname!r}]: table input {col!r} is bound to no "
                                    f"sensor")
            for col, feed in feeds.items():
                where = f"wiring[{tname!r}][{col!r}]"
                if not isinstance(feed, Feed):
                    problems.append(f"{where} must be a Feed or a logical sensor name, got "
                                    f"{feed!r}")
                    continue
                if col not in table.columns or col == "state":
                    problems.append(f"{where}: {col!r} is not an input of table {tname!r}; "
                                    f"inputs: {[c for c in table.columns if c != 'state']!r}")
                if feed.sensor not in self.sensors:
                    problems.append(f"{where}: logical sensor {feed.sensor!r} is not declared; "
                                    f"sensors: {sorted(self.sensors)!r}")
                    continue
                bands = self.bands_for(feed)
                if bands is None:
                    problems.append(f"{where}: no interpretation "
                                    f"{feed.interpretation or feed.sensor!r} for "
                                    f"{feed.sensor!r}; interpretations: "
                                    f"{sorted(self.interpretations)!r}")
                    continue
                if col in table.domains:
                    labels = {b.label for b in bands.bands}
                    lack = [v for v in table.domains[col] if v not in labels]
                    if lack:
                        problems.append(f"{where}: interpretation {bands.name!r} never gives "
                                        f"{lack!r}")
                if feed.sensor in fed and fed[feed.sensor] != feed.interpretation:
                    problems.append(f"{where}: logical sensor {feed.sensor!r} is read through "
                                    f"two interpretations; one per sensor")
                fed[feed.sensor] = feed.interpretation
        object.__setattr__(self, "wiring", wiring)
        return problems

    def _reaction_problems(self) -> list[str]:
        """Normalise ``reactions`` to :class:`Reactions` and check its names."""
        given: Any = self.reactions
        if isinstance(given, Reactions):
            given = given.declarations()
        if not isinstance(given, Mapping):
            object.__setattr__(self, "reactions", Reactions({}))
            return [f"reactions must map a client to a Reaction, got {given!r}"]
        problems = []
        declared: dict[str, Reaction] = {}
        for client, r in given.items():
            if isinstance(r, str):
                r = Reaction(r)
            if not isinstance(r, Reaction):
                problems.append(f"reactions[{client!r}] must be a Reaction or a table name, "
                                f"got {r!r}")
                continue
            declared[client] = r
        object.__setattr__(self, "reactions", Reactions(declared))
        states = self.automaton.states if isinstance(self.automaton, Automaton) else ()
        for client, r in declared.items():
            found = r.problems(self.tables, states, client)
            if not found and r.table not in self.wiring:
                found = [f"reactions[{client!r}]: table {r.table!r} has no wiring (which "
                         f"sensor feeds each input)"]
            problems += found
        return problems

    def sensor_interpretations(self) -> dict[str, Bands]:
        """The interpretation (T) of every logical sensor a client may read, by name.

        The model's own interpretations (per logical sensor, else its default), and where a
        table's wiring names an interpretation for a sensor that has none of its own, that
        one (the first such feed). :meth:`reading_bands` picks one sensor's.
        """
        interp = dict(self.interpretations)
        for feeds in self.wiring.values():  # the wiring names a sensor's own T
            for feed in feeds.values():
                if isinstance(feed, Feed) and feed.interpretation is not None:
                    interp.setdefault(feed.sensor, interp[feed.interpretation])
        return interp

    def reading_bands(self, sensor: str) -> Bands | None:
        """The interpretation a client's ``ctx.event(sensor)`` reads ``sensor`` through.

        Its own (:meth:`sensor_interpretations`), else the model's default (the first
        interpretation not named after a logical sensor); ``None`` if there is neither.

        Parameters
        ----------
        sensor : str
            A logical sensor's name.

        Returns
        -------
        Bands or None
            The interpretation T its readings are classified by.
        """
        interp = self.sensor_interpretations()
        if sensor in interp and sensor in self.sensors:
            return interp[sensor]
        return next((b for k, b in interp.items() if k not in self.sensors), None)

    def bands_for(self, feed: Feed | str) -> Bands | None:
        """The interpretation that reads ``feed``: its own, the sensor's, else the default.

        Parameters
        ----------
        feed : Feed or str
            A table input's feed, or a logical sensor's name (a feed of its own T).

        Returns
        -------
        Bands or None
            The feed's named interpretation, else the one named after its sensor, else the
            model's default (the first not named after a logical sensor); ``None`` if none.
        """
        if isinstance(feed, str):
            feed = Feed(feed)
        interp = self.interpretations
        if feed.interpretation is not None:
            return interp.get(feed.interpretation)
        if feed.sensor in interp:
            return interp[feed.sensor]
        return next((b for k, b in interp.items() if k not in self.sensors), None)

    def inputs_of(self, table: str) -> dict[str, str]:
        """Table input -> logical sensor, as the model wires ``table`` (empty if it does not).

        Parameters
        ----------
        table : str
            A decision table's name.

        Returns
        -------
        dict of str to str
            Each wired input's logical sensor.
        """
        return {col: f.sensor for col, f in self.wiring.get(table, {}).items()
                if isinstance(f, Feed)}

    def all_checks(self) -> list[Check]:
        """Every object's validation, then the declared checks, in a stable order."""
        out = [valid(self.automaton)]
        out += [valid(t) for t in self.tables.values()]
        out += list(self.checks)
        for sup in self.supervisors.values():
            out += sup.checks()
        return out

    def run_checks(self) -> list[CheckResult]:
        """Run :meth:`all_checks` and return their results."""
        return [c.run() for c in self.all_checks()]


def collect(namespace: Mapping[str, Any]) -> tuple[list[Model], list[Any], list[Check]]:
    """Find models, bare automata/tables and bare checks among a module's globals."""
    models = [v for v in namespace.values() if isinstance(v, Model)]
    owned = {id(x) for m in models for x in (m.automaton, *m.tables.values())}
    owned |= {id(x) for m in models for s in m.supervisors.values()
              for x in (s.spec, s.automaton)}
    loose = [v for v in namespace.values() if isinstance(v, (Automaton, DecisionTable))
             and id(v) not in owned and not getattr(v, "derived", False)]
    owned_checks = {id(c) for m in models for c in m.checks}
    checks: list[Check] = []
    for v in namespace.values():
        items: Iterable[Any] = v if isinstance(v, (list, tuple)) else [v]
        checks += [c for c in items if isinstance(c, Check) and id(c) not in owned_checks]
    return models, loose, checks
