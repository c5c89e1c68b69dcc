"""Running a grid of runs on an executor, one JSON line per finished run, resumable.

Every finished run is appended to ``results.jsonl`` at once, so an interrupted sweep loses
nothing: run the same sweep again and the runs already in the file are skipped. Runs go
through any :class:`concurrent.futures.Executor`: local processes by default, a Dask
cluster's executor (``distributed.Client(address).get_executor()``) when asked.
"""

from __future__ import annotations

import json
import multiprocessing
import os
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass
from multiprocessing.context import BaseContext
from pathlib import Path
from typing import Any

from des_robot.errors import ExecutorUnavailable, SweepError
from des_robot.experiments.timing.grid import Grid
from des_robot.experiments.timing.runner import RunSpec, load_study, run

__all__ = ["ExecutorUnavailable", "SweepError", "SweepResult", "dask_executor", "read_results",
           "sweep"]

RESULTS = "results.jsonl"
DASK_TIMEOUT = 10.0
"""Seconds to wait for a Dask scheduler to answer."""


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did: runs made now, runs found in the file, and every row of the grid."""

    ran: int
    skipped: int
    rows: list[dict[str, Any]]
    path: Path


def read_results(path: Path) -> list[dict[str, Any]]:
    """The rows of a results file; a line cut short by an interruption is ignored."""
    if not path.exists():
        return []
    rows = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(row, dict) and "key" in row:
                rows.append(row)
    return rows


class _Appender:
    """Appends one JSON line per row and flushes it, after repairing a cut-short last line."""

    def __init__(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        needs_newline = path.exists() and path.stat().st_size > 0 and \
            path.read_bytes()[-1:] != b"\n"
        self._fh = open(path, "a", encoding="utf-8")  # noqa: SIM115 - closed in close()
        if needs_newline:
            self._fh.write("\n")

    def write(self, row: dict[str, Any]) -> None:
        self._fh.write(json.dumps(row, separators=(",", ":")) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        self._fh.close()


def _describe(spec: RunSpec) -> str:
    point = ", ".join(f"{k}={v}" for k, v in spec.params().items())
    return f"{point}, replication {spec.replication}"


def sweep(grid: Grid, out: str | Path, *, executor: Executor | None = None,
          workers: int | None = None, progress: Callable[[int, int], None] | None = None,
          runner: Callable[[RunSpec], dict[str, Any]] = run) -> SweepResult:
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
        :func:`des_robot.experiments.timing.runner.run`).

    Raises
    ------
    SweepError
        When a run raises: the runs not yet started are cancelled, the ones under way are
        waited for and kept, and the error names the failed run.
    """
    path = Path(out) / RESULTS
    name = load_study(grid.scenario).scenario.name
    specs = grid.specs()
    wanted = {s.key(name): s for s in specs}
    have = {r["key"]: r for r in read_results(path) if r["key"] in wanted}
    todo = [s for k, s in wanted.items() if k not in have]
    total, done = len(wanted), len(have)
    if progress is not None:
        progress(done, total)
    ran = 0
    failure: tuple[RunSpec, BaseException] | None = None
    if todo:
        appender = _Appender(path)
        try:
            with _executor(executor, workers, len(todo)) as ex:
                pending: dict[Future[dict[str, Any]], RunSpec] = {
                    ex.submit(runner, s): s for s in todo}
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
                        row = fut.result()
                        appender.write(row)
                        have[row["key"]] = row
                        ran += 1
                        done += 1
                        if progress is not None:
                            progress(done, total)
        finally:
            appender.close()
    if failure is not None:
        spec, exc = failure
        text = str(exc).replace("\n", " ")
        raise SweepError(f"run {_describe(spec)} failed: {type(exc).__name__}: {text}",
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
        multiprocessing.set_forkserver_preload(["des_robot.experiments.timing.runner",
                                                "des_robot.geometry._preload"])
    else:  # pragma: no cover - Windows
        context = multiprocessing.get_context("spawn")
    with _single_threaded_children():
        ex = ProcessPoolExecutor(n, mp_context=context)
        try:
            yield ex
        except BaseException:
            ex.shutdown(wait=False, cancel_futures=True)
            raise
        ex.shutdown(wait=True)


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
        text = str(exc).replace("\n", " ") or type(exc).__name__
        raise ExecutorUnavailable(f"no Dask scheduler answers at {address!r}: {text}") from None
    try:
        yield client.get_executor()
    finally:
        client.close()
