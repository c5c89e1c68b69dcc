"""Starting a live run: ``mpirun`` for the user, local worker processes, or one rank's part.

``des-robot live SCENARIO.py`` run by hand starts the processes itself: with ``--transport
mpi`` one ``mpirun`` of ``2 + clients`` ranks (as root with ``--allow-run-as-root``, always
with ``--oversubscribe`` and ``--enable-recovery``, so that a client process that dies
does not take the job down), each rank running the same command; with ``--transport
local`` as many worker processes talking over Unix datagram sockets. Run under an
``mpirun`` the user started (several hosts), the command is one rank's part.

The launcher starts its processes in a session of their own and forwards Ctrl-C and
SIGTERM as SIGUSR2 and SIGUSR1 (``mpirun`` forwards those to every rank, where SIGINT and
SIGTERM would make it kill them at once): every rank stops its loop, rank 0 writes the
``end`` record and the outputs, and the launcher waits for them all, killing (SIGKILL) any
left after :data:`GRACE` seconds, so no process is left behind. A stop that comes before
rank 0 has given the start (``ranks.json``), while the launcher loads the scenario or the
processes are still starting, ends them at once and the launcher writes the outputs
itself: the ``start`` record and the ``end`` at 0 (:func:`stop_before_start`). If rank 0
dies without writing its outputs, the launcher says so in one line: the trace streamed
until then is kept.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from des_robot.errors import DesRobotError
from des_robot.live import signals
from des_robot.live.outcome import LiveOutcome
from des_robot.live.roles import LiveOptions, Setup, run_rank, stopped_before_start
from des_robot.live.transport import (
    LocalTransport,
    MpiTransport,
    mpi_available,
    under_mpirun,
)

__all__ = ["EXIT", "GRACE", "launch", "mpirun_command", "report", "run_here",
           "stop_before_start"]

GRACE = 15.0
"""Wall seconds the launcher waits for its processes after asking them to stop."""

EXIT = {"until": 0, "goal": 0, "SIGTERM": 143, "SIGINT": 130, "client-failed": 1,
        "robot-lost": 1, "behind": 1, "error": 1}
"""Exit code of a live run by how it ended."""


class LaunchError(DesRobotError):
    """The live run cannot be started as asked (MPI missing, say): exit 2."""


def mpirun_command(size: int, argv: Sequence[str]) -> list[str]:
    """The ``mpirun`` command line that runs ``argv`` on ``size`` ranks."""
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        raise LaunchError("--transport mpi: Open MPI's mpirun is not on PATH (install "
                          "Debian's openmpi-bin, e.g. with `make setup` as root); or use "
                          "--transport local")
    why = mpi_available()
    if why is not None:
        raise LaunchError(f"--transport mpi: {why}; install the live extra (pip install "
                          f"'des-robot[live]', done by `make setup`), or use --transport local")
    cmd = [mpirun]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    return [*cmd, "--oversubscribe", "--enable-recovery", "-n", str(size), *argv]


def _worker_argv(opts: LiveOptions, transport: str) -> list[str]:
    argv = [sys.executable, "-m", "des_robot.cli", "live", opts.scenario,
            "--transport", transport, "--speed", repr(opts.speed), "--out", opts.out,
            "--silence", repr(opts.silence), "--slack", repr(opts.slack), "--launched"]
    if opts.until is not None:
        argv += ["--until", repr(opts.until)]
    if opts.on_client_error is not None:
        argv += ["--on-client-error", opts.on_client_error]
    if opts.seed is not None:
        argv += ["--seed", str(opts.seed)]
    if opts.world is not None:
        argv += ["--world", opts.world]
    if not opts.view:
        argv.append("--no-view")
    return argv


def stop_before_start(setup: Setup, opts: LiveOptions, reason: str) -> int:
    """Write the outputs of a run stopped before its start; the exit code of ``reason``."""
    return report(stopped_before_start(setup, opts, reason), opts)


def launch(opts: LiveOptions, setup: Setup) -> int:
    """Start the run's processes, wait for them, and return the exit code.

    The code is rank 0's, read from the ``summary.json`` it wrote (``mpirun`` with
    ``--enable-recovery`` does not pass a rank's exit code on), else the process's own.
    """
    size = len(setup.names)
    began = time.time()
    ranks = Path(opts.out) / "ranks.json"

    def started() -> bool:  # rank 0 has given the start
        return ranks.exists() and ranks.stat().st_mtime >= began

    got: list[str] = []
    procs: list[subprocess.Popen[Any]] = []
    mpi = opts.transport == "mpi"

    def end_early() -> None:  # nothing ran yet: end the processes now, write the outputs here
        for p in procs:
            if p.poll() is None:  # mpirun ends its ranks on SIGTERM (not on SIGKILL)
                p.terminate() if mpi else p.kill()

    def forward(sig: int, _frame: Any) -> None:
        name = "SIGINT" if sig == signal.SIGINT else "SIGTERM"
        if got:  # a second signal: stop waiting
            for p in procs:
                if p.poll() is None:
                    p.kill()
            return
        got.append(name)
        if not started():
            end_early()
            return
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGUSR2 if name == "SIGINT" else signal.SIGUSR1)

    # taken before any process starts: a stop from here on is forwarded or ends them
    old = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    summary = Path(opts.out) / "summary.json"

    def written() -> bool:  # rank 0 has written its outputs: the run is over
        return summary.exists() and summary.stat().st_mtime >= began

    folder = None
    try:
        if signals.PENDING:  # a stop while the scenario was loaded
            got.append(signals.PENDING[0])
        if got:
            pass
        elif mpi:
            procs.append(subprocess.Popen(mpirun_command(size, _worker_argv(opts, "mpi")),
                                          start_new_session=True))
        else:
            folder = tempfile.mkdtemp(prefix="des-live-")
            base = _worker_argv(opts, "local")
            for r in range(size):
                if got:  # stopped while they start
                    break
                procs.append(subprocess.Popen([*base, "--rank", str(r), "--size", str(size),
                                               "--sockets", folder], start_new_session=True))
        if got:
            end_early()
        code = _wait(procs, got, written) if procs else 0
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)
    if got:
        if not written() and not started():
            return stop_before_start(setup, opts, got[0])
        return EXIT[got[0]]
    if written():
        try:
            stopped = json.loads(summary.read_text(encoding="utf-8")).get("stopped")
        except ValueError:
            return code or 1
        return EXIT.get(stopped or "until", 1)
    # rank 0 wrote no outputs: the run failed
    how = f"with signal {code - 128}" if code > 128 else f"with exit code {code}"
    kept = ("the trace streamed until then is in " + str(Path(opts.out) / "trace.jsonl")
            if (Path(opts.out) / "trace.jsonl").exists() else "it wrote no trace")
    # exit code 2: the rank printed its own one `error:` line (bad input, a full disk), so
    # this is a note beside it; a crash or a signal printed nothing, so this is the error
    lead = "note" if code == 2 else "error"
    print(f"{lead}: live run: the server process (rank 0) ended {how} before writing its "
          f"outputs; {kept}", file=sys.stderr)
    return 1


def _wait(procs: list[subprocess.Popen[Any]], got: list[str],
          written: Callable[[], bool]) -> int:
    """Wait for the processes; from the end of the run on, at most GRACE s more.

    The run is over when rank 0 has exited (local workers), has written its summary (a
    rank stuck where no signal reaches it, SIGSTOP say, would keep ``mpirun`` waiting),
    or a stop was asked for. Then whatever is left is ended: ``mpirun`` with SIGTERM (it
    kills its ranks) and SIGKILL 5 s later, local workers with SIGKILL.
    """
    first = procs[0]
    deadline: float | None = None
    while True:
        if deadline is None and (first.poll() is not None or got or written()):
            deadline = time.monotonic() + GRACE
        if all(p.poll() is not None for p in procs):
            break
        if deadline is not None and time.monotonic() > deadline:
            if len(procs) == 1:  # mpirun
                first.terminate()
                with contextlib.suppress(subprocess.TimeoutExpired):
                    first.wait(5.0)
            for p in procs:
                if p.poll() is None:
                    p.kill()
            for p in procs:
                p.wait()
            break
        time.sleep(0.05)
    return int(first.returncode or 0) if first.returncode is None or \
        first.returncode >= 0 else 128 - first.returncode


def run_here(opts: LiveOptions, *, rank: int | None = None, size: int | None = None,
             sockets: str | None = None) -> int:
    """Run the rank of this process (a local worker, or a rank under ``mpirun``)."""
    if rank is not None:
        assert size is not None
        assert sockets is not None
        _watch_parent()
        transport: Any = LocalTransport(sockets, rank, size)
        if not transport.ready(60.0):
            raise LaunchError("the other local worker processes did not start within 60 s")
    else:
        transport = MpiTransport()
    wall = time.perf_counter()
    try:
        result = run_rank(transport, opts)
    finally:
        if rank is not None:
            transport.close()
    if result is None:
        return 0
    return report(replace(result, wall=round(time.perf_counter() - wall, 3)), opts)


def report(result: LiveOutcome, opts: LiveOptions) -> int:
    """Write the outputs of rank 0's ``result``, say what the run did; the exit code."""
    from des_robot.live.outputs import write_outputs

    summary = write_outputs(result, Path(opts.out), view=opts.view)
    reason = result.reason
    print(f"{summary['scenario']} live over {opts.transport} ({summary['live']['ranks']} "
          f"processes, speed {opts.speed:g}): {summary['simulated_time']:.1f} s, distance "
          f"{summary['distance']:.2f} m, {summary['selections']} selections, "
          f"{summary['collisions']} collisions"
          + ("" if reason in ("until", "goal") else f", stopped ({reason})"))
    print(f"outputs in {opts.out}/: trace.jsonl server.log summary.json trajectory.png "
          f"trajectory.svg{' view.html' if opts.view else ''}")
    if result.message:
        print(f"error: {result.message}", file=sys.stderr)
    return EXIT.get(reason, 1)


def _watch_parent() -> None:
    """Stop this local worker cleanly (SIGUSR1 to itself) if its launcher goes away."""
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os.kill(os.getpid(), signal.SIGUSR1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def options(**kw: Any) -> LiveOptions:
    """:class:`LiveOptions` from keyword arguments (``None`` values dropped)."""
    return replace(LiveOptions(kw.pop("scenario"), kw.pop("out")),
                   **{k: v for k, v in kw.items() if v is not None})


def is_rank() -> bool:
    """Whether this process is a rank under ``mpirun`` (rather than the launcher)."""
    return under_mpirun()
