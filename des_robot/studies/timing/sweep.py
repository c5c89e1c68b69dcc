"""Running a grid of runs on an executor, one JSON line per finished run, resumable.

Every finished run is appended to ``results.jsonl`` at once, so an interrupted sweep loses
nothing: run the same sweep again and the runs already in the file are skipped. Runs go
through any :class:`concurrent.futures.Executor`: local processes by default, a Dask
cluster's executor (``distributed.Client(address).get_executor()``) when asked.

A sweep never mixes data. Each row carries the :func:`configuration` digest of everything
that shapes a run besides the grid point (the scenario and model files' contents, the worlds'
contents, the sensor costs and schemes, the des-robot version), and its key includes it. A
folder holding rows of another configuration is refused (``force=True`` starts it afresh). A
lock file (``.sweep.lock``, held with ``flock`` while the sweep runs) refuses a second sweep
into the same folder, and the local worker processes exit when the sweep's process dies.

A sweep stopped from outside (Ctrl-C, or the :class:`~des_robot.errors.StopSignal` that
``des-robot timing``'s signal handlers raise) ends its local worker processes at once,
dropping the runs under way, and raises :class:`SweepStopped`; every row written before
stays in the file, and the same sweep run again resumes from there.

The results file is read as a stream of lines, each at most :data:`MAX_LINE` bytes, so a
huge or endless file does not fill memory; a path that is not a regular file (a FIFO, a
device, a folder) is refused before it is opened. A damaged line (not UTF-8, not JSON, not
a row, or longer than :data:`MAX_LINE`) is skipped, and named, so its run is made again.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass
from multiprocessing.context import BaseContext
from pathlib import Path
from typing import Any

from des_robot.core.loader import regular_file
from des_robot.errors import (
    ExecutorUnavailable,
    StopSignal,
    SweepError,
    SweepRefused,
    one_line,
)
from des_robot.studies.timing.grid import Grid
from des_robot.studies.timing.runner import RunSpec, Study, load_study, run, study_world

__all__ = ["ExecutorUnavailable", "SweepError", "SweepRefused", "SweepResult", "SweepStopped",
           "configuration", "dask_executor", "iter_results", "read_results", "sweep"]

RESULTS = "results.jsonl"
LOCK = ".sweep.lock"
"""The lock file in a sweep's folder, held while a sweep writes there."""
PARENT_POLL = 0.5
"""Seconds between a local worker's checks that the sweep's process is still alive."""
DASK_TIMEOUT = 10.0
"""Seconds to wait for a Dask scheduler to answer."""
MAX_LINE = 1 << 20
"""The longest line of a results file that is read as a row (bytes; a row is a few KB)."""


class SweepStopped(SweepError):
    """A sweep stopped from outside (a signal, Ctrl-C); the rows written before are kept.

    Parameters
    ----------
    message : str
        What happened, in one line.
    reason : str
        ``"SIGINT"`` or ``"SIGTERM"`` (as a stopped run's ``end`` record says it).
    done, total : int
        Runs of the grid in the results file when the sweep stopped, and runs in the grid.
    """

    def __init__(self, message: str, *, reason: str, done: int, total: int) -> None:
        self.reason = reason
        self.total = total
        super().__init__(message, done=done)


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did: runs made now, runs found in the file, and every row of the grid."""

    ran: int
    skipped: int
    rows: list[dict[str, Any]]
    path: Path


def _regular(path: Path) -> bool:
    """Whether ``path`` exists, as a regular file (a symbolic link to one counts).

    Raises
    ------
    SweepRefused
        If it exists and is not a regular file: reading a FIFO waits for a writer for ever,
        and a device such as ``/dev/full`` or ``/dev/zero`` never ends. The kinds are named
        by the one check of every reader, :func:`~des_robot.core.loader.regular_file`.
    """
    try:
        path.stat()
    except FileNotFoundError:
        return False
    try:
        regular_file(path, "results file", error=SweepRefused)
    except SweepRefused as exc:
        raise SweepRefused(f"{exc}; a sweep keeps its results in a file it reads and appends "
                           f"to; give another --out") from None
    return True


def iter_results(path: Path, damaged: Callable[[str], None] | None = None
                 ) -> Iterator[dict[str, Any]]:
    r"""The rows of a results file, read one line at a time (at most :data:`MAX_LINE` bytes).

    A line that is not a row (not UTF-8, not JSON, not an object with a ``key``, longer
    than :data:`MAX_LINE` bytes, or cut short by an interruption) is skipped; ``damaged``,
    if given, is called with one line naming the file and the line's number and why.

    Raises
    ------
    SweepRefused
        If ``path`` exists and is not a regular file (see :func:`_regular`).

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> _ = (folder / "r.jsonl").write_bytes(b'{"key": "a"}\n\xff\xfe\n{"key"')
    >>> seen = []
    >>> [r["key"] for r in iter_results(folder / "r.jsonl", seen.append)]
    ['a']
    >>> [s.split(": ", 1)[1] for s in seen]  # doctest: +NORMALIZE_WHITESPACE
    ['line 2 skipped (not UTF-8); its run is made again',
     'line 3 skipped (not JSON; the last line, cut short); its run is made again']
    """
    if not _regular(path):
        return
    with open(path, "rb") as fh:
        number = 0
        while True:
            raw = fh.readline(MAX_LINE + 1)
            if not raw:
                return
            number += 1
            if len(raw) > MAX_LINE and not raw.endswith(b"\n"):
                why = f"longer than {MAX_LINE} bytes"
                while raw and not raw.endswith(b"\n"):  # skip the rest of it, in pieces
                    raw = fh.readline(MAX_LINE)
            else:
                row = _row(raw)
                if isinstance(row, dict):
                    yield row
                    continue
                if not raw.strip():
                    continue  # a blank line
                why = row if raw.endswith(b"\n") else f"{row}; the last line, cut short"
            if damaged is not None:
                damaged(f"{path}: line {number} skipped ({why}); its run is made again")


def _row(raw: bytes) -> dict[str, Any] | str:
    """The row a line holds, or why it holds none."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return "not UTF-8"
    try:
        row = json.loads(text)
    except json.JSONDecodeError:
        return "not JSON"
    if not (isinstance(row, dict) and "key" in row):
        return "not a row: an object with a key"
    return row


def read_results(path: Path, damaged: Callable[[str], None] | None = None
                 ) -> list[dict[str, Any]]:
    """The rows of a results file (:func:`iter_results`, as a list)."""
    return list(iter_results(path, damaged))


class _Appender:
    """Appends one JSON line per row and flushes it, after repairing a cut-short last line."""

    def __init__(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        needs_newline = False
        if _regular(path) and path.stat().st_size > 0:
            with open(path, "rb") as fh:  # the last byte only
                fh.seek(-1, os.SEEK_END)
                needs_newline = fh.read(1) != b"\n"
        self._fh = open(path, "a", encoding="utf-8")  # noqa: SIM115 - closed in close()
        if needs_newline:
            self._fh.write("\n")

    def write(self, row: dict[str, Any]) -> None:
        self._fh.write(json.dumps(row, separators=(",", ":")) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        self._fh.close()


def configuration(grid: Grid, study: Study | None = None) -> str:
    """The digest of everything that shapes the grid's runs besides each run's own key.

    That is the scenario file's and the model file's bytes, the contents of every world the
    grid runs in (its walls, obstacles and poses), the study's sensor costs and scheme
    names, and the des-robot version. Two sweeps whose digests differ may not share a
    results file.
    """
    from des_robot import __version__

    study = study or load_study(grid.scenario)
    sha = hashlib.sha256()

    def part(label: str, data: bytes) -> None:
        sha.update(f"{label}:{len(data)}:".encode())
        sha.update(data)

    part("version", __version__.encode())
    part("scenario", study.path.read_bytes())
    part("model", (study.path.parent / study.scenario.model).read_bytes())
    for name in grid.axes.get("world", [None]):
        w = study_world(study, name)
        part("world", w.name.encode())
        part("segments", w.segments.tobytes())
        part("owners", w.segment_owner.tobytes())
        part("obstacles", repr([(o.name, o.kind) for o in w.obstacles]).encode())
        part("poses", repr(sorted((k, repr(v)) for k, v in w.poses.items())).encode())
    part("costs", repr(study.costs).encode())
    part("schemes", repr(sorted(study.schemes)).encode())
    return sha.hexdigest()[:16]


def _run_key(config: str, spec: RunSpec, name: str) -> str:
    """The results key of one run: the configuration digest and the run's own key."""
    return json.dumps({"config": config, **json.loads(spec.key(name))}, sort_keys=True)


class _FolderLock:
    """An exclusive, non-blocking ``flock`` on ``folder/.sweep.lock``.

    The lock goes with the descriptor: it is released on :meth:`release`, and by the
    system when the process dies.
    """

    def __init__(self, folder: Path) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        self.path = folder / LOCK
        self._fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            import fcntl
        except ImportError:  # pragma: no cover - Windows: no lock
            return
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(self._fd, 32, 0).decode(errors="replace").strip() or "?"
            os.close(self._fd)
            raise SweepRefused(f"{folder}: another sweep (process {holder}) is writing into "
                               f"this folder; wait for it to end or give another --out"
                               ) from None
        os.ftruncate(self._fd, 0)
        os.pwrite(self._fd, f"{os.getpid()}\n".encode(), 0)

    def release(self) -> None:
        os.close(self._fd)  # closing the descriptor releases the flock


def _describe(spec: RunSpec) -> str:
    point = ", ".join(f"{k}={v}" for k, v in spec.params().items())
    return f"{point}, replication {spec.replication}"


def sweep(grid: Grid, out: str | Path, *, executor: Executor | None = None,
          workers: int | None = None, progress: Callable[[int, int], None] | None = None,
          runner: Callable[[RunSpec], dict[str, Any]] = run,
          force: bool = False, damaged: Callable[[str], None] | None = None) -> SweepResult:
    """Run every run of ``grid`` not yet in ``out/results.jsonl``, appending each as it ends.

    Parameters
    ----------
    grid : Grid
        The runs.
    out : path
        The output folder.
    executor : Executor, optional
        Where the runs go; a ``ProcessPoolExecutor(workers)`` (made and shut down here) if
        omitted.
    workers : int, optional
        Processes of that pool (default: the number of CPUs).
    progress : callable, optional
        ``progress(done, total)`` after each run, counting the runs already in the file.
    runner : callable
        The function that makes one run (picklable; the default is
        :func:`des_robot.studies.timing.runner.run`).
    force : bool
        Delete the folder's results file first (whatever configuration made it).
    damaged : callable, optional
        ``damaged(message)`` for each line of the results file that holds no row (see
        :func:`iter_results`); such lines are skipped and their runs made again.

    Raises
    ------
    SweepRefused
        Before any run, if ``out/results.jsonl`` holds rows of another configuration (see
        :func:`configuration`) and ``force`` is false, if it is not a regular file, or if
        another sweep holds the folder's lock.
    SweepError
        When a run raises: the runs not yet started are cancelled, the ones under way are
        waited for and kept, and the error names the failed run.
    SweepStopped
        When a :class:`~des_robot.errors.StopSignal` or Ctrl-C comes while runs are under
        way: the runs not started are cancelled, the local workers ended at once (the runs
        under way are dropped), and the rows written so far stay in the file.
    """
    folder = Path(out)
    lock = _FolderLock(folder)
    try:
        return _sweep(grid, folder, executor, workers, progress, runner, force, damaged)
    finally:
        lock.release()


def _sweep(grid: Grid, folder: Path, executor: Executor | None, workers: int | None,
           progress: Callable[[int, int], None] | None,
           runner: Callable[[RunSpec], dict[str, Any]], force: bool,
           damaged: Callable[[str], None] | None) -> SweepResult:
    path = folder / RESULTS
    study = load_study(grid.scenario)
    name = study.scenario.name
    config = configuration(grid, study)
    if force and _regular(path):
        path.unlink()
    specs = grid.specs()
    wanted = {_run_key(config, s, name): s for s in specs}
    have: dict[str, dict[str, Any]] = {}
    foreign: set[str] = set()
    for r in iter_results(path, damaged):  # streamed: only this grid's rows are kept
        if r.get("config") != config:
            foreign.add(str(r.get("config")))
        elif r["key"] in wanted:
            have[r["key"]] = r
    if foreign:
        raise SweepRefused(
            f"{folder}: holds results of another configuration (digest {min(foreign)}, now "
            f"{config}: the scenario, model or world files, or the des-robot version, "
            f"differ); give another --out, or --force to start afresh")
    todo = [s for k, s in wanted.items() if k not in have]
    total, done = len(wanted), len(have)
    if progress is not None:
        progress(done, total)
    ran = 0
    failure: tuple[RunSpec, BaseException] | None = None
    if todo:
        appender = _Appender(path)
        pending: dict[Future[dict[str, Any]], RunSpec] = {}
        try:
            with _executor(executor, workers, len(todo)) as ex:
                pending.update({ex.submit(runner, s): s for s in todo})
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        spec = pending.pop(fut)
                        if fut.cancelled():
                            continue
                        exc = fut.exception()
                        if exc is not None:
                            if failure is None:
                                failure = (spec, exc)
                                for other in pending:  # the ones not started yet
                                    other.cancel()
                            continue
                        row = {**fut.result(), "key": _run_key(config, spec, name),
                               "config": config}
                        appender.write(row)
                        have[row["key"]] = row
                        ran += 1
                        done += 1
                        if progress is not None:
                            progress(done, total)
        except (StopSignal, KeyboardInterrupt) as stopped:
            for fut in pending:  # a given executor's too (the local pool is ended)
                fut.cancel()
            reason = stopped.reason if isinstance(stopped, StopSignal) else "SIGINT"
            # the stop may land between a row's write and its count: count what the file holds
            appender.close()
            done = len({r["key"] for r in iter_results(path)
                        if r.get("config") == config and r["key"] in wanted})
            raise SweepStopped(f"sweep stopped by {reason} after {done} of {total} runs",
                               reason=reason, done=done, total=total) from None
        finally:
            appender.close()
    if failure is not None:
        spec, exc = failure
        raise SweepError(f"run {_describe(spec)} failed: {type(exc).__name__}: {one_line(exc)}",
                         spec=spec, done=done)
    rows = [have[k] for k in wanted if k in have]
    return SweepResult(ran, total - ran, rows, path)


THREAD_LIMITS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
"""Variables that keep each worker's numeric libraries to one thread (as Dask's nanny does)."""


@contextmanager
def _single_threaded_children() -> Iterator[None]:
    """Set :data:`THREAD_LIMITS` to 1 (unless the user set them) for processes started now.

    numpy's BLAS otherwise starts a thread per core in every worker, and workers on all
    cores then fight over them (a sweep on 2 cores ran 1.2 times as fast as on one instead
    of 1.9 times).
    """
    added = [k for k in THREAD_LIMITS if k not in os.environ]
    for k in added:
        os.environ[k] = "1"
    try:
        yield
    finally:
        for k in added:
            os.environ.pop(k, None)


@contextmanager
def _executor(given: Executor | None, workers: int | None, jobs: int) -> Iterator[Executor]:
    if given is not None:
        yield given
        return
    n = max(1, min(workers or os.cpu_count() or 1, jobs))
    # workers forked from a fresh server process that loaded numpy with the thread limits
    # (forking this process would copy its BLAS threads, and threads of its own, e.g. Dask's)
    # and the compiled sonar and contact kernels
    context: BaseContext
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        multiprocessing.set_forkserver_preload(["des_robot.studies.timing.runner",
                                                "des_robot.geometry._preload"])
    else:  # pragma: no cover - Windows
        context = multiprocessing.get_context("spawn")
    with _single_threaded_children():
        ex = ProcessPoolExecutor(n, mp_context=context, initializer=_watch_parent,
                                 initargs=(os.getpid(),))
        try:
            yield ex
        except BaseException:
            _end_workers(ex)
            raise
        ex.shutdown(wait=True)


def _end_workers(ex: ProcessPoolExecutor) -> None:
    """End a local pool's worker processes now, dropping the runs under way.

    ``shutdown(cancel_futures=True)`` cancels only the runs not started; the pool's exit
    (and the interpreter's, which joins it) would still wait for the runs under way, up to a
    run's length. SIGTERM ends them at once: a worker takes no handler of its own for it.
    The workers are found with :func:`multiprocessing.active_children` (public API; the pool's
    workers are this process's only children while a sweep runs), not the pool's own
    attributes. ``shutdown(wait=True)`` then joins the pool's thread, which sees its workers
    gone: the interpreter's exit would otherwise race with that thread closing its wake-up
    pipe (Python 3.11 printed "Bad file descriptor" at exit).
    """
    workers = multiprocessing.active_children()
    for proc in workers:
        if proc.is_alive():
            proc.terminate()
    for proc in workers:
        proc.join(timeout=2.0)
    ex.shutdown(wait=True, cancel_futures=True)


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists (a zombie counts until its parent reaps it)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - exists, owned by another user
        return True
    return True


def _watch_parent(pid: int) -> None:
    """In a local worker: ignore Ctrl-C, and exit at once when process ``pid`` is gone.

    Ctrl-C at a terminal goes to every process of the foreground group; the sweep's process
    (``pid``) decides what a stop does, and ends its workers, so a worker must not turn it
    into a failed run of its own. A worker of a ``ProcessPoolExecutor`` waits on its task
    queue, whose pipe it holds both ends of, so it would never learn that the sweep died;
    this daemon thread checks every
    :data:`PARENT_POLL` seconds instead.
    """

    def watch() -> None:
        while _alive(pid) and os.getppid() != 1:
            time.sleep(PARENT_POLL)
        os._exit(1)

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=watch, name="des-robot-parent-watch", daemon=True).start()


@contextmanager
def dask_executor(address: str, *, timeout: float | None = None) -> Iterator[Executor]:
    """The executor of the Dask scheduler at ``address`` (imported lazily), closed after.

    Raises
    ------
    ExecutorUnavailable
        If dask's ``distributed`` package is missing or no scheduler answers at ``address``.
    """
    try:
        from distributed import Client
    except ImportError:
        raise ExecutorUnavailable("--dask needs the 'distributed' package; install it with "
                                  "pip install 'des-robot[dask]'") from None
    try:
        client = Client(address, timeout=DASK_TIMEOUT if timeout is None else timeout)
    except Exception as exc:  # OSError, TimeoutError, ValueError for a malformed address
        text = one_line(exc) or type(exc).__name__
        raise ExecutorUnavailable(f"no Dask scheduler answers at {address!r}: {text}") from None
    try:
        yield client.get_executor()
    finally:
        client.close()
