"""``des-robot monitor``: run a specification over a trace and report the first violation."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from des_robot.analysis.supervisory import from_gen
from des_robot.analysis.supervisory.supervisor import monitor, trace_events
from des_robot.cli.common import EXIT_FAILED, EXIT_OK, error
from des_robot.core.automaton import Automaton
from des_robot.core.loader import load_file
from des_robot.core.model import Model
from des_robot.errors import DesRobotError, ModelLoadError
from des_robot.trace.records import read_trace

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


def _records(path: str) -> list[dict[str, Any]]:
    if not Path(path).is_file():
        raise ModelLoadError(f"{path}: no such trace file")
    try:
        return list(read_trace(path))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        line = getattr(exc, "lineno", "?")
        raise ModelLoadError(f"{path}: not a trace (JSON lines): line {line}: {exc}"
                             ) from None


def _cmd_monitor(args: argparse.Namespace) -> int:
    try:
        spec = resolve_spec(args.spec)
        records = _records(args.trace)
    except DesRobotError as exc:
        return error(exc)
    events = list(trace_events(records, spec.events))
    violation = monitor(spec, (e for _, _, e in events))
    if violation is None:
        print(f"{args.trace}: {len(events)} events of {spec.name!r}, none leaves its "
              f"language")
        return EXIT_OK
    _, record, event = events[violation.index]
    so_far = " ".join(violation.prefix) if violation.prefix else "(empty string)"
    print(f"{args.trace}: violation of {spec.name!r} at t={record.get('t')}: {event} is not "
          f"allowed in state {violation.state}")
    print(f"record: {json.dumps(record)}")
    print(f"string so far ({len(violation.prefix)} events): {so_far}")
    return EXIT_FAILED


def register(sub: Any) -> None:
    """Add ``monitor`` to the top-level parser."""
    p = sub.add_parser(
        "monitor", help="run a specification over a trace; report the first violation",
        description="Read TRACE.jsonl, take the executed commands and uncontrollable events "
                    "it shows, and run the specification over them. Exit 0: the trace stays "
                    "within the specification's language; 1: it leaves it (the first event "
                    "that does is printed with its time, record and the string before it); "
                    "2: the input could not be used.",
        epilog="example:\n  des-robot monitor out/experiment2/trace.jsonl "
               "--spec models/labmate.py:at-most-two-turns",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trace", help="a trace.jsonl written by des-robot run")
    p.add_argument("--spec", required=True, metavar="MODEL.py:NAME",
                   help="a supervisor of the model (its specification), an automaton of the "
                        "file, or a libFAUDES .gen file")
    p.set_defaults(func=_cmd_monitor)
