"""``des-robot monitor``: run a specification over a trace and report the first violation."""

from __future__ import annotations

import argparse
import json
import math
import queue
import sys
import threading
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from des_robot.analysis.supervisory import from_gen
from des_robot.analysis.supervisory.supervisor import (
    Supervisor,
    Violation,
    monitor,
    trace_events,
)
from des_robot.cli.common import EXIT_FAILED, EXIT_OK, error
from des_robot.core.automaton import Automaton
from des_robot.core.loader import load_file, regular_file
from des_robot.core.model import Model
from des_robot.errors import DesRobotError, ModelLoadError

__all__ = ["register", "resolve_spec"]


def resolve_spec(text: str) -> Automaton:
    """The specification ``MODEL.py:NAME`` names, or the one a ``.gen`` file holds.

    ``NAME`` is a supervisor of the file's model (its specification is used), a
    :class:`~des_robot.analysis.supervisory.supervisor.Supervisor` at the file's module level
    (by its variable or its own name: ``sim/hold_stop.py:hold-stop``), or an automaton there.
    """
    if text.endswith(".gen"):
        return from_gen(text)
    path, sep, name = text.rpartition(":")
    if not sep or not path or not name:
        raise ModelLoadError(f"--spec {text!r} must be MODEL.py:NAME or a .gen file")
    namespace = vars(load_file(path))
    for value in namespace.values():
        if isinstance(value, Model) and name in value.supervisors:
            spec: Automaton = value.supervisors[name].spec
            return spec
    found = namespace.get(name)
    if isinstance(found, Automaton):
        return found
    for key, value in namespace.items():  # a supervisor made in the file (sim/hold_stop.py)
        if isinstance(value, Supervisor) and name in (key, value.name):
            return value.spec
    sups = sorted({s for v in namespace.values() if isinstance(v, Model)
                   for s in v.supervisors})
    autos = sorted(k for k, v in namespace.items() if isinstance(v, Automaton))
    raise ModelLoadError(f"{path}: no supervisor or automaton named {name!r}; supervisors: "
                         f"{sups!r}, automata: {autos!r}")


GROUP = 64
"""Robots of a fleet's trace monitored in one reading of it (a thread each); a trace of more
robots is read once more for each further group of them."""

_CHUNK = 512
"""Records handed to a robot's thread at a time."""

_QUEUED = 8
"""Chunks that may wait for a robot's thread: what bounds the memory a reading takes."""


def _records(path: Path, info: dict[str, int | None]) -> Iterator[dict[str, Any]]:
    """The trace's records one by one, checked.

    At the end ``info`` holds ``"records"`` (how many) and ``"cut"`` (the number of a
    cut-short last line, or ``None``). Refused, naming the file: not JSON lines (a bad line
    other than a last line with no newline, which a run killed while writing leaves), a
    record that is not an object with a ``kind`` and a numeric ``t``, time going backwards,
    no records at all.
    """
    count, cut, last = 0, None, -math.inf
    try:
        with open(path, encoding="utf-8") as fh:
            for n, line in enumerate(fh, 1):
                if not line.strip():
                    continue
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError as exc:
                    if not line.endswith("\n") and not fh.read(1):
                        cut = n  # the last line, cut short
                        break
                    raise ModelLoadError(f"{path}: not a trace (JSON lines): line {n}: "
                                         f"{exc}") from None
                if not isinstance(rec, dict) or not isinstance(rec.get("kind"), str):
                    raise ModelLoadError(f"{path}: line {n}: not a trace record (an object "
                                         f"with a 'kind' and a 't'): {line.strip()[:80]}")
                t = rec.get("t")
                if isinstance(t, bool) or not isinstance(t, (int, float)):
                    raise ModelLoadError(f"{path}: line {n}: record has no time 't' (a "
                                         f"number): {line.strip()[:80]}")
                if t < last:
                    raise ModelLoadError(f"{path}: line {n}: time goes backwards (t={t} "
                                         f"after t={last}): not one run's trace")
                last = t
                count += 1
                yield rec
    except UnicodeDecodeError as exc:
        raise ModelLoadError(f"{path}: not a trace (JSON lines): {exc}") from None
    if not count:
        raise ModelLoadError(f"{path}: the trace holds no records")
    info["records"], info["cut"] = count, cut


@dataclass
class _Verdict:
    """What running the specification over one robot's events found."""

    events: int = 0
    """Events of the specification the records showed (up to the violation, if any)."""
    violation: Violation | None = None
    record: Mapping[str, Any] | None = None
    """The record of the violating event."""


class _Robot(threading.Thread):
    """One robot's monitor, fed its records in chunks by the thread that reads the trace.

    ``monitor`` and ``trace_events`` pull their input; a thread each lets one reading of
    the trace feed every robot's, with only a few chunks per robot in memory.
    """

    def __init__(self, spec: Automaton, robot: str | None) -> None:
        super().__init__(name=f"monitor {robot}", daemon=True)
        self.spec, self.robot = spec, robot
        self.verdict = _Verdict()
        self.failure: BaseException | None = None
        self._inbox: queue.Queue[list[dict[str, Any]] | None] = queue.Queue(_QUEUED)
        self._chunk: list[dict[str, Any]] = []
        self._ended = False

    def feed(self, record: dict[str, Any]) -> None:
        """Hand over one record (in chunks of :data:`_CHUNK`)."""
        self._chunk.append(record)
        if len(self._chunk) >= _CHUNK:
            self._inbox.put(self._chunk)
            self._chunk = []

    def finish(self) -> None:
        """Hand over the last records and the end; wait for the verdict."""
        if self._chunk:
            self._inbox.put(self._chunk)
            self._chunk = []
        self._inbox.put(None)
        self.join()

    def _source(self) -> Iterator[dict[str, Any]]:
        for chunk in iter(self._inbox.get, None):
            yield from chunk
        self._ended = True

    def run(self) -> None:
        verdict = self.verdict

        def events() -> Iterator[str]:
            for _, record, event in trace_events(self._source(), self.spec.events,
                                                 robot=self.robot):
                verdict.events += 1
                verdict.record = record  # monitor stops at the violating event: the last
                yield event

        try:
            verdict.violation = monitor(self.spec, events())
        except BaseException as exc:  # given to the reading thread, which raises it
            self.failure = exc
        finally:
            while not self._ended:  # a verdict found early: take the rest, so that the
                self._ended = self._inbox.get() is None  # reader is never kept waiting


def _verdicts(spec: Automaton, path: Path, only: str | None
              ) -> tuple[dict[str | None, _Verdict], list[str], dict[str, int | None]]:
    """Every robot's verdict, the robots the trace names, and what :func:`_records` counted.

    The verdict of ``None`` is that of the records that name no robot; the robots are in
    the order of their first record. The trace is read once for each :data:`GROUP` robots,
    in bounded memory.
    """
    info: dict[str, int | None] = {}
    robots: dict[str, None] = {}
    done: dict[str | None, _Verdict] = {}
    while True:
        workers: dict[str | None, _Robot] = {}
        more = False
        try:
            for rec in _records(path, info):
                owner = rec.get("robot")
                key = owner if isinstance(owner, str) else None
                if key is not None:
                    robots.setdefault(key)
                if (only is not None and key != only) or key in done:
                    continue
                worker = workers.get(key)
                if worker is None:
                    if len(workers) >= GROUP:
                        more = True
                        continue
                    worker = workers[key] = _Robot(spec, key)
                    worker.start()
                worker.feed(rec)
        finally:
            for worker in workers.values():
                worker.finish()
        for key, worker in workers.items():
            done[key] = worker.verdict
            if worker.failure is not None and (key is not None or not robots):
                raise worker.failure
        if not more:
            return done, list(robots), info


def _cmd_monitor(args: argparse.Namespace) -> int:
    try:
        spec = resolve_spec(args.spec)
        path = regular_file(args.trace, "trace file")
        done, robots, info = _verdicts(spec, path, args.robot)
        if args.robot is not None and args.robot not in robots:
            raise ModelLoadError(
                f"--robot {args.robot!r}: {args.trace} names no such robot (it names "
                f"{robots!r})" if robots else
                f"--robot {args.robot!r}: {args.trace} is one robot's trace (it names no "
                f"robot); drop --robot")
        wanted: list[str | None] = ([args.robot] if args.robot is not None
                                    else list(robots) or [None])
        verdicts = {r: done.get(r, _Verdict()) for r in wanted}
        if not any(v.events for v in verdicts.values()):
            shown = sorted(spec.events)
            raise ModelLoadError(
                f"{args.trace}: the trace shows none of the {len(shown)} events of "
                f"{spec.name!r} ({', '.join(shown[:6])}{', ...' if len(shown) > 6 else ''}): "
                f"not a trace of this specification's plant")
    except DesRobotError as exc:
        return error(exc)
    if info["cut"] is not None:
        print(f"warning: {args.trace}: line {info['cut']}, the last, is cut short (a run "
              f"stopped while writing it); read the {info['records']} records before it",
              file=sys.stderr)
    failed = False
    for robot, verdict in verdicts.items():
        who = args.trace if robot is None else f"{args.trace}: robot {robot}"
        violation = verdict.violation
        if violation is None:
            print(f"{who}: {verdict.events} events of {spec.name!r}, none leaves its "
                  f"language")
            continue
        failed = True
        record = verdict.record or {}
        so_far = " ".join(violation.prefix) if violation.prefix else "(empty string)"
        print(f"{who}: violation of {spec.name!r} at t={record.get('t')}: "
              f"{violation.event} is not allowed in state {violation.state}")
        print(f"record: {json.dumps(record)}")
        print(f"string so far ({len(violation.prefix)} events): {so_far}")
    return EXIT_FAILED if failed else EXIT_OK


def register(sub: Any) -> None:
    """Add ``monitor`` to the top-level parser."""
    p = sub.add_parser(
        "monitor", help="run a specification over a trace; report the first violation",
        description="Read TRACE.jsonl, take the executed commands and uncontrollable events "
                    "it shows, and run the specification over them. Exit 0: the trace stays "
                    "within the specification's language; 1: it leaves it (the first event "
                    "that does is printed with its time, record and the string before it); "
                    "2: the input could not be used (no records, a record with no kind or "
                    "time, time going backwards, no event of the specification). A "
                    "fleet's trace is monitored robot by robot. A last line cut short (a "
                    "killed run) is skipped with a warning.",
        epilog="example:\n  des-robot monitor out/experiment2/trace.jsonl "
               "--spec models/labmate.py:at-most-two-turns",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trace", help="a trace.jsonl written by des-robot run")
    p.add_argument("--robot", metavar="NAME",
                   help="a fleet's trace: monitor this robot only (default: each robot, "
                        "one verdict per robot)")
    p.add_argument("--spec", required=True, metavar="MODEL.py:NAME",
                   help="NAME is looked up first as a supervisor, by its key in a Model's "
                        "supervisors mapping (its specification is run), then as an "
                        "Automaton, by the module-level variable that holds it (not the "
                        "automaton's name); or a libFAUDES .gen file")
    p.set_defaults(func=_cmd_monitor)
