"""The trace: one JSON record per happening, written as it happens (JSON Lines)."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

__all__ = ["Trace", "read_trace"]


def _round(value: float) -> float | None:
    r = round(value, 9)
    if r == 0:
        return 0.0
    return r if -math.inf < r < math.inf else None  # NaN and infinities become null


_ROUNDED: dict[float, float | None] = {}
"""``_round`` of recent floats: the same few values (speeds, arguments, instants shared by
several records) recur, and a look-up is cheaper than ``round``. Equal floats round alike
(0.0 and -0.0 both to 0.0), so the cache returns exactly what ``_round`` would."""
_ROUNDED_MAX = 1 << 15
_MISS: Any = object()


def _rounded(value: float) -> float | None:
    """``_round(value)`` for a float that is exactly a ``float`` (not a subclass)."""
    r = _ROUNDED.get(value, _MISS)
    if r is _MISS:
        if len(_ROUNDED) >= _ROUNDED_MAX:
            _ROUNDED.clear()
        r = _ROUNDED[value] = _round(value)
    return r


def _make_encoder() -> Callable[[Any], str]:
    """``json.dumps(rec, separators=(",", ":"))``, without building an encoder per call.

    The C encoder is made once; if a record cannot be encoded (or the C encoder is not
    there), ``json.dumps`` itself runs, so errors are the ones it raises.
    """
    c_make = getattr(json.encoder, "c_make_encoder", None)
    if c_make is None:  # pragma: no cover - CPython has it
        return lambda rec: json.dumps(rec, separators=(",", ":"))
    base = json.JSONEncoder(separators=(",", ":"))
    try:  # the arguments json.JSONEncoder.iterencode passes (CPython's private API)
        encode = c_make(None, base.default, json.encoder.encode_basestring_ascii, None,
                        base.key_separator, base.item_separator, False, False, True)
    except TypeError:  # pragma: no cover - another signature: the public path
        return base.encode

    def dumps(rec: Any) -> str:
        try:
            return "".join(encode(rec, 0))
        except Exception:
            return json.dumps(rec, separators=(",", ":"))

    return dumps


_dumps = _make_encoder()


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
    flushed on :meth:`close`, so a run that fails keeps every record written before.
    """

    def __init__(self, path: str | Path | None = None, *, keep: bool = True) -> None:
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

    def emit(self, t: float, kind: str, **fields: Any) -> dict[str, Any]:
        """Record one happening and return the record."""
        t = float(t)
        rec: dict[str, Any] = {"t": _rounded(t), "kind": kind}
        for key, value in fields.items():  # flat fast path; nested values go through _clean
            tp = type(value)
            if tp is float:
                rec[key] = _rounded(value)
            elif tp is str or value is None or tp is int:
                rec[key] = value
            elif isinstance(value, float):
                rec[key] = _round(value)
            elif isinstance(value, (str, int)):
                rec[key] = value
            else:
                rec[key] = _clean(value)
        counts = self.counts
        counts[kind] = counts.get(kind, 0) + 1
        if self.keep:
            self.records.append(rec)
        if self._fh is not None:
            self._fh.write(_dumps(rec) + "\n")
        return rec

    @property
    def recording(self) -> bool:
        """Whether records are kept or written.

        If not, :meth:`count` may stand for :meth:`emit`: hot paths skip building records
        nobody will see.
        """
        return self.keep or self._fh is not None or \
            getattr(self.emit, "__func__", None) is not Trace.emit

    def count(self, kind: str) -> None:
        """Count a record of ``kind`` without making it (see :attr:`recording`)."""
        counts = self.counts
        counts[kind] = counts.get(kind, 0) + 1

    def write_raw(self, t: float, kind: str, key: str, values: list[float]) -> None:
        """Record ``{t, kind, key: values}`` for values already rounded (the scan fast path)."""
        rec = {"t": _clean(float(t)), "kind": kind, key: values}
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if self.keep:
            self.records.append(rec)
        if self._fh is not None:
            self._fh.write(_dumps(rec) + "\n")

    def of(self, kind: str) -> list[dict[str, Any]]:
        """The kept records of one kind."""
        return [r for r in self.records if r["kind"] == kind]

    def close(self) -> None:
        """Flush and close the file, if any."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def read_trace(path: str | Path) -> Iterator[dict[str, Any]]:
    """Read a ``trace.jsonl`` file record by record."""
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if line.strip():
                yield json.loads(line)
