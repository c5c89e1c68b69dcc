"""``des-robot check``: validate a model file and run the checks it declares."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from des_robot.cli.common import EXIT_FAILED, EXIT_OK, error, format_table
from des_robot.core.loader import checks_in, load_file
from des_robot.core.model import Model, collect
from des_robot.errors import ModelLoadError

__all__ = ["model_files", "register"]

_NOT_MODELS = ("__init__.py", "conftest.py", "setup.py")


def model_files(path: str) -> list[Path]:
    """The model files ``path`` names: itself, or every ``.py`` file under a folder.

    In a folder, ``__init__.py``, ``conftest.py``, ``setup.py``, files whose name starts with
    ``_`` or ``test_`` and hidden folders are skipped; the rest are sorted by path.

    Raises
    ------
    ModelLoadError
        If a folder holds no Python file.
    """
    p = Path(path)
    if not p.is_dir():
        return [p]
    files = sorted(f for f in p.rglob("*.py")
                   if f.name not in _NOT_MODELS and not f.name.startswith(("_", "test_"))
                   and not any(part.startswith(".") for part in f.relative_to(p).parts))
    if not files:
        raise ModelLoadError(f"{path}: a folder with no model file (*.py) in it")
    return files


def _cmd_check(args: argparse.Namespace) -> int:
    try:
        paths = model_files(args.model)
        found = []
        models: list[Model] = []
        for path in paths:
            try:
                module = load_file(path)
                found += checks_in(module, path)
                models += collect(vars(module))[0]
            except ModelLoadError as exc:
                # a folder may hold helpers that declare nothing; a broken file is an error
                if len(paths) == 1 or "nothing to check" not in str(exc):
                    raise
    except ModelLoadError as exc:
        return error(str(exc))
    if not found:
        return error(f"{args.model}: nothing to check in any of its {len(paths)} files")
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
    for m in models:
        if m.robot is not None:
            print(f"\nrobot {m.robot.name} (model {m.name}):")
            for part, text in m.robot.describe():
                print(f"  {part:8} {text}")
    print(f"\n{len(results) - failed} of {len(results)} checks passed")
    return EXIT_FAILED if failed else EXIT_OK


def register(sub: Any) -> None:
    """Add ``check`` to the top-level parser."""
    p = sub.add_parser(
        "check", help="validate a model file and run the checks it declares",
        description="Load MODEL.py by path (or every model file of a folder), run every "
                    "validation rule and declared check, and print one line per check. Exit "
                    "0: all pass; 1: a check failed; 2: the input could not be used.",
        epilog="examples:\n  des-robot check models/labmate.py\n  des-robot check models/",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model", help="path of a Python model file, or a folder of them")
    p.set_defaults(func=_cmd_check)
