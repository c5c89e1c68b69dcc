"""``des-robot check``: validate a model file and run the checks it declares."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from des_robot.analysis.timed.spec import CheckerUnavailable, TimedSpec, timed_specs
from des_robot.cli.common import EXIT_FAILED, EXIT_OK, error, format_table
from des_robot.cli.verify import schedule_table
from des_robot.core.check import CheckResult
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
                timed = [c for spec in timed_specs(vars(module)) for c in spec.checks()]
                found += checks_in(module, path, timed)
                models += collect(vars(module))[0]
            except ModelLoadError as exc:
                # a folder may hold helpers that declare nothing; a broken file is an error
                if len(paths) == 1 or "nothing to check" not in str(exc):
                    raise
    except ModelLoadError as exc:
        return error(str(exc))
    if not found:
        return error(f"{args.model}: nothing to check in any of its {len(paths)} files")
    results: list[CheckResult | None] = []
    rows = []
    schedules = []
    not_run = ""
    for check in found:
        try:
            r = check.run()
        except CheckerUnavailable as exc:  # not a pass: say it could not be run
            results.append(None)
            rows.append((check.subject_name, check.name, "n/a", str(exc)))
            not_run = str(exc)
            continue
        except (ValueError, TypeError) as exc:  # a check naming unknown states, say
            return error(f"{args.model}: check {check.name!r} could not run: {exc}")
        results.append(r)
        rows.append((r.subject, r.check, "pass" if r.passed else "FAIL",
                     "" if r.passed else r.detail))
        if not r.passed and isinstance(check.subject, TimedSpec):
            table = schedule_table(check.subject.network, r.witness)
            if table:
                schedules.append(f"\nwitness of {r.subject}: {r.check}:\n{table}")
    print(format_table(("object", "check", "result", "witness / reason"), rows))
    for text in schedules:
        print(text)
    ran = [r for r in results if r is not None]
    failed = sum(not r.passed for r in ran)
    for m in models:
        if m.robot is not None:
            print(f"\nrobot {m.robot.name} (model {m.name}):")
            for part, text in m.robot.describe():
                print(f"  {part:8} {text}")
    skipped = len(results) - len(ran)
    print(f"\n{len(ran) - failed} of {len(results)} checks passed"
          + (f"; {skipped} not run: {not_run}" if skipped else ""))
    return EXIT_FAILED if failed or skipped else EXIT_OK


def register(sub: Any) -> None:
    """Add ``check`` to the top-level parser."""
    p = sub.add_parser(
        "check", help="validate a model file and run the checks it declares",
        description="Load MODEL.py by path (or every model file of a folder), run every "
                    "validation rule, declared check and timed spec query, and print one line "
                    "per check. Exit 0: all pass; 1: a check failed (or a timed query could "
                    "not run: no timed checker); 2: the input could not be used.",
        epilog="examples:\n  des-robot check models/labmate.py\n  des-robot check models/",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model", help="path of a Python model file, or a folder of them")
    p.set_defaults(func=_cmd_check)
