"""Loading model and scenario files by path, with clear errors instead of tracebacks.

Every user file des-robot reads (a model, a scenario, a world, a specification, a trace) is
first passed to :func:`regular_file`, which refuses what is not a regular file (a FIFO would
block the read for ever, a device would be read for ever). Importing a model or scenario
file runs the user's code; :func:`load_watch` stops it, naming the file and line where it
is, when it has not returned after :data:`LOAD_LIMIT` seconds (``DES_ROBOT_LOAD_LIMIT``).
"""

from __future__ import annotations

import importlib.util
import itertools
import math
import os
import signal
import stat
import sys
import threading
import traceback
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import FrameType, ModuleType

from des_robot.core.check import Check, valid
from des_robot.core.model import Model, collect
from des_robot.errors import DesRobotError, ModelLoadError, StopSignal, one_line

__all__ = ["LOAD_FLOOR", "LOAD_LIMIT", "LOAD_LIMIT_ENV", "LoadTimeout", "checks_in",
           "load_checks", "load_file", "load_limit", "load_model", "load_watch",
           "loads_limited", "regular_file"]

_COUNTER = itertools.count()

LOAD_LIMIT = 60.0
"""Wall-clock seconds that importing a model or scenario file (or calling its scenario
function) may take before :func:`load_watch` stops it."""

LOAD_FLOOR = 5.0
"""The least a command's ``--wall-limit`` leaves its loads (:func:`loads_limited`)."""

LOAD_LIMIT_ENV = "DES_ROBOT_LOAD_LIMIT"
"""Environment variable that sets the load limit in seconds (``0`` or ``off``: no watch)."""

_RETRY = 1.0
"""Seconds between two further stops of a load whose code swallowed the first one."""

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISSOCK, "a socket"))


def regular_file(path: str | Path, what: str = "file", *,
                 error: type[Exception] = ModelLoadError) -> Path:
    """``path`` as a :class:`~pathlib.Path`, once it is known to name a regular file.

    The one check every reader of a user's file makes before opening it: a FIFO would
    block the reading for ever and a device (``/dev/zero``) would be read for ever.

    Parameters
    ----------
    path : str or Path
        The file (a symbolic link to a regular file is one).
    what : str
        What the file should be, for the message (``"trace file"``).
    error : exception class
        What to raise (the caller's own error class, so its callers catch what they did).

    Returns
    -------
    Path

    Raises
    ------
    ModelLoadError
        (or ``error``) naming the path: no such file, a folder, a FIFO, a device, a socket.

    Examples
    --------
    >>> regular_file("models/labmate.py").name
    'labmate.py'
    >>> regular_file("/dev/null", "trace file")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    des_robot.errors.ModelLoadError: /dev/null: a character device, not a trace file ...
    """
    p = Path(path)
    try:
        mode = p.stat().st_mode
    except FileNotFoundError:
        raise error(f"{p}: no such {what}") from None
    except OSError as exc:
        raise error(f"{p}: cannot be read: {exc.strerror or exc}") from None
    if stat.S_ISREG(mode):
        return p
    kind = next((name for test, name in _KINDS if test(mode)), "not a regular file")
    raise error(f"{p}: {kind}, not a {what} (des-robot reads regular files only)")


def load_limit() -> float | None:
    """The load limit in seconds: :data:`LOAD_LIMIT`, or what ``DES_ROBOT_LOAD_LIMIT`` says.

    ``None`` when the variable is ``0`` or ``off`` (no watch).

    Raises
    ------
    ModelLoadError
        If the variable is set to something else than a positive number, 0 or off.
    """
    text = os.environ.get(LOAD_LIMIT_ENV, "").strip()
    if not text:
        return LOAD_LIMIT
    if text.lower() in ("0", "off"):
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (value > 0 and math.isfinite(value)):
        raise ModelLoadError(f"{LOAD_LIMIT_ENV}={text!r} must be a number of seconds > 0, "
                             f"or 0 or off (no load watch)")
    return value


_LIMITS: list[tuple[float, str]] = []
"""Limits set by :func:`loads_limited` (innermost last), with the option that set each."""


@contextmanager
def loads_limited(seconds: float | None, option: str = "--wall-limit") -> Iterator[None]:
    """Let the loads of the block take at most ``seconds`` (a command's ``--wall-limit``).

    The load watch then stops a load at the smaller of this (but at least
    :data:`LOAD_FLOOR` s) and :func:`load_limit`, and its message names ``option``. ``None``
    leaves the limit as it is. The floor keeps a small limit meant for the run (a test of
    the run's own watch, ``--wall-limit 1e-4``) from stopping a load that is only slow:
    importing numpy, shapely and the model takes about a second.

    Parameters
    ----------
    seconds : float or None
        The wall-clock limit of the whole command, which its loading is part of.
    option : str
        The option that gave it, for the message.

    Examples
    --------
    >>> with loads_limited(12.0):
    ...     _limit_and_source()[0]
    12.0
    >>> with loads_limited(1e-4):
    ...     _limit_and_source()[0] == LOAD_FLOOR
    True
    >>> _limit_and_source()[0] == load_limit()
    True
    """
    if seconds is None:
        yield
        return
    _LIMITS.append((max(float(seconds), LOAD_FLOOR), option))
    try:
        yield
    finally:
        _LIMITS.pop()


def _limit_and_source() -> tuple[float | None, str, str | None]:
    """The load limit now, what set it (for the watch's message) and the option, if one."""
    limit = load_limit()
    source = (f"the load watch; {LOAD_LIMIT_ENV}=SECONDS sets the limit, 0 turns it off")
    if _LIMITS and (limit is None or _LIMITS[-1][0] < limit):
        limit, option = _LIMITS[-1]
        return limit, f"{option}; loading gets at least {LOAD_FLOOR:g} s", option
    return limit, source, None


class LoadTimeout(ModelLoadError):
    """The load watch stopped a load.

    ``option`` is the command's option whose limit it was (``--wall-limit``), or ``None``
    for the load watch's own limit.
    """

    def __init__(self, message: str, option: str | None = None) -> None:
        super().__init__(message)
        self.option = option


class _LoadStuck(BaseException):
    """Raised by the load watch's handler (so that the user's ``except Exception`` passes it)."""


def _where(frame: FrameType | None, path: Path) -> str:
    """``file:line`` of ``path``'s last frame on the stack that ends at ``frame``.

    The innermost user frame is added when it is in another file (a module the file imports).
    """
    stack = traceback.extract_stack(frame) if frame is not None else []
    resolved = path.resolve()
    mine = [f for f in stack if Path(f.filename).resolve() == resolved]
    here = f"{path}:{mine[-1].lineno}" if mine else f"{path}:?"
    package = Path(__file__).resolve().parent.parent
    libs = {Path(d).resolve() for d in (sys.prefix, sys.base_prefix, sys.exec_prefix)}
    user = [f for f in stack if not f.filename.startswith("<")
            and not any(d in Path(f.filename).resolve().parents for d in (package, *libs))]
    if user and Path(user[-1].filename).resolve() != resolved:
        return f"{here} (in {user[-1].filename}:{user[-1].lineno})"
    return here


@contextmanager
def load_watch(path: str | Path, what: str = "loading") -> Iterator[None]:
    """Stop the block, naming ``path``'s line it is at, once it has run :func:`load_limit` s.

    The block runs a user's file (its import, its scenario function); one that loops for
    ever would hang ``check``, ``render``, ``run`` with nothing said. When the limit is
    reached, the code is interrupted where it is (a ``SIGALRM`` handler, which Python runs
    in the main thread between two bytecodes, gets that frame) and :class:`ModelLoadError`
    is raised: ``"{path}:{line}: still {what} after 60 s ..."``. Code that swallows the
    stop is stopped again every second.

    The watch is armed only in the main thread of a POSIX process, and only when nothing
    else uses ``SIGALRM`` (no handler of another's, no timer pending: a run's or a live
    client's watch, or an enclosing load's, covers the block then); elsewhere (worker
    threads, Windows) the block runs unwatched. It is disarmed, and the previous handler
    put back, before the block's exit goes on.

    Raises
    ------
    ModelLoadError
        When the limit is reached, or ``DES_ROBOT_LOAD_LIMIT`` is not a number.
    """
    limit, source, option = _limit_and_source()
    if (limit is None or threading.current_thread() is not threading.main_thread()
            or not hasattr(signal, "setitimer")
            or signal.getsignal(signal.SIGALRM) is not signal.SIG_DFL
            or signal.getitimer(signal.ITIMER_REAL)[0] > 0):
        yield
        return
    p = Path(path)

    def stuck(_signum: int, frame: FrameType | None) -> None:
        raise _LoadStuck(f"{_where(frame, p)}: still {what} after {limit:g} s (stopped by "
                         f"{source})")

    previous = signal.signal(signal.SIGALRM, stuck)
    try:  # the timer is armed inside: a limit that has passed by the next bytecode is caught
        signal.setitimer(signal.ITIMER_REAL, limit, _RETRY)
        yield
    except _LoadStuck as exc:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        raise LoadTimeout(str(exc), option) from None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def load_file(path: str | Path) -> ModuleType:
    """Import a Python file by path as a fresh module.

    Raises
    ------
    ModelLoadError
        If the file is missing, is not a regular file (:func:`regular_file`), is not
        Python, has a syntax error, raises on import or is still importing after the load
        limit (:func:`load_watch`); the message names the file and line.
    """
    p = Path(path)
    if p.is_dir() or (p.exists() and p.suffix != ".py"):
        raise ModelLoadError(f"{p}: not a Python model file (expected a .py file)")
    regular_file(p)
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
    with load_watch(p):
        try:
            spec.loader.exec_module(module)
        except (KeyboardInterrupt, StopSignal, _LoadStuck):  # Ctrl-C, a stop, the watch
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


def checks_in(module: ModuleType, path: str | Path, more: Sequence[Check] = ()) -> list[Check]:
    """Every check a loaded file (``module``, from ``path``) declares: see :func:`load_checks`.

    ``more`` are checks the caller found in the file by itself (the checks of its timed
    specs, which this layer does not know); they count against "nothing to check".
    """
    models, loose, checks = collect(vars(module))
    out: list[Check] = []
    for m in models:
        out += m.all_checks()
    out += [valid(x) for x in loose]
    out += checks
    out += more
    if not out:
        raise ModelLoadError(f"{path}: nothing to check (no Model, Automaton, DecisionTable, "
                             f"Check or TimedSpec at module level)")
    return out
