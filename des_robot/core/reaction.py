"""A reaction client's declaration: the table it consults and the roles of its inputs.

A model names, for each reaction client (the paper's collision avoidance, a commanding
sensor), the decision table it answers from and which of that table's inputs play which
part: the two sides (``left``, ``right``), which a rule comparing how open each side is
reads, and, per state, the input that looks where the robot goes (``ahead``); and how the
table's turns are read (``mirror``: as written unless the model says otherwise). The
declaration checks its own shape where it is written; :class:`~des_robot.core.model.Model`
checks its names against the model's tables and automaton, so that ``des-robot check``
reports a misspelt input with the other declaration problems.

Examples
--------
>>> Reaction("table1", left="d_left", right="d_right", ahead={"FORWARD": "d_frwd"}).sides
('d_left', 'd_right')
>>> Reaction("table1", mirror=True).mirror
True
>>> Reaction("table1", left="d_left")
Traceback (most recent call last):
...
des_robot.errors.DeclarationError: invalid declaration in 'Reaction': Reaction 'table1': \
give both left and right, or neither (got left='d_left', right=None)
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from typing import Any

from des_robot.core.robot import _declaration
from des_robot.errors import DeclarationError

__all__ = ["Reaction"]


def _name(value: Any) -> bool:
    return isinstance(value, str) and bool(value)


@_declaration
@dataclass(frozen=True)
class Reaction:
    """The table a reaction client answers from, and the roles of the table's inputs.

    Parameters
    ----------
    table : str
        The decision table (a key of ``Model.tables``).
    left, right : str, optional
        The inputs that look to the robot's left and right (given together or not at all).
    ahead : mapping state -> input
        In each state, the input that looks where the robot goes (for the LABMATE's Table 1,
        ``d_frwd`` in FORWARD and ``d_bkwd`` in BACKWARD).
    mirror : bool
        Read the table's turns mirrored: the command the robot binds to ``turn-left`` where
        the table says the one bound to ``turn-right``, and the other way round (which is
        the same as swapping the ``left`` and ``right`` inputs' headers). ``False`` (the
        default): the table is read as written. A model declares it where its table, as
        printed, names its turns from another viewpoint (the LABMATE's Table 1, see
        ``models/labmate.py`` and ``docs/model.md``); a client's own ``mirror=`` overrides
        it.

    Raises
    ------
    DeclarationError
        Naming every field that is not a name, or a side given without the other.

    Examples
    --------
    >>> r = Reaction("table1", left="d_left", right="d_right",
    ...              ahead={"FORWARD": "d_frwd", "BACKWARD": "d_bkwd"}, mirror=True)
    >>> r.sides, r.ahead["FORWARD"]
    (('d_left', 'd_right'), 'd_frwd')
    """

    table: str
    left: str | None = None
    right: str | None = None
    ahead: Mapping[str, str] = field(default_factory=dict)
    mirror: bool = False

    def __post_init__(self) -> None:
        problems = []
        what = f"Reaction {self.table!r}"
        if not _name(self.table):
            problems.append(f"Reaction.table must be a table name, got {self.table!r}")
        if not isinstance(self.mirror, bool):
            problems.append(f"{what}: mirror must be True or False, got {self.mirror!r}")
        for role in ("left", "right"):
            value = getattr(self, role)
            if value is not None and not _name(value):
                problems.append(f"{what}: {role} must be an input name, got {value!r}")
        if (self.left is None) != (self.right is None):
            problems.append(f"{what}: give both left and right, or neither (got "
                            f"left={self.left!r}, right={self.right!r})")
        if not isinstance(self.ahead, Mapping):
            problems.append(f"{what}: ahead must map a state to an input, got {self.ahead!r}")
        else:
            object.__setattr__(self, "ahead", dict(self.ahead))
            for state, look in self.ahead.items():
                if not (_name(state) and _name(look)):
                    problems.append(f"{what}: ahead[{state!r}] must map a state name to an "
                                    f"input name, got {look!r}")
        if problems:
            raise DeclarationError(problems, subject="Reaction")

    @property
    def sides(self) -> tuple[str, str] | None:
        """``(left, right)``, or ``None`` when the declaration names no sides."""
        if self.left is None or self.right is None:
            return None
        return (self.left, self.right)

    def problems(self, tables: Mapping[str, Any], states: Collection[str], client: str
                 ) -> list[str]:
        """What is wrong with this declaration in a model with ``tables`` and ``states``.

        Parameters
        ----------
        tables : mapping of str to DecisionTable
            The model's tables by name (:class:`~des_robot.core.table.DecisionTable`).
        states : collection of str
            The automaton's states.
        client : str
            The reaction's key in the model's ``reactions``, named in the messages.

        Returns
        -------
        list of str
            One sentence per problem (an unknown table, input or state, a state the table
            does not react in); empty when the declaration fits the model.

        Examples
        --------
        >>> Reaction("avoid", left="ls").problems({}, ["IDLE"], "ca")
        Traceback (most recent call last):
        ...
        des_robot.errors.DeclarationError: invalid declaration in 'Reaction': Reaction \
'avoid': give both left and right, or neither (got left='ls', right=None)
        >>> Reaction("avoid").problems({}, ["IDLE"], "ca")
        ["reactions['ca']: no table 'avoid'; tables: []"]
        """
        where = f"reactions[{client!r}]"
        table = tables.get(self.table)
        if table is None:
            return [f"{where}: no table {self.table!r}; tables: {sorted(tables)!r}"]
        inputs = [c for c in table.columns if c != "state"]
        out = []
        named = [(role, getattr(self, role)) for role in ("left", "right")]
        named += [(f"ahead[{s!r}]", i) for s, i in self.ahead.items()]
        for role, value in named:
            if value is not None and value not in inputs:
                out.append(f"{where}.{role}: {value!r} is not an input of table "
                           f"{self.table!r}; inputs: {inputs!r}")
        reacts = table.domains.get("state")
        for state in self.ahead:
            if state not in states:
                out.append(f"{where}.ahead: {state!r} is not a state of the automaton; "
                           f"states: {sorted(states)!r}")
            elif reacts is not None and state not in reacts:
                out.append(f"{where}.ahead: table {self.table!r} does not react in "
                           f"{state!r}; its states: {sorted(reacts)!r}")
        return out
