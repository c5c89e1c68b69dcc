"""A model: one robot's automaton, commands, tables, sensors, clients and declared checks."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from des_robot.core.automaton import Automaton
from des_robot.core.check import Check, CheckResult, valid
from des_robot.core.commands import CommandSet
from des_robot.core.interpretation import Bands
from des_robot.core.sensors import ClientSpec, LogicalSensor
from des_robot.core.table import Command, DecisionTable, OneOf
from des_robot.errors import DeclarationError

__all__ = ["Model"]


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
        Free-form physical parameters (speeds, sizes) for the runtime.
    supervisors : mapping name -> Supervisor
        Supervisors on this robot (:class:`des_robot.supervisory.Supervisor`): ``check``
        runs their checks, the runtime can enforce them.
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
    supervisors: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "checks", tuple(self.checks))
        problems = []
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
