"""The trace: one JSON record per happening, written as it happens (JSON Lines)."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

__all__ = ["Trace", "read_trace"]


def _round(value: float) -> float | None:
    r = round(value, 9)
    if r == 0:
        return 0.0
    return r if -math.inf < r < math.inf else None  # NaN and infinities become null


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
        rec: dict[str, Any] = {"t": _round(float(t)), "kind": kind}
        for key, value in fields.items():  # flat fast path; nested values go through _clean
            if isinstance(value, float):
                rec[key] = _round(value)
            elif value is None or isinstance(value, (str, int)):
                rec[key] = value
            else:
                rec[key] = _clean(value)
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if self.keep:
            self.records.append(rec)
        if self._fh is not None:
            self._fh.write(json.dumps(rec, separators=(",", ":")) + "\n")
        return rec

    def write_raw(self, t: float, kind: str, key: str, values: list[float]) -> None:
        """Record ``{t, kind, key: values}`` for values already rounded (the scan fast path)."""
        rec = {"t": _clean(float(t)), "kind": kind, key: values}
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if self.keep:
            self.records.append(rec)
        if self._fh is not None:
            self._fh.write(json.dumps(rec, separators=(",", ":")) + "\n")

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
