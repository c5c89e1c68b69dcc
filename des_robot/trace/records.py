"""The trace: one JSON record per happening, written as it happens (JSON Lines)."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import orjson

from des_robot.errors import named, writing

__all__ = ["RobotTrace", "Trace", "as_recorded", "initial_state", "read_trace"]


def _round(value: float) -> float | None:
    r = round(value, 9)
    if r == 0:
        return 0.0
    return r if -math.inf < r < math.inf else None  # NaN and infinities become null


def as_recorded(value: float) -> float | None:
    """A float as a record holds it: rounded to 9 decimals, -0.0 as 0.0, NaN and inf null.

    For a decision taken on a value that is also recorded (a bumper found from a touch's
    bearing), so that a reader of the trace, taking the recorded value, decides alike.

    Examples
    --------
    >>> as_recorded(-4e-10), as_recorded(0.1234567891234), as_recorded(float("nan"))
    (0.0, 0.123456789, None)
    """
    return _round(value)


_MISS: Any = object()
_MEMO_MAX = 1 << 15
"""How many rounded floats a :class:`Trace` remembers before it starts afresh."""

_SEPARATORS = (",", ":")
_LEAVES = frozenset({str, int, float, bool, type(None)})
"""The types a record may hold, exactly (no subclasses), besides lists, tuples and dicts."""
_MAX_DEPTH = 64


def _plain(value: Any, depth: int = 0) -> bool:
    """Whether ``value`` is made only of exact JSON types.

    That is: dicts with ``str`` keys, lists, tuples and :data:`_LEAVES`, all of exactly
    those types, nested at most :data:`_MAX_DEPTH` deep. For such a value :func:`_line`
    can use orjson; anything else (an enum, a UUID, a subclass, a cycle...) is left to
    ``json.dumps``, which orjson would encode otherwise.
    """
    tp = type(value)
    if tp in _LEAVES:
        return True
    if depth >= _MAX_DEPTH:
        return False
    if tp is list or tp is tuple:
        return _LEAVES.issuperset(map(type, value)) or \
            all(_plain(v, depth + 1) for v in value)
    if tp is dict:
        return all(type(k) is str for k in value) and \
            (_LEAVES.issuperset(map(type, value.values())) or
             all(_plain(v, depth + 1) for v in value.values()))
    return False


def _line(rec: Any) -> str:
    r"""``json.dumps(rec, separators=(",", ":")) + "\n"`` for a record that is :func:`_plain`.

    orjson writes what ``json.dumps`` writes for such a record (keys in order, the same
    escapes for control characters, ``"`` and ``\``, and floats as ``repr`` writes them in
    fixed notation) except for non-ASCII text and DEL, which ``json.dumps`` escapes, and
    floats that ``repr`` writes with an exponent (below 1e-4 or from 1e16 in magnitude),
    which orjson writes with an exponent ``e-``/``e+`` or in fixed notation starting
    ``0.0000``. Output with any of those (even inside a string) is made by ``json.dumps``
    instead, as is any record orjson refuses (an integer beyond 64 bits, a lone surrogate).
    """
    try:
        out = orjson.dumps(rec, option=orjson.OPT_APPEND_NEWLINE)
    except orjson.JSONEncodeError:
        return json.dumps(rec, separators=_SEPARATORS) + "\n"
    if b"e-" in out or b"e+" in out or b"0.0000" in out or b"\x7f" in out or \
            not out.isascii():
        return json.dumps(rec, separators=_SEPARATORS) + "\n"
    return out.decode("ascii")


def _dumps(rec: Any) -> str:
    """``json.dumps(rec, separators=(",", ":"))``, exactly, for any ``rec`` (errors too)."""
    if _plain(rec):
        return _line(rec)[:-1]
    return json.dumps(rec, separators=_SEPARATORS)


def _clean(value: Any) -> Any:
    """Round floats to nanoseconds/nanometres so text is short and identical across runs."""
    if isinstance(value, float):
        if not math.isfinite(value):
            return None
        r = round(value, 9)
        return 0.0 if r == 0 else r
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


class Trace:
    """Collects trace records in memory and, if given a path, streams them to a file.

    Each record is a dict with ``t`` (simulated seconds) and ``kind`` first. The file is
    flushed whenever a record reaches ``flush_every`` simulated seconds past the last flush,
    at every ``end`` record and on :meth:`close`: a run that fails keeps every record
    written before, and a run killed from outside (SIGKILL) loses at most the records of
    its last ``flush_every`` simulated seconds.

    Parameters
    ----------
    path : str or Path, optional
        The JSON Lines file to stream to (none: in memory only).
    keep : bool
        Whether to keep the records in :attr:`records` too.
    flush_every : float
        Simulated seconds between flushes of the file (``math.inf``: only at ``end`` and
        :meth:`close`).

    Raises
    ------
    ValueError
        If ``flush_every`` is not > 0.

    Examples
    --------
    >>> trace = Trace()
    >>> trace.emit(0.1234567891, "command", name="GO")
    {'t': 0.123456789, 'kind': 'command', 'name': 'GO'}
    >>> _ = trace.emit(0.5, "command", name="STOP")
    >>> [r["name"] for r in trace.of("command")], trace.counts
    (['GO', 'STOP'], {'command': 2})
    """

    def __init__(self, path: str | Path | None = None, *, keep: bool = True,
                 flush_every: float = 1.0) -> None:
        if not flush_every > 0:
            raise ValueError(f"flush_every must be > 0 simulated seconds, got {flush_every!r}")
        self.flush_every = float(flush_every)
        """Simulated seconds between flushes of the file."""
        self._flush_at = self.flush_every
        """The simulated time from which the next record flushes the file."""
        self.records: list[dict[str, Any]] = []
        """The records, in order (if ``keep``)."""
        self.keep = keep
        self.path = None if path is None else Path(path)
        self._fh: IO[str] | None = None
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._fh = open(self.path, "w", encoding="utf-8")  # noqa: SIM115 - closed in close()
        self.counts: dict[str, int] = {}
        """Number of records per kind."""
        self._memo: dict[float, float | None] = {}
        """``_round`` of recent floats: the same few values (speeds, arguments, instants
        shared by several records) recur, and a look-up is cheaper than ``round``. Equal
        floats round alike (0.0 and -0.0 both to 0.0), so it holds what ``_round`` gives."""

    def _rounded(self, value: float) -> float | None:
        """``_round(value)`` for a float that is exactly a ``float`` (not a subclass)."""
        memo = self._memo
        r = memo.get(value, _MISS)
        if r is _MISS:
            if len(memo) >= _MEMO_MAX:
                memo.clear()
            r = memo[value] = _round(value)
        return r

    def emit(self, t: float, kind: str, **fields: Any) -> dict[str, Any]:
        """Record one happening and return the record.

        Parameters
        ----------
        t : float
            Simulated time (s).
        kind : str
            The record's kind (:mod:`des_robot.trace.kinds`).
        **fields
            The record's other fields; floats are rounded, other values made JSON-ready.

        Returns
        -------
        dict
            The record: ``t``, ``kind``, then ``fields`` in order.
        """
        t = float(t)
        memo = self._memo
        r = memo.get(t, _MISS)
        rec: dict[str, Any] = {"t": self._rounded(t) if r is _MISS else r, "kind": kind}
        plain = True  # every value is exactly a str, int, float, bool or None (see _plain)
        for key, value in fields.items():  # flat fast path; nested values go through _clean
            tp = type(value)
            if tp is float:
                r = memo.get(value, _MISS)
                rec[key] = self._rounded(value) if r is _MISS else r
            elif tp is str or value is None or tp is int or tp is bool:
                rec[key] = value
            elif isinstance(value, float):
                rec[key] = _round(value)
            elif isinstance(value, (str, int)):
                rec[key] = value
                plain = False
            else:
                rec[key] = _clean(value)
                plain = False
        counts = self.counts
        counts[kind] = counts.get(kind, 0) + 1
        if self.keep:
            self.records.append(rec)
        fh = self._fh
        if fh is not None:
            try:
                fh.write(_line(rec) if plain and type(kind) is str else _dumps(rec) + "\n")
            except OSError as exc:  # a full disk: name the file
                raise named(exc, self.path) from None
            if t >= self._flush_at or kind == "end":
                self.flush(t)
        return rec

    def flush(self, t: float | None = None) -> None:
        """Write what is buffered to the file now (``t``: the simulated time it is done at).

        Parameters
        ----------
        t : float, optional
            The simulated time of the flush; the next automatic flush is ``flush_every``
            after it. ``None`` leaves the schedule as it is.
        """
        if self._fh is not None:
            with writing(self.path or "trace"):
                self._fh.flush()
            if t is not None:
                self._flush_at = t + self.flush_every

    @property
    def recording(self) -> bool:
        """Whether records are kept or written.

        If not, :meth:`count` may stand for :meth:`emit`: hot paths skip building records
        nobody will see.
        """
        return self.keep or self._fh is not None or \
            getattr(self.emit, "__func__", None) is not Trace.emit

    def count(self, kind: str) -> None:
        """Count a record of ``kind`` without making it (see :attr:`recording`).

        Parameters
        ----------
        kind : str
            The record's kind.
        """
        counts = self.counts
        counts[kind] = counts.get(kind, 0) + 1

    def write_raw(self, t: float, kind: str, key: str, values: list[float]) -> None:
        """Record ``{t, kind, key: values}`` for values already rounded (the scan fast path).

        Parameters
        ----------
        t : float
            Simulated time (s).
        kind : str
            The record's kind.
        key : str
            The one field's name.
        values : list of float
            Its value, written as it is.
        """
        rec = {"t": _clean(float(t)), "kind": kind, key: values}
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if self.keep:
            self.records.append(rec)
        if self._fh is not None:
            self._fh.write(_dumps(rec) + "\n")
            if t >= self._flush_at:
                self.flush(float(t))

    def of(self, kind: str) -> list[dict[str, Any]]:
        """The kept records of one kind.

        Parameters
        ----------
        kind : str
            The record's kind.

        Returns
        -------
        list of dict
            The records of that kind, in order (empty unless the trace keeps records).
        """
        return [r for r in self.records if r["kind"] == kind]

    def close(self) -> None:
        """Flush and close the file, if any."""
        if self._fh is not None:
            fh, self._fh = self._fh, None
            with writing(self.path or "trace"):
                fh.close()


class RobotTrace(Trace):
    """One robot's records in a fleet: each carries ``robot`` (after ``t`` and ``kind``).

    The records are kept here (for the robot's own summary and server log) and written to
    the fleet's shared file, in the order they happen; the fleet flushes that file.

    Parameters
    ----------
    robot : str
        The robot's name.
    shared : Trace
        The fleet's trace, whose file the records are written to.
    keep : bool
        Whether to keep this robot's records in :attr:`records`.
    """

    def __init__(self, robot: str, shared: Trace, *, keep: bool = True) -> None:
        super().__init__(keep=keep, flush_every=math.inf)
        self.robot = robot
        """The robot's name."""
        self.shared = shared
        """The fleet's trace."""
        self._fh = shared._fh

    def emit(self, t: float, kind: str, **fields: Any) -> dict[str, Any]:
        """Record one happening of this robot (with its name) and return the record."""
        self.shared.counts[kind] = self.shared.counts.get(kind, 0) + 1
        return super().emit(t, kind, robot=self.robot, **fields)

    def write_raw(self, t: float, kind: str, key: str, values: list[float]) -> None:
        """Record ``{t, kind, robot, key: values}``."""
        self.emit(t, kind, **{key: values})

    def close(self) -> None:
        """Stop writing (the fleet closes the shared file)."""
        self._fh = None


def read_trace(path: str | Path) -> Iterator[dict[str, Any]]:
    """Read a ``trace.jsonl`` file record by record.

    Parameters
    ----------
    path : str or pathlib.Path
        The JSON Lines file a :class:`Trace` wrote.

    Yields
    ------
    dict
        Each record, in file order (blank lines skipped).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "trace.jsonl"
    >>> trace = Trace(path)
    >>> _ = trace.emit(1.0, "end", state="IDLE")
    >>> trace.close()
    >>> list(read_trace(path))
    [{'t': 1.0, 'kind': 'end', 'state': 'IDLE'}]
    """
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if line.strip():
                yield json.loads(line)


def initial_state(records: Iterable[Mapping[str, Any]]) -> str | None:
    """The automaton's state when the run began, read from its records.

    The ``from`` of the first ``state`` record; in a run whose state never changed, the
    state of its ``end`` record; ``None`` if the records hold neither. Trace readers ask this
    instead of assuming the LABMATE's IDLE.

    Examples
    --------
    >>> initial_state([{"t": 0.0, "kind": "start"},
    ...                {"t": 1.0, "kind": "state", "from": "REST", "to": "MOVING"}])
    'REST'
    >>> initial_state([{"t": 5.0, "kind": "end", "state": "REST"}])
    'REST'
    """
    end = None
    for r in records:
        if r["kind"] == "state":
            return str(r["from"])
        if r["kind"] == "end":
            end = str(r["state"])
    return end
