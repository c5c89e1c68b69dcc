"""Decision tables over finite domains: the paper's F: E -> A (and T: R -> E) as lookup tables."""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final, TypeAlias

import networkx as nx

from des_robot.core.commands import Command, CommandSet
from des_robot.core.views import view
from des_robot.errors import DeclarationError, InvalidModel, one_of

__all__ = [
    "ANY",
    "CHOICE_POLICIES",
    "MAX_COMBINATIONS",
    "NO_COMMAND",
    "DecisionTable",
    "NoCommand",
    "OneOf",
    "Row",
]


class _DontCare:
    """The don't-care input value: matches every value of its column."""

    _instance: _DontCare | None = None

    def __new__(cls) -> _DontCare:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "ANY"

    def __str__(self) -> str:
        return "*"


ANY: Final = _DontCare()
"""Don't-care: a row with ``ANY`` in a column matches every value of that column."""


class NoCommand:
    """The paper's dash: the table issues no command for this combination."""

    _instance: NoCommand | None = None

    def __new__(cls) -> NoCommand:
        """Return the one shared instance."""
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "NO_COMMAND"

    def __str__(self) -> str:
        return "—"


NO_COMMAND: Final = NoCommand()
"""The "no command" output (printed as a dash, as in the paper's Table 1)."""


@dataclass(frozen=True)
class OneOf:
    """A set of alternative commands (the paper's ``TURN-L/R``), resolved by a choice policy.

    Parameters
    ----------
    options : tuple of Command
        The alternatives, in declaration order (``"first"`` picks the first).

    Examples
    --------
    >>> str(OneOf((Command("TURN-LEFT"), Command("TURN-RIGHT"))))
    'TURN-LEFT / TURN-RIGHT'
    """

    options: tuple[Command, ...]

    def __str__(self) -> str:
        return " / ".join(str(o) for o in self.options)


MAX_COMBINATIONS: Final = 1 << 16
"""The most input combinations a :class:`DecisionTable` may have (65,536, e.g. 16 binary columns).

A table's checks (total, conflicts, shadowed) and its lookup index visit every combination,
so a table above this size is refused at declaration with a message giving its size, rather
than filling the memory (32 binary columns are four thousand million combinations).
"""

Output: TypeAlias = Command | NoCommand | OneOf
CHOICE_POLICIES: Final = ("random", "first")
"""How :meth:`DecisionTable.decide` resolves a :class:`OneOf`.

``"random"``: uniformly with the generator passed in (seed it for reproducible runs);
``"first"``: always the first alternative as declared.
"""


@dataclass(frozen=True)
class Row:
    """One row: a value (or ``ANY``, or a set of values) per input column, and an output.

    :class:`DecisionTable` builds its rows from the declaration; a model file does not.

    Parameters
    ----------
    values : tuple
        Per input column: a value, :data:`ANY` (don't care) or a frozenset (any of them).
    output : Command or NoCommand or OneOf
        What the row answers.

    Examples
    --------
    >>> r = Row(("c", ANY), NO_COMMAND)
    >>> r.matches(("c", "f")), r.matches(("f", "f"))
    (True, False)
    """

    values: tuple[Any, ...]
    output: Output

    def matches(self, combo: Sequence[str]) -> bool:
        """Whether the row covers one full combination of input values.

        Parameters
        ----------
        combo : sequence of str
            One value per input column, in column order.

        Returns
        -------
        bool
            Whether every column's value is the row's, in its set, or a don't care.
        """
        return all(v is ANY or (c in v if isinstance(v, frozenset) else c == v)
                   for v, c in zip(self.values, combo, strict=True))


def _cell(value: Any) -> str:
    if isinstance(value, frozenset):
        return "{" + ",".join(sorted(value)) + "}"
    return str(value)


class DecisionTable:
    """A lookup table from finite input values to a command, checked at declaration.

    Rows are matched first to last; :meth:`validate` reports gaps, conflicting overlaps
    and shadowed rows. The lookup index is built on first use; after that a lookup is one
    dictionary access. A table may have at most :data:`MAX_COMBINATIONS` input
    combinations.

    Parameters
    ----------
    name : str
        Name of the table.
    inputs : mapping column -> sequence of values
        The input columns and their finite domains, in order.
    rows : iterable of (values, output)
        ``values`` is a tuple (one entry per column, ``ANY`` for don't-care, a set for
        any-of) or a mapping column -> value (missing columns are don't-care). ``output``
        is a :class:`Command`, ``NO_COMMAND``, a :class:`OneOf`, or a string naming a
        command of ``commands`` (``"STOP"``, ``"TURN-LEFT|TURN-RIGHT"`` for alternatives,
        ``"-"`` for no command).
    commands : CommandSet, optional
        The commands outputs may name; outputs naming anything else are refused.
    choice : {"random", "first"}
        Policy for alternatives, see :data:`CHOICE_POLICIES`.
    layout : str, optional
        A column whose values become output columns when rendered (the paper's Table 1
        puts FORWARD and BACKWARD side by side).
    description : str
        One line for documentation.
    first_match : bool
        Declare first-match semantics: rows are exceptions before defaults, so overlaps
        are intended and :meth:`validate` reports only gaps and rows that can never match
        (every combination they cover taken by earlier rows), not conflicts.

    Examples
    --------
    >>> t = DecisionTable("t", inputs={"d": ("c", "f")},
    ...                   rows=[(("c",), Command("STOP")), (("f",), NO_COMMAND)])
    >>> t.lookup(d="c")
    Command(name='STOP', arg=None, si=None)
    >>> t.validate()
    """

    def __init__(
        self,
        name: str,
        *,
        inputs: Mapping[str, Sequence[str]],
        rows: Iterable[tuple[Any, Any]],
        commands: CommandSet | None = None,
        choice: str = "random",
        layout: str | None = None,
        description: str = "",
        first_match: bool = False,
    ) -> None:
        self.name = name
        self.first_match = bool(first_match)
        """Whether overlapping rows are intended (the first that matches wins)."""
        """Name of the table."""
        self.description = description
        """One-line description."""
        self.commands = commands
        """The commands outputs may name, or ``None``."""
        problems: list[str] = []
        self.columns: tuple[str, ...] = tuple(inputs)
        """Input column names, in order."""
        self.domains: dict[str, tuple[str, ...]] = {}
        """Each column's finite domain."""
        for col, dom in inputs.items():
            dom_t = tuple(dom)
            if not dom_t or isinstance(dom, str):
                problems.append(f"column {col!r} needs a non-empty sequence of values, "
                                f"got {dom!r}")
            elif len(set(dom_t)) != len(dom_t):
                problems.append(f"column {col!r} repeats values: {dom_t!r}")
            self.domains[col] = dom_t
        size = math.prod(len(d) for d in self.domains.values())
        if size > MAX_COMBINATIONS:
            sizes = [len(d) for d in self.domains.values()]
            shape = (" x ".join(map(str, sizes)) if len(sizes) <= 8 else
                     f"domains of {min(sizes)} to {max(sizes)} values" if min(sizes) < max(sizes)
                     else f"each of {sizes[0]} values")
            problems.append(f"{len(self.columns)} columns give {size:,} input combinations "
                            f"({shape}), more than the {MAX_COMBINATIONS:,} a decision table "
                            f"may have; split it into smaller tables or merge values")
        if choice not in CHOICE_POLICIES:
            problems.append(one_of("choice", choice, CHOICE_POLICIES))
        self.choice = choice
        """Policy for alternatives."""
        if layout is not None and layout not in self.domains:
            problems.append(f"layout column {layout!r} is not an input column")
        self.layout = layout
        """Column rendered as side-by-side output columns, or ``None``."""
        self.rows: tuple[Row, ...] = tuple(self._rows(rows, problems))
        """The rows, in matching order."""
        if problems:
            raise DeclarationError(problems, subject=name)
        self._index: dict[tuple[str, ...], int] | None = None
        self._answer_of: dict[tuple[str, ...], tuple[int | None, Output | None]] | None = None

    @property
    def _compiled(self) -> dict[tuple[str, ...], int]:
        """Combination -> index of the row that answers it, built on first use."""
        if self._index is None:
            index: dict[tuple[str, ...], int] = {}
            for combo in self.combinations():
                for i, row in enumerate(self.rows):
                    if row.matches(combo):
                        index[combo] = i
                        break
            self._index = index
        return self._index

    @property
    def _answers(self) -> dict[tuple[str, ...], tuple[int | None, Output | None]]:
        """Every valid combination -> (its row's index, its output); built on first use.

        ``(None, None)`` where no row covers it. Made from :attr:`_compiled`, so that a
        lookup costs one dict access instead of a domain check per column.
        """
        if self._answer_of is None:
            index, rows = self._compiled, self.rows
            answers: dict[tuple[str, ...], tuple[int | None, Output | None]] = {}
            for combo in self.combinations():
                i = index.get(combo)
                answers[combo] = (None, None) if i is None else (i, rows[i].output)
            self._answer_of = answers
        return self._answer_of

    # -- declaration -------------------------------------------------------------------
    def _rows(self, rows: Iterable[tuple[Any, Any]], problems: list[str]) -> list[Row]:
        out = []
        for n, item in enumerate(rows, start=1):
            if not (isinstance(item, tuple) and len(item) == 2):
                problems.append(f"row {n}: must be (values, output), got {item!r}")
                continue
            raw, output = item
            if isinstance(raw, Mapping):
                unknown = sorted(set(raw) - set(self.columns))
                if unknown:
                    problems.append(f"row {n}: unknown columns {unknown!r}")
                raw = tuple(raw.get(c, ANY) for c in self.columns)
            if not isinstance(raw, tuple) or len(raw) != len(self.columns):
                problems.append(f"row {n}: needs {len(self.columns)} values "
                                f"{list(self.columns)!r}, got {raw!r}")
                continue
            values = []
            for col, v in zip(self.columns, raw, strict=True):
                if isinstance(v, (set, frozenset, list)):
                    v = frozenset(v)
                    bad = sorted(set(v) - set(self.domains[col]))
                else:
                    bad = [] if v is ANY or v in self.domains[col] else [v]
                if bad:
                    problems.append(f"row {n}: {col}={bad[0]!r} is outside the domain "
                                    f"{list(self.domains[col])!r}")
                values.append(v)
            out_value = self._output(output, n, problems)
            if out_value is not None:
                out.append(Row(tuple(values), out_value))
        return out

    def _output(self, output: Any, n: int, problems: list[str]) -> Output | None:
        if isinstance(output, str):
            text = output.strip()
            if text in ("-", "—", ""):
                return NO_COMMAND
            names = [p.strip() for p in text.split("|")]
            if self.commands is None:
                problems.append(f"row {n}: output {output!r} names a command but the table "
                                f"has no commands= to resolve it")
                return None
            made = []
            for part in names:
                cname, _, arg = part.partition(" ")
                if cname not in self.commands:
                    problems.append(one_of(f"row {n}: output command", cname,
                                           sorted(self.commands)))
                    return None
                try:
                    made.append(self.commands[cname](float(arg) if arg else None))
                except (TypeError, ValueError) as exc:
                    problems.append(f"row {n}: {exc}")
                    return None
            return made[0] if len(made) == 1 else OneOf(tuple(made))
        if isinstance(output, (NoCommand, Command, OneOf)):
            named = output.options if isinstance(output, OneOf) else (
                (output,) if isinstance(output, Command) else ())
            if self.commands is not None:
                for c in named:
                    if c.name not in self.commands:
                        problems.append(one_of(f"row {n}: output command", c.name,
                                               sorted(self.commands)))
                        return None
            return output
        problems.append(f"row {n}: output must be a Command, NO_COMMAND, OneOf or a command "
                        f"name, got {output!r}")
        return None

    @classmethod
    def wide(cls, name: str, *, inputs: Mapping[str, Sequence[str]], split: str,
             values: Sequence[str], rows: Iterable[Sequence[Any]], **kwargs: Any
             ) -> DecisionTable:
        """Declare a table the way papers print them: one output column per value of ``split``.

        Each row gives the input values (for the columns of ``inputs``) followed by one
        output per entry of ``values``; the table gets ``split`` as its first input column.

        Parameters
        ----------
        name : str
            Name of the table.
        inputs : mapping column -> sequence of values
            The input columns other than ``split``, with their domains.
        split : str
            The column whose values head the output columns (the state, in Table 1).
        values : sequence of str
            The domain of ``split``, in the order of the output columns.
        rows : iterable of sequence
            Each row: one value per column of ``inputs``, then one output per entry of
            ``values`` (as :class:`DecisionTable` takes outputs).
        **kwargs
            The other options of :class:`DecisionTable` (``commands``, ``choice``, ...);
            ``layout`` is ``split``.

        Returns
        -------
        DecisionTable
            The long table, one row per row and entry of ``values``.

        Raises
        ------
        DeclarationError
            If a row has the wrong number of cells, or the table is refused.

        Examples
        --------
        >>> t = DecisionTable.wide("t", inputs={"d": ("c", "f")}, split="state",
        ...                        values=("FWD", "BWD"),
        ...                        rows=[("c", Command("STOP"), NO_COMMAND),
        ...                              ("f", NO_COMMAND, Command("STOP"))])
        >>> t.columns, t.lookup(state="BWD", d="f")
        (('state', 'd'), Command(name='STOP', arg=None, si=None))
        """
        long_rows: list[tuple[Any, Any]] = []
        k = len(inputs)
        for r in rows:
            r = tuple(r)
            if len(r) != k + len(values):
                raise DeclarationError([f"wide row {r!r} needs {k} inputs and {len(values)} "
                                        f"outputs"], subject=name)
            for v, out in zip(values, r[k:], strict=True):
                long_rows.append(((v, *r[:k]), out))
        return cls(name, inputs={split: tuple(values), **inputs}, rows=long_rows,
                   layout=split, **kwargs)

    # -- lookup ------------------------------------------------------------------------
    def combinations(self) -> Iterable[tuple[str, ...]]:
        """Every combination of input values, in domain order."""
        return itertools.product(*(self.domains[c] for c in self.columns))

    def _key(self, values: Mapping[str, str]) -> tuple[str, ...]:
        try:  # the common case: a valid combination, known to :attr:`_answers`
            key = tuple([values[c] for c in self.columns])
            if key in self._answers:
                return key
        except (KeyError, TypeError):
            pass
        return self._checked_key(values)

    def _checked_key(self, values: Mapping[str, str]) -> tuple[str, ...]:
        """:meth:`_key` checking every column, with the message that names what is wrong."""
        missing = [c for c in self.columns if c not in values]
        if missing:
            raise ValueError(f"{self.name}: missing input values for {missing!r}")
        key = tuple(values[c] for c in self.columns)
        for c, v in zip(self.columns, key, strict=True):
            if v not in self.domains[c]:
                raise ValueError(f"{self.name}: {c}={v!r} is outside the domain "
                                 f"{list(self.domains[c])!r}")
        return key

    def row_for(self, values: Mapping[str, str] | None = None, **kw: str) -> int | None:
        """Index of the row that answers this combination (first match), or ``None``.

        Parameters
        ----------
        values : mapping column -> value, optional
            Input values; merged with ``kw``.
        **kw : str
            Input values by column name.

        Returns
        -------
        int or None
            The 0-based index into :attr:`rows`, ``None`` where no row covers it.

        Raises
        ------
        ValueError
            If a value is missing or outside its domain.
        """
        return self._answers[self._key({**(values or {}), **kw})][0]

    def lookup(self, values: Mapping[str, str] | None = None, **kw: str) -> Output:
        """The output for one full combination of input values.

        Parameters
        ----------
        values : mapping column -> value, optional
            Input values; merged with ``kw``.
        **kw : str
            Input values by column name.

        Returns
        -------
        Command or NoCommand or OneOf
            The first matching row's output, alternatives unresolved.

        Raises
        ------
        ValueError
            If a value is missing or outside its domain.
        LookupError
            If no row covers the combination (the table is not total).
        """
        return self.answer({**(values or {}), **kw})[1]

    def answer(self, values: Mapping[str, str]) -> tuple[int, Output]:
        """The row that answers this combination and its output, in one lookup.

        ``(row_for(values), lookup(values))``, alternatives unresolved (see :meth:`resolve`).

        Parameters
        ----------
        values : mapping column -> value
            One value for every input column.

        Returns
        -------
        tuple of (int, Command or NoCommand or OneOf)
            The 0-based index into :attr:`rows` and that row's output.

        Raises
        ------
        ValueError
            If a value is missing or outside its domain.
        LookupError
            If no row covers the combination (the table is not total).

        Examples
        --------
        >>> t = DecisionTable("t", inputs={"d": ("c", "f")},
        ...                   rows=[(("c",), Command("L")), (("f",), NO_COMMAND)])
        >>> t.answer({"d": "c"})
        (0, Command(name='L', arg=None, si=None))
        """
        key = self._key(values)
        row, out = self._answers[key]
        if row is None or out is None:
            raise LookupError(f"{self.name}: no row covers "
                              f"{dict(zip(self.columns, key, strict=True))!r}")
        return row, out

    def resolve(self, out: Output, *, rng: random.Random | None = None) -> Command | None:
        """The command an output issues (``None`` for none), alternatives resolved by policy.

        What :meth:`decide` does with the output :meth:`lookup` found.

        Parameters
        ----------
        out : Command or NoCommand or OneOf
            An output of this table (from :meth:`lookup` or :meth:`answer`).
        rng : random.Random, optional
            The generator that resolves a :class:`OneOf` under ``choice="random"``.

        Returns
        -------
        Command or None
            The command, ``None`` for no command.

        Raises
        ------
        ValueError
            If an alternative must be chosen at random without ``rng``.
        """
        if isinstance(out, NoCommand):
            return None
        if isinstance(out, OneOf):
            if self.choice == "first":
                return out.options[0]
            if rng is None:
                raise ValueError(f"{self.name}: choice='random' needs a seeded rng")
            return out.options[rng.randrange(len(out.options))]
        return out

    def decide(self, values: Mapping[str, str] | None = None, *,
               rng: random.Random | None = None, **kw: str) -> Command | None:
        """The command to issue (``None`` for no command), alternatives resolved by policy.

        With ``choice="random"`` an ``rng`` (a seeded :class:`random.Random`) is required so
        that runs are reproducible.

        Parameters
        ----------
        values : mapping column -> value, optional
            Input values; merged with ``kw``.
        rng : random.Random, optional
            The generator that resolves a :class:`OneOf` under ``choice="random"``.
        **kw : str
            Input values by column name.

        Returns
        -------
        Command or None
            The command, ``None`` for no command.

        Raises
        ------
        ValueError
            If a value is missing or outside its domain, or an alternative must be chosen
            at random without ``rng``.
        LookupError
            If no row covers the combination.

        Examples
        --------
        >>> import random
        >>> t = DecisionTable("t", inputs={"d": ("c", "f")},
        ...                   rows=[(("c",), OneOf((Command("L"), Command("R")))),
        ...                         (("f",), NO_COMMAND)])
        >>> t.decide(d="f") is None, t.decide(d="c", rng=random.Random(1)).name
        (True, 'L')
        """
        return self.resolve(self.lookup(values, **kw), rng=rng)

    # -- checks ------------------------------------------------------------------------
    def missing(self) -> list[dict[str, str]]:
        """Combinations no row covers."""
        return [dict(zip(self.columns, c, strict=True)) for c in self.combinations()
                if c not in self._compiled]

    def conflicts(self) -> list[tuple[int, int]]:
        """Pairs of rows (1-based) that share a combination but give different outputs."""
        pairs: set[tuple[int, int]] = set()
        for combo in self.combinations():
            hits = [i for i, r in enumerate(self.rows) if r.matches(combo)]
            for a, b in itertools.combinations(hits, 2):
                if self.rows[a].output != self.rows[b].output:
                    pairs.add((a + 1, b + 1))
        return sorted(pairs)

    def shadowed(self) -> list[int]:
        """Rows (1-based) never used: every combination they cover is taken by earlier rows."""
        used = set(self._compiled.values())
        return [i + 1 for i in range(len(self.rows)) if i not in used]

    def problems(self) -> dict[str, str]:
        """Check name -> problem, for each check that fails."""
        out = {}
        miss = self.missing()
        if miss:
            shown = ", ".join("(" + ", ".join(f"{k}={v}" for k, v in m.items()) + ")"
                              for m in miss[:8])
            more = f" and {len(miss) - 8} more" if len(miss) > 8 else ""
            out["total"] = f"Combinations no row covers ({len(miss)}): {shown}{more}"
        conf = [] if self.first_match else self.conflicts()
        if conf:
            out["conflicts"] = f"Overlapping rows with different outputs: {conf!r}"
        shad = self.shadowed()
        if shad:
            out["shadowed"] = (f"Rows that can never match (first match): {shad!r}"
                               if self.first_match else f"Rows shadowed by earlier rows: {shad!r}")
        return out

    def validate(self) -> None:
        """Raise :class:`InvalidModel` listing every gap, conflict and shadowed row."""
        found = self.problems()
        if found:
            raise InvalidModel([f"[{k}] {v}" for k, v in found.items()], subject=self.name)

    # -- views -------------------------------------------------------------------------
    def to_graph(self) -> nx.DiGraph:
        """The table as a decision tree: one level per column, leaves are outputs."""
        g = nx.DiGraph(name=self.name)
        g.add_node((), label=self.columns[0] if self.columns else "")
        for combo in self.combinations():
            for depth in range(1, len(combo) + 1):
                node, parent = combo[:depth], combo[:depth - 1]
                label = self.columns[depth] if depth < len(combo) else ""
                g.add_node(node, label=label)
                g.add_edge(parent, node, value=combo[depth - 1])
            idx = self._compiled.get(combo)
            g.nodes[combo]["output"] = None if idx is None else str(self.rows[idx].output)
        return g

    # Jupyter representations, drawn by the diagram layer through core.views
    def _repr_markdown_(self) -> str | None:
        return view("table-markdown", self)

    def _repr_html_(self) -> str | None:
        return view("table-html", self)

    def __repr__(self) -> str:
        cols = ", ".join(f"{c} in {{{','.join(d)}}}" for c, d in self.domains.items())
        return f"DecisionTable({self.name!r}, {cols}, {len(self.rows)} rows)"


def cell_text(value: Any) -> str:
    """How one input cell prints in rendered tables."""
    return _cell(value)
