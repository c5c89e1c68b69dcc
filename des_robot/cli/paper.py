"""``des-robot paper``: regenerate the paper's figures, tables and experiments into a report."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from des_robot.cli.common import EXIT_OK, error
from des_robot.errors import DesRobotError

__all__ = ["register"]


def _cmd_paper(args: argparse.Namespace) -> int:
    from des_robot import paper  # the whole stack: imported when the command runs

    def say(step: str) -> None:
        if sys.stderr.isatty():
            print(f"  {step} ...", file=sys.stderr)

    try:
        index = paper.build(args.out, seed=args.seed, progress=say)
    except (DesRobotError, ValueError) as exc:  # OSErrors: the boundary in cli.common
        return error(exc)
    print(f"report: {index} (and {index.with_suffix('.md')})")
    return EXIT_OK


def register(sub: Any) -> None:
    """Add ``paper`` to the top-level parser."""
    p = sub.add_parser(
        "paper", help="regenerate the paper's figures, tables and experiments into a report",
        description="Regenerate everything the paper shows (Figure 13's state diagram, "
                    "Figure 14's sensor groups, Table 1 and its cases, the experiments' "
                    "trajectories, the tolerance analysis, the timing comparison) into "
                    "DIR/index.html and DIR/index.md, naming for each the paper's section.",
        epilog="example:\n  des-robot paper --out out/paper",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="out/paper", help="output directory (default: out/paper)")
    p.add_argument("--seed", type=int, default=0, help="seed of every run (default: 0)")
    p.set_defaults(func=_cmd_paper)
