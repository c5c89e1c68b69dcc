"""``des-robot monitor``: run a specification over a trace and report the first violation."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from des_robot.analysis.supervisory import from_gen
from des_robot.analysis.supervisory.supervisor import monitor, trace_events, trace_robots
from des_robot.cli.common import EXIT_FAILED, EXIT_OK, error
from des_robot.core.automaton import Automaton
from des_robot.core.loader import load_file
from des_robot.core.model import Model
from des_robot.errors import DesRobotError, ModelLoadError

__all__ = ["register", "resolve_spec"]


def resolve_spec(text: str) -> Automaton:
    """The specification ``MODEL.py:NAME`` names, or the one a ``.gen`` file holds.

    ``NAME`` is a supervisor of the file's model (its specification is used), or an
    automaton at the file's module level.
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
    sups = sorted({s for v in namespace.values() if isinstance(v, Model)
                   for s in v.supervisors})
    autos = sorted(k for k, v in namespace.items() if isinstance(v, Automaton))
    raise ModelLoadError(f"{path}: no supervisor or automaton named {name!r}; supervisors: "
                         f"{sups!r}, automata: {autos!r}")


def _records(path: str) -> tuple[list[dict[str, Any]], int | None]:
    """The trace's records, checked; and the number of a cut-short last line, if any.

    Refused, naming the file: no such file, not JSON lines (a bad line other than a last line
    with no newline, which a run killed while writing leaves), a record that is not an
    object with a ``kind`` and a numeric ``t``, time going backwards, no records at all.
    """
    if not Path(path).is_file():
        raise ModelLoadError(f"{path}: no such trace file")
    records: list[dict[str, Any]] = []
    cut: int | None = None
    last = -math.inf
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
                records.append(rec)
    except UnicodeDecodeError as exc:
        raise ModelLoadError(f"{path}: not a trace (JSON lines): {exc}") from None
    if not records:
        raise ModelLoadError(f"{path}: the trace holds no records")
    return records, cut


def _cmd_monitor(args: argparse.Namespace) -> int:
    try:
        spec = resolve_spec(args.spec)
        records, cut = _records(args.trace)
        robots = trace_robots(records)
        if args.robot is not None and args.robot not in robots:
            raise ModelLoadError(
                f"--robot {args.robot!r}: {args.trace} names no such robot (it names "
                f"{robots!r})" if robots else
                f"--robot {args.robot!r}: {args.trace} is one robot's trace (it names no "
                f"robot); drop --robot")
        wanted: list[str | None] = ([args.robot] if args.robot is not None
                                    else list(robots) or [None])
        strings = {r: list(trace_events(records, spec.events, robot=r)) for r in wanted}
        if not any(strings.values()):
            shown = sorted(spec.events)
            raise ModelLoadError(
                f"{args.trace}: the trace shows none of the {len(shown)} events of "
                f"{spec.name!r} ({', '.join(shown[:6])}{', ...' if len(shown) > 6 else ''}): "
                f"not a trace of this specification's plant")
    except DesRobotError as exc:
        return error(exc)
    if cut is not None:
        print(f"warning: {args.trace}: line {cut}, the last, is cut short (a run stopped "
              f"while writing it); read the {len(records)} records before it",
              file=sys.stderr)
    failed = False
    for robot, events in strings.items():
        who = args.trace if robot is None else f"{args.trace}: robot {robot}"
        violation = monitor(spec, (e for _, _, e in events))
        if violation is None:
            print(f"{who}: {len(events)} events of {spec.name!r}, none leaves its language")
            continue
        failed = True
        _, record, event = events[violation.index]
        so_far = " ".join(violation.prefix) if violation.prefix else "(empty string)"
        print(f"{who}: violation of {spec.name!r} at t={record.get('t')}: {event} is not "
              f"allowed in state {violation.state}")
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
