"""``des-robot check``: validate a model file and run the checks it declares."""

from __future__ import annotations

import argparse
from typing import Any

from des_robot.cli.common import EXIT_FAILED, EXIT_OK, error, format_table
from des_robot.core.loader import load_checks
from des_robot.errors import ModelLoadError

__all__ = ["register"]


def _cmd_check(args: argparse.Namespace) -> int:
    try:
        found = load_checks(args.model)
    except ModelLoadError as exc:
        return error(str(exc))
    results = []
    for check in found:
        try:
            results.append(check.run())
        except (ValueError, TypeError) as exc:  # a check naming unknown states, say
            return error(f"{args.model}: check {check.name!r} could not run: {exc}")
    rows = [(r.subject, r.check, "pass" if r.passed else "FAIL",
             "" if r.passed else r.detail) for r in results]
    print(format_table(("object", "check", "result", "witness / reason"), rows))
    failed = sum(not r.passed for r in results)
    print(f"\n{len(results) - failed} of {len(results)} checks passed")
    return EXIT_FAILED if failed else EXIT_OK


def register(sub: Any) -> None:
    """Add ``check`` to the top-level parser."""
    p = sub.add_parser(
        "check", help="validate a model file and run the checks it declares",
        description="Load MODEL.py by path, run every validation rule and declared check, and "
                    "print one line per check. Exit 0: all pass; 1: a check failed; 2: the "
                    "input could not be used.",
        epilog="example:\n  des-robot check models/labmate.py",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model", help="path of a Python model file")
    p.set_defaults(func=_cmd_check)
