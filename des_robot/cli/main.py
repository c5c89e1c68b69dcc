"""The top-level parser: every subcommand registered explicitly, and :func:`main`."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from des_robot import __version__
from des_robot.cli import check, monitor, paper, render, run, timing, tolerance
from des_robot.cli.common import EXIT_BAD_INPUT, EXIT_OK, error
from des_robot.errors import DeclarationError

__all__ = ["build_parser", "main"]

SUBCOMMANDS = (check, render, run, paper, timing, tolerance, monitor)
"""The subcommand modules, in the order ``--help`` lists them; each has ``register(sub)``."""


def build_parser() -> argparse.ArgumentParser:
    """The top-level argument parser."""
    parser = argparse.ArgumentParser(
        prog="des-robot",
        description="Discrete-event-systems modeling for sensor-based robot control: declare a "
                    "robot's behaviour in a Python model file, then check, draw, simulate and "
                    "time it.",
        epilog="examples:\n  des-robot check models/labmate.py\n"
               "  des-robot render models/labmate.py --out out",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"des-robot {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in SUBCOMMANDS:
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    if getattr(args, "format", "absent") is None:
        args.format = ["svg,dot,mermaid,md"]
    try:
        code: int = args.func(args)
    except DeclarationError as exc:
        return error(exc)
    except BrokenPipeError:  # pragma: no cover - e.g. piped into head
        return EXIT_OK
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
