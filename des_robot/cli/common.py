"""What every subcommand shares: exit codes, the error boundary, tables, the progress bar.

Every subcommand runs inside :func:`guarded`, the one error boundary of the command line:
whatever escapes a subcommand (an error of des-robot's own, an OSError on an input or output,
an exception or ``sys.exit`` in user code, Ctrl-C) ends as exactly one ``error:`` line on
stderr and a documented exit code, never a traceback. ``--debug`` (or ``DES_ROBOT_DEBUG=1``)
prints the traceback as well.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import traceback
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn

from des_robot.errors import one_line

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_FAILED",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "Parser",
    "UsageError",
    "check_common_options",
    "debug_wanted",
    "error",
    "format_table",
    "guarded",
    "positive",
    "progress_bar",
    "user_frame",
]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
EXIT_INTERRUPTED = 130
"""Ctrl-C (128 + SIGINT), as shells report it."""

DEBUG_ENV = "DES_ROBOT_DEBUG"
"""Environment variable that, set to ``1``, shows tracebacks as ``--debug`` does."""

_PACKAGE_DIR = Path(__file__).resolve().parent.parent


class UsageError(Exception):
    """A command line argparse refused (an unknown option, a value of the wrong type)."""


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors raise :class:`UsageError` instead of printing usage.

    Sub-parsers made with ``add_subparsers().add_parser`` are of the same class, so every
    subcommand's argument errors reach the boundary as one line naming the option.
    """

    def error(self, message: str) -> NoReturn:
        """Raise :class:`UsageError` naming the subcommand (argparse would print usage)."""
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


def debug_wanted(argv: list[str]) -> bool:
    """Remove every ``--debug`` before ``--`` from ``argv``; whether tracebacks are wanted.

    ``--debug`` may stand anywhere on the command line; ``DES_ROBOT_DEBUG=1`` asks the same.
    """
    end = argv.index("--") if "--" in argv else len(argv)
    found = "--debug" in argv[:end]
    argv[:end] = [a for a in argv[:end] if a != "--debug"]
    env = os.environ.get(DEBUG_ENV, "").strip().lower() not in ("", "0", "no", "off", "false")
    return found or env


def check_common_options(args: argparse.Namespace) -> None:
    """Refuse values of the options several subcommands share (``--seed``, ``--until``).

    Raises
    ------
    UsageError
        Naming the option: a negative seed, a simulated time that is not a positive number.
    """
    seed = getattr(args, "seed", None)
    if isinstance(seed, int) and seed < 0:
        raise UsageError(f"--seed must be a whole number >= 0, got {seed}")
    until = getattr(args, "until", None)
    if isinstance(until, float) and not (math.isfinite(until) and until > 0):
        raise UsageError(f"--until must be a positive number of seconds, got {until:g}")


def user_frame(exc: BaseException) -> str:
    """``file:line`` of the last frame outside des-robot and Python's own libraries, or ``""``."""
    lib_dirs = {Path(p).resolve() for p in (sys.prefix, sys.base_prefix, sys.exec_prefix)}
    seen: set[int] = set()
    link: BaseException | None = exc
    while link is not None and id(link) not in seen:  # this one, then what it was raised from
        seen.add(id(link))
        where = ""
        for frame in traceback.extract_tb(link.__traceback__):
            path = Path(frame.filename).resolve()
            if (_PACKAGE_DIR in path.parents or frame.filename.startswith("<")
                    or any(d in path.parents for d in lib_dirs)):
                continue
            where = f"{frame.filename}:{frame.lineno}"
        if where:
            return where
        link = link.__cause__ or link.__context__
    return ""


def _os_message(exc: OSError) -> str:
    """An OSError as ``path: reason`` (both paths for a rename or a copy)."""
    reason = exc.strerror or str(exc)
    if exc.filename is None:
        return f"{type(exc).__name__}: {reason}"
    names = f"{exc.filename}" + (f" -> {exc.filename2}" if exc.filename2 is not None else "")
    if isinstance(exc, FileExistsError):
        return f"{names}: exists and is not a folder"
    if isinstance(exc, NotADirectoryError):
        return f"{names}: a part of this path is a file, not a folder"
    return f"{names}: {reason[:1].lower() + reason[1:]}"


def guarded(func: Callable[[argparse.Namespace], int], args: argparse.Namespace, *,
            debug: bool = False) -> int:
    """Run one subcommand inside the error boundary; return its exit code.

    A subcommand's own return value passes through (0 ok, 1 a failed check or run, 2 bad
    input it reported itself). Whatever it raises is answered with exactly one ``error:``
    line: an error of des-robot's own or an OSError on an input or output gives exit 2 naming
    the file; ``sys.exit`` or another exception from user code gives exit 2 naming the
    file and line where it came from; Ctrl-C gives exit 130. With ``debug`` the traceback
    is printed first.
    """
    from des_robot.errors import DesRobotError

    _debug["on"] = debug
    try:
        return func(args)
    except BrokenPipeError:  # pragma: no cover - e.g. piped into head
        return EXIT_OK
    except KeyboardInterrupt:
        return error("interrupted (Ctrl-C)", EXIT_INTERRUPTED)
    except (DesRobotError, UsageError) as exc:
        return error(exc)
    except OSError as exc:
        return error(_os_message(exc))
    except SystemExit as exc:
        where = user_frame(exc)
        return error(f"{where + ': ' if where else ''}sys.exit({exc.code!r}) was called while "
                     f"des-robot ran user code; a model or scenario must not exit")
    except BaseException as exc:
        where = user_frame(exc)
        hint = "" if debug else f" (run with --debug or {DEBUG_ENV}=1 for the traceback)"
        return error(f"{where + ': ' if where else ''}{type(exc).__name__}: {exc}{hint}")
    finally:
        _debug["on"] = False


_debug = {"on": False}
"""Whether :func:`guarded` runs with ``--debug``: :func:`error` then prints tracebacks too."""


def _trace(debug: bool) -> None:
    """With ``debug``, print the exception being handled, and what it hid with ``from None``."""
    exc = sys.exc_info()[1]
    if not debug or exc is None:
        return
    hidden = exc.__context__ if exc.__suppress_context__ else None
    if hidden is not None:
        traceback.print_exception(hidden, file=sys.stderr)
        print("\nwhich des-robot reported as:\n", file=sys.stderr)
    traceback.print_exception(exc, file=sys.stderr)


def format_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """Plain-text table with aligned columns (cells may hold several lines)."""
    cells = [[str(c) for c in headers]] + [[str(c) for c in r] for r in rows]
    widths = [max(max(len(x) for x in row[i].split("\n")) for row in cells)
              for i in range(len(headers))]
    out = []
    for n, row in enumerate(cells):
        out.append("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
        if n == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)


def error(problem: str | BaseException, code: int = EXIT_BAD_INPUT) -> int:
    """Print ``problem`` as one ``error: ...`` line on stderr and return ``code``.

    Every subcommand reports bad input this way; an error that lists several problems is
    printed on one line.
    """
    if _debug["on"]:
        _trace(True)
    text = one_line(problem) if isinstance(problem, BaseException) else problem
    print(f"error: {text}".replace("\n", " "), file=sys.stderr)
    return code


@contextmanager
def progress_bar(label: str, *, enabled: bool
                 ) -> Iterator[Callable[[float, float], None] | None]:
    """A rich progress bar, ``bar(done, total)``, on a terminal; ``None`` otherwise."""
    if not enabled:
        yield None
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn(label), BarColumn(),
                   TextColumn("{task.completed:.0f}/{task.total:.0f} s"), TimeRemainingColumn(),
                   transient=True)
    task = bar.add_task(label, total=None)

    def update(done: float, total: float) -> None:
        bar.update(task, completed=done, total=total)

    bar.start()
    try:
        yield update
    finally:
        bar.stop()


def positive(unit: str = "") -> Callable[[str], float]:
    """An argparse type: a finite number > 0 (``unit``, e.g. "seconds", names it in errors)."""
    what = f"a number of {unit}" if unit else "a number"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
        if not (value > 0 and value != float("inf")):
            raise argparse.ArgumentTypeError(f"{text!r} must be {what} > 0")
        return value

    return parse
