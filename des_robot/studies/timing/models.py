"""The two control schemes as scenario recipes: centralized and distributed.

A :class:`Scheme` names the clients of one control strategy (as
:class:`~des_robot.experiments.recipes.ClientRecipe` objects, built for given sensor costs)
and the role each client plays, which the metrics need to tell an avoiding command from a
navigating one.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from des_robot.core.interpretation import Bands
from des_robot.core.model import Model
from des_robot.core.sensors import ClientKind, LogicalSensor
from des_robot.core.table import DecisionTable
from des_robot.errors import one_of
from des_robot.experiments.recipes import ClientRecipe, Frame, reaction_table
from des_robot.runtime.system import ClientProcess
from des_robot.studies.timing.clients import (
    central_controller,
    feedback_navigator,
    parallel_avoidance,
)
from des_robot.studies.timing.sensing import SensorCosts

__all__ = ["REACTION", "ROLES", "SCHEMES", "Scheme", "centralized", "distributed",
           "reaction_mirror", "study_table"]

REACTION = "collision-avoidance"
"""The reaction client whose declaration (``Model.reactions``) both schemes answer from."""

ROLES = ("avoidance", "navigation", "central")
"""What a client does: avoids obstacles, navigates, or both (the central controller)."""


@dataclass(frozen=True)
class Scheme:
    """A control strategy: its clients for given sensor costs, and their roles.

    Parameters
    ----------
    name : str
        As given to ``--vary scheme=...``.
    clients : callable
        ``clients(costs) -> list of ClientRecipe``.
    roles : mapping
        Client name -> one of :data:`ROLES`.
    bound : str or None
        Which analytic reaction bound applies (``"centralized"`` or ``"distributed"``, see
        :mod:`des_robot.studies.timing.bound`), or ``None`` for none.
    """

    name: str
    clients: Callable[[SensorCosts], list[ClientRecipe]]
    roles: Mapping[str, str] = field(default_factory=dict)
    bound: str | None = None
    description: str = ""

    def __post_init__(self) -> None:
        bad = sorted(k for k, v in self.roles.items() if v not in ROLES)
        if bad:
            raise ValueError(one_of(f"scheme {self.name!r}: roles[{bad[0]!r}]: role",
                                    self.roles[bad[0]], ROLES))
        if self.bound not in (None, "centralized", "distributed"):
            raise ValueError(one_of(f"scheme {self.name!r}: bound", self.bound,
                                    ["centralized", "distributed", None]))


def study_table(model: Model, table: str | None = None, who: str = REACTION) -> str:
    """The name of the study's reaction table, checked to be usable as one.

    ``table``, else the one the model declares for :data:`REACTION` (``Model.reactions``),
    else the model's only wired table (:func:`~des_robot.experiments.recipes.reaction_table`).
    """
    if table is None:
        table = model.reactions.get(REACTION)
    return reaction_table(model, who, table)


def reaction_mirror(model: Model, mirror: bool | None) -> bool:
    """Whether the schemes swap the table's turns: ``mirror`` if given, else the model's.

    The model's reading is its reaction declaration's ``mirror``
    (``Model.reactions[REACTION].mirror``, the LABMATE's ``True``); a model that declares no
    reaction for :data:`REACTION` has its table read as written.
    """
    if mirror is not None:
        return mirror
    declared = model.reactions.of(REACTION)
    return declared is not None and declared.mirror


def _inputs(frame: Frame, table: str | None, who: str
            ) -> tuple[DecisionTable, dict[str, LogicalSensor], dict[str, Bands]]:
    """The reaction table, its input columns' logical sensors and their interpretations.

    ``table`` if given, else the table the model's ``reactions`` give the
    ``collision-avoidance`` client, else the model's only wired table.
    """
    model = frame.model
    table = study_table(model, table, who)
    wired = model.inputs_of(table)
    if not wired:
        raise ValueError(f"client {who!r}: table {table!r} has no wiring in the model (which "
                         f"logical sensor feeds each input: Model(wiring=...))")
    inputs = {col: model.sensors[ls] for col, ls in wired.items()}
    bands = {}
    for col in wired:
        b = model.bands_for(model.wiring[table][col])
        if b is None:  # pragma: no cover - the model refuses such wiring when declared
            raise ValueError(f"client {who!r}: no interpretation for input {col!r}")
        bands[col] = b
    return model.tables[table], inputs, bands


def centralized(costs: SensorCosts | None = None, *, name: str = "central",
                priority: int = 1, table: str | None = None, mirror: bool | None = None,
                angle: float | None = None, begin: float | None = None) -> ClientRecipe:
    """The conventional scheme's one client (see :func:`~.clients.central_controller`).

    It reads every transducer of the model's ring and answers from the model's reaction
    table (:func:`study_table`), its turns swapped as :func:`reaction_mirror` says.
    ``begin``: the instant its first pass starts (the phase of a timed witness,
    :mod:`.replay`); default at the first echo.

    Examples
    --------
    >>> centralized().name
    'central'
    """
    c = costs or SensorCosts()
    if begin is not None and (isinstance(begin, bool) or not isinstance(begin, (int, float))
                              or not math.isfinite(begin) or begin < 0):
        raise ValueError(f"centralized({name!r}): begin must be a time >= 0 s, got {begin!r}")

    def make(frame: Frame) -> ClientProcess:
        tab, inputs, bands = _inputs(frame, table, name)
        return functools.partial(central_controller, table=tab, inputs=inputs,
                                 bands=bands, costs=c, t_m=frame.schedule.t_m,
                                 mirror=reaction_mirror(frame.model, mirror), angle=angle,
                                 groups=frame.schedule.groups, begin=begin)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority)


def distributed(costs: SensorCosts | None = None, *, avoidance: str = "collision-avoidance",
                navigator: str = "navigator", table: str | None = None,
                mirror: bool | None = None, angle: float | None = None) -> list[ClientRecipe]:
    """The distributed scheme's clients: parallel collision avoidance and the navigator.

    The avoidance is one process per logical sensor the model wires into its reaction table
    (:func:`study_table`; four on the LABMATE, three on a robot that declares three) and the
    decider; its turns are swapped as :func:`reaction_mirror` says. Their priorities are the
    model's (1 and 9 for the LABMATE).

    Examples
    --------
    >>> [r.name for r in distributed()]
    ['collision-avoidance', 'navigator']
    """
    c = costs or SensorCosts()

    def make_avoidance(frame: Frame) -> ClientProcess:
        tab, inputs, bands = _inputs(frame, table, avoidance)
        return functools.partial(parallel_avoidance, table=tab, inputs=inputs,
                                 bands=bands, costs=c, t_m=frame.schedule.t_m,
                                 latency=frame.timing.message_latency,
                                 mirror=reaction_mirror(frame.model, mirror), angle=angle,
                                 groups=frame.schedule.groups)

    def make_navigator(frame: Frame) -> ClientProcess:
        return feedback_navigator

    return [ClientRecipe(avoidance, ClientKind.COMMANDING_SENSOR, make_avoidance),
            ClientRecipe(navigator, ClientKind.GENERAL_CONTROLLER, make_navigator)]


SCHEMES: dict[str, Scheme] = {
    "centralized": Scheme(
        "centralized", lambda costs: [centralized(costs)], {"central": "central"},
        bound="centralized",
        description="one controller reads, interprets and decides for all N sensors"),
    "distributed": Scheme(
        "distributed", distributed,
        {"collision-avoidance": "avoidance", "navigator": "navigation"}, bound="distributed",
        description="the model's logical sensors in parallel, a decider and a navigator"),
}
"""The built-in schemes, by name."""
