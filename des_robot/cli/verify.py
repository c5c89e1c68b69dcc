"""``des-robot verify``: answer timed queries about a network a model file declares."""

from __future__ import annotations

import argparse
import functools
import sys
from pathlib import Path
from typing import Any

from des_robot.analysis.timed.model import Network
from des_robot.analysis.timed.query import Answer
from des_robot.analysis.timed.spec import (
    Expectation,
    TimedSpec,
    checker,
    declared_networks,
    expectation,
    judge,
    schedule_rows,
)
from des_robot.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, error, format_table
from des_robot.core.loader import load_file
from des_robot.errors import writing

__all__ = ["register", "schedule_table"]

_SCHEDULE = ("time", "edges", "locations", "variables", "clocks")


def schedule_table(net: Network, answer: Any) -> str:
    """An answer's witness schedule as a plain table (``""`` when it has none)."""
    if not isinstance(answer, Answer) or not answer.witness:
        return ""
    return format_table(_SCHEDULE, schedule_rows(net, answer.witness))


class _Progress:
    """A long search's count on stderr.

    On a terminal one line kept up to date, else a line per hundred thousand states.
    """

    def __init__(self) -> None:
        self.tty = sys.stderr.isatty()
        self.shown = False

    def report(self, states: int, waiting: int) -> None:
        text = f"  {states:,} symbolic states kept, {waiting:,} waiting"
        if self.tty:
            print(f"\r{text}", end="", file=sys.stderr, flush=True)
            self.shown = True
        elif states % 100_000 == 0:
            print(text, file=sys.stderr, flush=True)

    def done(self) -> None:
        if self.shown:
            print("\r\033[K", end="", file=sys.stderr, flush=True)
            self.shown = False


def _pick(path: str, found: dict[str, tuple[Network, TimedSpec | None]], name: str | None,
          scenario: str | None) -> tuple[str, Network, TimedSpec | None] | str | None:
    """The network to check, the one-line reason there is none, or ``None``: build one."""
    if scenario is not None:
        if found:
            return (f"{path}: --scenario builds a network from a model that declares none; "
                    f"this one declares {sorted(found)} (choose with --network)")
        return None
    if not found:
        return (f"{path}: declares no timed network (a TimedSpec or a Network at module "
                f"level); give --scenario S (a timing scenario that runs this model) to "
                f"build its reaction pipeline")
    if name is None:
        if len(found) > 1:
            return (f"{path}: declares {len(found)} timed networks {sorted(found)}; choose one "
                    f"with --network")
        name = next(iter(found))
    if name not in found:
        return f"{path}: no timed network {name!r} (declared: {sorted(found)})"
    return (name, *found[name])


def _from_scenario(path: str, args: argparse.Namespace) -> tuple[str, Network, list[str]] | str:
    """The reaction pipeline of ``--scenario``'s study for the model, or why there is none."""
    from des_robot.errors import ModelLoadError
    from des_robot.studies.timing.runner import load_study
    from des_robot.studies.timing.timed import study_network

    try:
        study = load_study(args.scenario)
        if Path(study.path.parent / study.scenario.model).resolve() != Path(path).resolve():
            return (f"{args.scenario}: its scenario runs model {study.scenario.model!r}, not "
                    f"{path}; give that model, or a scenario that runs this one")
        schemes = sorted(study.schemes)
        scheme = args.scheme
        if scheme is None:
            if len(schemes) > 1:
                return (f"{args.scenario}: its timing study has schemes {schemes}; choose one "
                        f"with --scheme")
            scheme = schemes[0]
        for option, value in (("--sensors", args.sensors), ("--processors", args.processors)):
            if value is not None and value < 0:
                return f"{option} must be a whole number >= 0, got {value}"
        unit = 1.0 if args.unit is None else args.unit
        if not unit > 0:
            return f"--unit must be a positive number of milliseconds, got {unit:g}"
        built = study_network(args.scenario, scheme=scheme, sensors=args.sensors,
                              processors=args.processors, io=args.io, unit=unit * 1e-3)
    except (ModelLoadError, ValueError) as exc:
        return str(exc)
    cpus = "a processor each" if not built.processors else f"{built.processors} processors"
    print(f"{args.scenario}, scheme {scheme!r}: {built.sensors} transducers, {cpus}, "
          f"{built.io} I/O, units of {unit:g} ms; analytic bound {built.bound}")
    name = f"{built.pipeline} reaction pipeline"
    return name, built.network, [built.queries["bounded"]]


def _cmd_verify(args: argparse.Namespace) -> int:
    path = args.model
    lone = [opt for opt, v in (("--scheme", args.scheme), ("--sensors", args.sensors),
                               ("--processors", args.processors), ("--io", args.io),
                               ("--unit", args.unit)) if v is not None]
    if lone and args.scenario is None:
        return error(f"{', '.join(lone)} build a network from a scenario: give --scenario S")
    module = load_file(path)
    picked = _pick(path, declared_networks(vars(module)), args.network, args.scenario)
    if isinstance(picked, str):
        return error(picked)
    defaults: list[str] = []
    if picked is None:
        built = _from_scenario(path, args)
        if isinstance(built, str):
            return error(built)
        name, net, defaults = built
        spec = None
    else:
        name, net, spec = picked
    items: list[Expectation]
    if args.queries or defaults:
        problems: list[str] = []
        read = [expectation(net, q, problems) for q in (args.queries or defaults)]
        if problems:
            return error(f"{path}: network {name!r}: " + "; ".join(problems))
        items = [e for e in read if e is not None]
    elif spec is not None and spec.expectations:
        items = list(spec.expectations)
    else:
        return error(f"{path}: network {name!r} declares no queries; give QUERY arguments")
    if args.uppaal is not None:
        from des_robot.analysis.timed.uppaal import to_uppaal_xml

        try:
            text = to_uppaal_xml(net, [e.query for e in items])
        except ValueError as exc:  # a name UPPAAL would not read
            return error(f"{path}: network {name!r}: {exc}")
        out = Path(args.uppaal)
        with writing(out):
            out.write_text(text, encoding="utf-8")
        print(f"wrote {out} (UPPAAL 4.x XML, {len(items)} queries)")
    check = checker()
    if args.max_states is not None:
        if args.max_states < 1:
            return error(f"--max-states must be a whole number >= 1, got {args.max_states}")
        check = functools.partial(check, max_states=args.max_states)
    watch = _Progress()
    print(f"network {name} ({len(net.automata)} automata, {net.n_clocks} clocks)", flush=True)
    rows = []
    witnesses = []
    failed = 0
    for e in items:
        try:
            answer = check(net, e.query, progress=watch.report)
        except ValueError as exc:  # the model misbehaves: a variable leaves its range, say
            watch.done()
            return error(f"{path}: network {name!r}: query {e.text!r}: {exc}")
        watch.done()
        ok, said = judge(e, answer)
        failed += not ok
        rows.append((e.text, e.expected, said, "pass" if ok else "FAIL", answer.states))
        table = schedule_table(net, answer)
        if table and (not ok or e.query.kind == "sup"):
            witnesses.append(f"\n{'witness' if not ok else 'schedule'} of {e.text}:\n{table}")
    print(format_table(("query", "expected", "answer", "result", "states"), rows))
    for text in witnesses:
        print(text)
    print(f"\n{len(items) - failed} of {len(items)} queries as expected")
    return EXIT_FAILED if failed else EXIT_OK


def register(sub: Any) -> None:
    """Add ``verify`` to the top-level parser."""
    p = sub.add_parser(
        "verify", help="answer timed queries (E<>, A[], sup, -->) about a declared network",
        description="Load MODEL.py, take the timed network it declares (a TimedSpec or a "
                    "Network at module level; --network names one) and answer each QUERY, "
                    "or the spec's own queries when none is given, with the zone checker. A "
                    "failing query, and every sup, is followed by its witness schedule. "
                    f"Exit 0: every query as expected; 1: one is not; {EXIT_BAD_INPUT}: the "
                    "input could not be used (no network, an unknown name, a query that "
                    "does not parse).",
        epilog="query forms:\n  'E<> p'  'A[] p'  'sup{p}: x'  'sup{p}: x <= 40'  "
               "'p --> q within T'\n"
               "examples:\n  des-robot verify examples/timed_lamp.py --network lamp\n"
               "  des-robot verify examples/timed_lamp.py --network lamp "
               "'A[] !lamp.low || y <= 10'\n"
               "  des-robot verify examples/timed_lamp.py --network lamp --uppaal lamp.xml\n"
               "  des-robot verify models/labmate.py --scenario sim/timing.py "
               "--scheme centralized",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model", help="path of a Python model file")
    p.add_argument("queries", nargs="*", metavar="QUERY",
                   help="a query; a plain one is expected to hold (sup: to be finite), "
                        "'sup{p}: x <= N' to be at most N")
    p.add_argument("--network", metavar="NAME",
                   help="the declared network (a TimedSpec's name or a Network's variable)")
    p.add_argument("--scenario", metavar="S",
                   help="for a model with no declared network: build the reaction pipeline "
                        "of the timing study of scenario file S (which runs MODEL.py) from "
                        "one of its runs' figures; default query: the sup of the reaction "
                        "latency at most the analytic bound")
    p.add_argument("--scheme", help="with --scenario: the study's scheme (needed when it has "
                                    "several)")
    p.add_argument("--sensors", type=int, metavar="N",
                   help="with --scenario: transducers in the ring (default the model's)")
    p.add_argument("--processors", type=int, metavar="K",
                   help="with --scenario: shared processors, 0 one per process (default the "
                        "scenario's)")
    p.add_argument("--io", choices=["serial", "parallel"],
                   help="with --scenario: how transducers are read (default the study's)")
    p.add_argument("--unit", type=float, metavar="MS",
                   help="with --scenario: the network's time unit in ms (default 1)")
    p.add_argument("--max-states", type=int, metavar="N",
                   help="symbolic states the checker may keep per query (default 1,000,000); "
                        "more is an error")
    p.add_argument("--uppaal", metavar="OUT.xml",
                   help="also write the network and the queries as UPPAAL 4.x XML")
    p.set_defaults(func=_cmd_verify, intermixed="queries")
