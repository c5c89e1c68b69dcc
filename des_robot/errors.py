"""Exceptions raised by des-robot: one base class, model errors that list every problem."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

__all__ = [
    "CheckFailed",
    "DeclarationError",
    "DesRobotError",
    "GenFormatError",
    "InvalidModel",
    "ModelLoadError",
    "RunStopped",
    "SimulationError",
    "StopSignal",
    "SupervisoryError",
    "SweepRefused",
    "named",
    "one_line",
    "one_of",
    "writing",
]


def one_of(what: str, value: object, allowed: Iterable[object], *,
           alternative: str | None = None) -> str:
    """The one message for a value outside the values it may take.

    Every "must be one of" of the package is worded here, so that there is one wording:
    ``"{what} {value!r} must be one of [...]"``, the allowed values in the order given (sort
    them first if their order means nothing). A long value is cut to 60 characters.

    Parameters
    ----------
    what : str
        What the value is, as the user would name it (``"stale"``, ``"--format"``,
        ``"logical sensor"``); put any subject before it (``"client 'nav': logical sensor"``).
    value : object
        The value given.
    allowed : iterable
        The values it may take.
    alternative : str, optional
        What else it may be that is not a value (``"a callable"``), said after the list.

    Returns
    -------
    str
        The message, one line, for a ``ValueError`` or a list of problems.

    Examples
    --------
    >>> one_of("stale", "drop", ("keep", "clear"))
    "stale 'drop' must be one of ['keep', 'clear']"
    >>> one_of("fusion", "avg", ["max", "min"], alternative="a callable")
    "fusion 'avg' must be one of ['max', 'min'] or a callable"
    """
    shown = repr(value)
    if len(shown) > 60:
        shown = shown[:57] + "..."
    tail = f" or {alternative}" if alternative else ""
    return f"{what} {shown} must be one of {list(allowed)!r}{tail}"


def one_line(exc: BaseException) -> str:
    r"""Any exception's message on one line, for command-line messages and records.

    A des-robot error renders itself (:meth:`DesRobotError.one_line`: an error that lists
    several problems puts them on one line); any other exception gives its text. Line
    breaks become spaces.

    Examples
    --------
    >>> one_line(ValueError("two\nlines"))
    'two lines'
    >>> one_line(InvalidModel(["a", "b"], subject="m"))
    "invalid model in 'm': a; b"
    """
    text = exc.one_line() if isinstance(exc, DesRobotError) else str(exc)
    return text.replace("\n", " ")


def named(exc: OSError, path: str | Path | None) -> OSError:
    """``exc`` naming ``path`` when it names no file; returned, to be raised.

    A write that fails on a full disk raises ``OSError: No space left on device`` naming no
    file (the file was opened long before); the command line's one line needs the name.

    Examples
    --------
    >>> str(named(OSError(28, "No space left on device"), "out/trace.jsonl"))
    "[Errno 28] No space left on device: 'out/trace.jsonl'"
    """
    if exc.filename is None and path is not None:
        exc.filename = str(path)
    return exc


@contextmanager
def writing(path: str | Path) -> Iterator[None]:
    """Let an OSError raised in the block name ``path`` (see :func:`named`).

    Examples
    --------
    >>> try:
    ...     with writing("out/summary.json"):
    ...         raise OSError(28, "No space left on device")
    ... except OSError as exc:
    ...     print(exc.filename)
    out/summary.json
    """
    try:
        yield
    except OSError as exc:
        raise named(exc, path) from None


class DesRobotError(Exception):
    """Base class of every error des-robot raises on purpose."""

    def one_line(self) -> str:
        """The message on one line (line breaks become spaces), for command-line messages."""
        return str(self).replace("\n", " ")


class _ProblemList(DesRobotError):
    """An error that carries a list of problems and prints them all."""

    heading = "problems"

    def __init__(self, problems: Iterable[str], *, subject: str = "") -> None:
        self.problems: list[str] = list(problems)
        """Every problem found, one readable sentence each."""
        self.subject = subject
        """Name of the object the problems belong to (may be empty)."""
        where = f" in {subject!r}" if subject else ""
        if len(self.problems) == 1:
            message = f"{self.heading}{where}: {self.problems[0]}"
        else:
            lines = "\n".join(f"  - {p}" for p in self.problems)
            message = f"{len(self.problems)} {self.heading}{where}:\n{lines}"
        super().__init__(message)

    def one_line(self) -> str:
        """All problems on one line, for command-line messages."""
        where = f" in {self.subject!r}" if self.subject else ""
        return f"{self.heading}{where}: " + "; ".join(self.problems)


class DeclarationError(_ProblemList, ValueError):
    """A declaration that cannot be a model (undeclared names, two initial states, ...).

    Also a ``ValueError``. Its message lists every problem, one a line; :meth:`one_line`
    puts them on one line for the command line.

    Parameters
    ----------
    problems : iterable of str
        Every problem found, one readable sentence each (kept in ``problems``).
    subject : str, optional
        The name of the object the problems belong to (kept in ``subject``).

    Examples
    --------
    >>> err = DeclarationError(["no initial state", "event 'go' is declared twice"],
    ...                        subject="door")
    >>> print(err)
    2 invalid declaration in 'door':
      - no initial state
      - event 'go' is declared twice
    >>> err.problems[0], err.subject
    ('no initial state', 'door')
    """

    heading = "invalid declaration"


class InvalidModel(_ProblemList):
    """A model that builds but breaks one or more validation rules.

    Parameters
    ----------
    problems : iterable of str
        Every problem found, one readable sentence each (kept in ``problems``).
    subject : str, optional
        The name of the object the problems belong to (kept in ``subject``).

    Examples
    --------
    >>> InvalidModel(["[trap] States with no way out: ['B']"], subject="a").one_line()
    "invalid model in 'a': [trap] States with no way out: ['B']"
    """

    heading = "invalid model"


class CheckFailed(DesRobotError, AssertionError):
    """A declared property check failed; ``witness`` holds the counterexample path.

    Also an ``AssertionError``, so that pytest reports it as a failed test.

    Parameters
    ----------
    message : str
        What failed and why.
    witness : object, optional
        The counterexample (kept in ``witness``).
    """

    def __init__(self, message: str, *, witness: object = None) -> None:
        self.witness = witness
        """The counterexample (a :class:`~des_robot.analysis.queries.Path` or ``None``)."""
        super().__init__(message)


class ModelLoadError(DesRobotError):
    """A model or scenario file could not be loaded (missing, syntax error, nothing in it)."""


class SimulationError(DesRobotError):
    """A simulation run could not go on; carries the simulated time ``t`` when known.

    Parameters
    ----------
    message : str
        What happened.
    t : float, optional
        The simulated time at which the run stopped (kept in ``t``).
    """

    def __init__(self, message: str, *, t: float | None = None) -> None:
        self.t = t
        """Simulated time at which the run stopped, or ``None``."""
        super().__init__(message)


class InvalidWorld(_ProblemList, ValueError):
    """A world (file or objects) that breaks one or more rules; ``problems`` lists them all.

    Also a ``ValueError``.

    Parameters
    ----------
    problems : iterable of str
        Every problem found, one readable sentence each (kept in ``problems``).
    subject : str, optional
        The name of the object the problems belong to (kept in ``subject``).
    """

    heading = "invalid world"


class SweepError(DesRobotError):
    """A run of a sweep failed; the runs finished before are kept in the results file."""

    def __init__(self, message: str, *, spec: Any = None, done: int = 0) -> None:
        self.spec = spec
        """The run that failed (a :class:`~des_robot.studies.timing.runner.RunSpec`)."""
        self.done = done
        """Runs of the grid in the results file when the sweep stopped."""
        super().__init__(message)


class SweepRefused(DesRobotError):
    """A sweep's output folder cannot be used (another configuration's rows, another sweep).

    Raised before any run: nothing was run and nothing in the folder changed.
    """


class ExecutorUnavailable(SweepError):
    """The executor asked for cannot be had (dask missing, no scheduler at the address)."""


class InfeasibleRequest(DesRobotError, ValueError):
    """A tolerance or deadline that no considered strategy can meet.

    ``best`` holds the best achievable plan: for a tolerance request the plan with the
    smallest tolerance (whatever its time), for a deadline request a single reading (the
    fastest plan there is).
    """

    def __init__(self, message: str, *, best: Any = None) -> None:
        self.best = best
        """The best achievable plan (a :class:`~des_robot.analysis.tolerance.Plan`), or
        ``None``."""
        super().__init__(message)


class RunStopped(SimulationError):
    """A run stopped from outside its events; its trace ends with an ``end`` record.

    The public error a :class:`StopSignal` becomes when the run's driver has caught it.

    Parameters
    ----------
    message : str
        What happened, in one line.
    reason : str
        One of :data:`des_robot.runtime.watchdog.REASONS` (``"watchdog"``, ``"stall"``,
        ``"wall-limit"``, ``"SIGINT"``, ``"SIGTERM"``).
    client : str, optional
        The client that kept the run where it was, when one is known.
    t : float, optional
        The simulated time at which the run stopped.
    """

    def __init__(self, message: str, *, reason: str, client: str | None = None,
                 t: float | None = None) -> None:
        self.reason = reason
        """Why the run was stopped."""
        self.client = client
        """The client that kept the run where it was, when one is known."""
        super().__init__(message, t=t)


class StopSignal(BaseException):
    """The signal that stops a run, raised inside the simulation loop; not an error.

    The run's driver (:meth:`~des_robot.runtime.system.Simulation.run`) catches it, writes
    the ``end`` record and raises the public error :class:`RunStopped` in its place: callers
    catch that one. Only what runs outside a run (the command line before and after it, the
    model loader) sees this signal itself.

    It derives from ``BaseException``, as ``KeyboardInterrupt`` does, so that a client's
    ``except Exception`` does not swallow it. SimPy re-raises a failed process's exception
    as a copy made from its ``args``, so every attribute is one of them.

    Parameters
    ----------
    reason : str
        One of :data:`des_robot.runtime.watchdog.REASONS`.
    message : str
        What happened, in one line.
    client : str, optional
        The client that kept the run where it was, when one is known.
    """

    def __init__(self, reason: str, message: str, client: str | None = None) -> None:
        super().__init__(reason, message, client)
        self.reason = reason
        self.message = message
        self.client = client

    def __str__(self) -> str:
        return self.message


class SupervisoryError(DesRobotError, ValueError):
    """Automata that cannot be composed, compared or synthesised together.

    For example two automata that disagree on an event's controllability, or a
    specification over an event its plant lacks; the message names the automata and events.
    """


class GenFormatError(SupervisoryError):
    """A libFAUDES ``.gen`` text that cannot be read; the message names the file and line."""
