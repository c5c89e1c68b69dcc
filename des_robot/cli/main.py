"""The top-level parser: every subcommand registered explicitly, and :func:`main`."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from des_robot import __version__
from des_robot.cli import (
    check,
    live,
    monitor,
    paper,
    render,
    run,
    timing,
    tolerance,
    verify,
    view,
    worlds,
)
from des_robot.cli.common import (
    EXIT_BAD_INPUT,
    Parser,
    UsageError,
    check_common_options,
    debug_wanted,
    error,
    guarded,
)

__all__ = ["build_parser", "main"]

SUBCOMMANDS = (check, verify, render, run, view, live, paper, timing, tolerance, worlds,
               monitor)
"""The subcommand modules, in the order ``--help`` lists them; each has ``register(sub)``."""


def build_parser() -> argparse.ArgumentParser:
    """The top-level argument parser."""
    parser = Parser(
        prog="des-robot",
        description="Discrete-event-systems modeling for sensor-based robot control: declare a "
                    "robot's behaviour in a Python model file, then check, draw, simulate and "
                    "time it.",
        epilog="examples:\n  des-robot check models/labmate.py\n"
               "  des-robot render models/labmate.py --out out",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"des-robot {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="on an error, print the traceback too (anywhere on the command "
                             "line; or set DES_ROBOT_DEBUG=1)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in SUBCOMMANDS:
        module.register(sub)
    return parser


def _intermix(parser: argparse.ArgumentParser, args: argparse.Namespace,
              extras: list[str]) -> None:
    """Give a subcommand's list positional the words argparse left after an option.

    argparse takes a subcommand's positionals in one run (``verify MODEL Q1 --network N Q2``
    would leave ``Q2``); a subcommand that sets ``intermixed=DEST`` gets them appended to
    ``args.DEST``. Anything else left over is refused as argparse would.
    """
    dest = getattr(args, "intermixed", None)
    if dest is not None:
        words = [w for w in extras if not w.startswith("-")]
        getattr(args, dest).extend(words)
        extras = [w for w in extras if w.startswith("-")]
    if extras:
        parser.error(f"unrecognized arguments: {' '.join(extras)}")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit code.

    Exit codes: 0 done; 1 a check failed or a run stopped on a client's failure; 2 the input
    could not be used (one ``error:`` line names the file, line or option); 130 Ctrl-C.
    ``--help`` and ``--version`` raise :class:`SystemExit` with code 0, as argparse does.
    """
    words = list(sys.argv[1:] if argv is None else argv)
    debug = debug_wanted(words)
    try:
        parser = build_parser()
        args, extras = parser.parse_known_args(words)
        _intermix(parser, args, extras)
        check_common_options(args)
    except UsageError as exc:
        return error(exc)
    except KeyboardInterrupt:
        return error("interrupted (Ctrl-C)", 130)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    if getattr(args, "format", "absent") is None:
        args.format = ["svg,dot,mermaid,md"]
    return guarded(args.func, args, debug=debug)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
