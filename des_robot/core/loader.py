"""Loading model and scenario files by path, with clear errors instead of tracebacks."""

from __future__ import annotations

import importlib.util
import itertools
import sys
import traceback
from pathlib import Path
from types import ModuleType

from des_robot.core.check import Check, valid
from des_robot.core.model import Model, collect
from des_robot.errors import DesRobotError, ModelLoadError, StopSignal, one_line

__all__ = ["checks_in", "load_checks", "load_file", "load_model"]

_COUNTER = itertools.count()


def load_file(path: str | Path) -> ModuleType:
    """Import a Python file by path as a fresh module.

    Raises
    ------
    ModelLoadError
        If the file is missing, is not Python, has a syntax error or raises on import
        (the message names the file and line).
    """
    p = Path(path)
    if not p.exists():
        raise ModelLoadError(f"{p}: no such file")
    if p.is_dir() or p.suffix != ".py":
        raise ModelLoadError(f"{p}: not a Python model file (expected a .py file)")
    try:
        with p.open("rb") as f:
            f.read(1)
    except OSError as exc:
        raise ModelLoadError(f"{p}: cannot be read: {exc.strerror or exc}") from None
    name = f"des_robot_user_{next(_COUNTER)}_{p.stem}"
    spec = importlib.util.spec_from_file_location(name, p)
    if spec is None or spec.loader is None:  # pragma: no cover - guarded by the checks above
        raise ModelLoadError(f"{p}: cannot be imported")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except (KeyboardInterrupt, StopSignal):  # Ctrl-C, or a signal that stops a run
        sys.modules.pop(name, None)
        raise
    except BaseException as exc:
        sys.modules.pop(name, None)
        raise ModelLoadError(_import_failure(exc, p)) from None
    return module


def _import_failure(exc: BaseException, p: Path) -> str:
    """One line saying why importing ``p`` failed, with the file and line."""
    if isinstance(exc, SyntaxError) and (exc.filename is None
                                         or Path(exc.filename).resolve() == p.resolve()):
        return f"{p}:{exc.lineno}: syntax error: {exc.msg}"
    if isinstance(exc, UnicodeDecodeError):
        return f"{p}: not UTF-8 text: {exc.reason} at byte {exc.start}"
    where = f"{p}:{_user_line(exc, p)}"
    if isinstance(exc, SystemExit):
        return (f"{where}: called sys.exit({exc.code!r}) while being imported; a model or "
                f"scenario file must define objects, not exit")
    if isinstance(exc, DesRobotError):
        return f"{where}: {one_line(exc)}"
    if isinstance(exc, RecursionError):
        return f"{where}: RecursionError: {exc}"
    return f"{where}: {type(exc).__name__}: {exc}"


def _user_line(exc: BaseException, path: Path) -> str:
    """The line of the user's file where ``exc`` came from (the last frame in that file)."""
    line = "?"
    resolved = str(path.resolve())
    for frame in traceback.extract_tb(exc.__traceback__):
        if str(Path(frame.filename).resolve()) == resolved:
            line = str(frame.lineno)
    return line


def load_model(path: str | Path) -> Model:
    """Load the one :class:`Model` a file declares."""
    models, _, _ = collect(vars(load_file(path)))
    if len(models) != 1:
        raise ModelLoadError(f"{path}: expected one Model, found {len(models)}")
    return models[0]


def load_checks(path: str | Path) -> list[Check]:
    """Every check a file declares: its models' checks, bare objects' validation, bare checks.

    Raises
    ------
    ModelLoadError
        If the file cannot be loaded or declares nothing to check.
    """
    return checks_in(load_file(path), path)


def checks_in(module: ModuleType, path: str | Path) -> list[Check]:
    """Every check a loaded file (``module``, from ``path``) declares: see :func:`load_checks`."""
    models, loose, checks = collect(vars(module))
    out: list[Check] = []
    for m in models:
        out += m.all_checks()
    out += [valid(x) for x in loose]
    out += checks
    if not out:
        raise ModelLoadError(f"{path}: nothing to check (no Model, Automaton, DecisionTable "
                             f"or Check at module level)")
    return out
