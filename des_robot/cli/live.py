"""The ``des-robot live`` subcommand: a scenario as separate processes, in real time."""

from __future__ import annotations

import argparse
import os
from typing import Any

from des_robot.cli.common import EXIT_BAD_INPUT, error, positive, user_frame
from des_robot.errors import DesRobotError, one_line

__all__ = ["register"]


_positive = positive()
"""An argparse type: a finite number > 0."""


def _cmd_live(args: argparse.Namespace) -> int:
    from des_robot.live import signals

    # stop signals first, the launcher's too: a stop while the scenario loads is not lost
    former = signals.install()
    try:
        return _live(args)
    finally:  # given back (to a caller from Python, say: the tests)
        signals.restore(former)
        signals.PENDING.clear()


def _live(args: argparse.Namespace) -> int:
    # every rank of an mpirun loads the scenario: only rank 0 says what is wrong with it
    quiet = _rank(args) not in (None, 0)
    from des_robot.experiments.scenario import load_scenario
    from des_robot.live import launch
    from des_robot.live.roles import ServerLost

    try:
        sc = load_scenario(args.scenario)
    except (DesRobotError, ValueError, TypeError) as exc:
        return EXIT_BAD_INPUT if quiet else error(exc)
    out = args.out or f"out/{sc.name}-live"
    opts = launch.options(scenario=args.scenario, out=out, speed=args.speed,
                          until=args.until, transport=args.transport,
                          on_client_error=args.on_client_error, silence=args.silence,
                          seed=args.seed, world=args.world, slack=args.slack,
                          view=not args.no_view)
    try:
        if args.rank is None and not launch.is_rank():
            # the launcher resolves the scenario as every rank will, so that a field a live
            # run cannot honour is refused here, once, before any process starts
            from des_robot.live.roles import Setup

            setup = Setup.load(opts)
        if args.rank is not None:  # a worker of --transport local
            return launch.run_here(opts, rank=args.rank, size=args.size,
                                   sockets=args.sockets)
        if launch.is_rank():  # under an mpirun: this process is one rank
            if args.transport != "mpi":
                return error("--transport local cannot run under mpirun; drop it",
                             EXIT_BAD_INPUT)
            why = launch.mpi_available()
            if why is not None:
                return error(f"--transport mpi: {why}", EXIT_BAD_INPUT)
            return launch.run_here(opts)
        return launch.launch(opts, setup)
    except ServerLost as exc:  # raised by the robot's rank alone: one line for the run
        return 1 if args.launched else error(exc, 1)  # (else the launcher says it)
    except launch.LaunchError as exc:
        return EXIT_BAD_INPUT if quiet else error(exc, EXIT_BAD_INPUT)
    except (DesRobotError, ValueError, TypeError) as exc:
        if quiet:
            return EXIT_BAD_INPUT
        where = "" if isinstance(exc, DesRobotError) else user_frame(exc)
        return error(f"{where}: {type(exc).__name__}: {one_line(exc)}" if where else exc)


def _rank(args: argparse.Namespace) -> int | None:
    """The rank of this process (``None``: the launcher), as its arguments or mpirun say."""
    if args.rank is not None:
        return int(args.rank)
    for var in ("OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"):
        if os.environ.get(var, "").isdigit():
            return int(os.environ[var])
    return None


def register(sub: Any) -> None:
    """Add ``live`` to the top-level parser."""
    p = sub.add_parser(
        "live", help="run a scenario live: server, robot and each client in its own process",
        description="Run SCENARIO.py live: the server with its controller, the robot and "
                    "each client in a process of its own, exchanging the run's messages "
                    "over MPI (mpirun is started for you; or run this command under an "
                    "mpirun you started, e.g. across hosts) or over local sockets, in "
                    "wall-clock time scaled by --speed. Writes trace.jsonl, server.log, "
                    "summary.json (with measured latencies) and trajectory plots into "
                    "--out. Exit 0: done; 1: a client failed (without "
                    "--on-client-error isolate), the robot or the server process was lost, "
                    "or a process fell more than --slack behind; 2: bad input or MPI "
                    "missing; 130: Ctrl-C; 143: SIGTERM. See docs/live.md.",
        epilog="examples:\n  des-robot live sim/experiment1.py --until 30 --speed 5\n"
               "  des-robot live sim/experiment1.py --transport local --until 20\n"
               "  mpirun -host a,b -n 4 des-robot live sim/experiment1.py --until 60",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", help="path of a scenario file")
    p.add_argument("--transport", choices=("mpi", "local"), default="mpi",
                   help="MPI (default) or Unix sockets on this host")
    p.add_argument("--speed", type=_positive, default=1.0,
                   help="simulated seconds per wall-clock second (default 1: real time)")
    p.add_argument("--until", type=_positive, help="simulated seconds (default: the "
                                                   "scenario's)")
    p.add_argument("--out", help="output directory (default: out/<scenario>-live)")
    p.add_argument("--seed", type=int, help="seed (default: the scenario's)")
    p.add_argument("--world", help="world name or .json path (default: the scenario's)")
    p.add_argument("--on-client-error", choices=("stop", "isolate"),
                   help="a client process that fails, dies or hangs stops the run, or is "
                        "isolated (client_failed record) while the others go on (default: "
                        "the scenario's faults, else stop)")
    p.add_argument("--silence", type=_positive, default=2.0, metavar="SECONDS",
                   help="wall seconds without a word from a client, the robot or the "
                        "server process before it counts as dead or hung (default 2)")
    p.add_argument("--slack", type=_positive, default=1.0, metavar="SECONDS",
                   help="simulated seconds a process may fall behind the wall clock times "
                        "--speed before the run stops: it does not keep up (default 1)")
    p.add_argument("--no-view", action="store_true",
                   help="do not write view.html, the trace's replay page (docs/view.md)")
    p.add_argument("--rank", type=int, help=argparse.SUPPRESS)
    p.add_argument("--launched", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--size", type=int, help=argparse.SUPPRESS)
    p.add_argument("--sockets", help=argparse.SUPPRESS)
    p.set_defaults(func=_cmd_live)
