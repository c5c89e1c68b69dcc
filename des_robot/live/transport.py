"""How the processes of a live run reach each other: MPI, or Unix datagram sockets.

A transport numbers the processes 0..size-1 (ranks: 0 the server with its controller, 1 the
robot, 2.. the clients) and moves picklable objects between them. Sending never blocks
for long; receiving is a non-blocking :meth:`Transport.poll` and a :meth:`Transport.wait`
for at most a timeout, which the real-time loop (:mod:`des_robot.live.clock`) calls
between events.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import pickle
import select
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

__all__ = ["LocalTransport", "MpiTransport", "Transport", "mpi_available", "under_mpirun"]

MPI_POLL = 0.0005
"""Seconds between two looks at MPI's queue while waiting (MPI has no blocking wait with a
timeout that does not spin a core)."""

DATAGRAM = 32 * 1024
"""Bytes of the largest datagram :class:`LocalTransport` sends whole (bigger ones go in
pieces: a Unix datagram socket refuses more than its send buffer)."""
_FRAGMENT = "__piece__"

_MPI_VARS = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS")


def under_mpirun() -> bool:
    """Whether this process was started by ``mpirun`` (Open MPI, MPICH or a PMIx launcher)."""
    return any(v in os.environ for v in _MPI_VARS)


def mpi_available() -> str | None:
    """``None`` when mpi4py loads an MPI library; else why not (one line).

    Under ``mpirun`` it is tried here; elsewhere in a child process, since loading MPI
    would make this process an MPI singleton, whose environment the ``mpirun`` it starts
    would inherit.
    """
    if importlib.util.find_spec("mpi4py") is None:
        return "mpi4py is not installed"
    if under_mpirun():
        try:
            from mpi4py import MPI  # noqa: F401
        except ImportError as exc:
            return f"mpi4py cannot load an MPI library ({exc})"
        return None
    run = subprocess.run([sys.executable, "-c", "from mpi4py import MPI"],
                         capture_output=True, text=True, check=False)
    if run.returncode != 0:
        last = (run.stderr.strip().splitlines() or ["?"])[-1]
        return f"mpi4py cannot load an MPI library ({last})"
    return None


class Transport:
    """Ranks and picklable messages between them (see the module's docstring)."""

    rank: int
    size: int

    def send(self, dest: int, obj: Any) -> bool:
        """Send ``obj`` to rank ``dest``; ``False`` if it cannot be reached (it died)."""
        raise NotImplementedError

    def poll(self) -> list[tuple[int, Any]]:
        """Every message that has arrived, as ``(source rank, object)``, oldest first."""
        raise NotImplementedError

    def wait(self, timeout: float) -> None:
        """Return when a message may have arrived, or after ``timeout`` seconds."""
        raise NotImplementedError

    def close(self) -> None:
        """Release the transport's resources."""


class MpiTransport(Transport):
    """MPI's ``COMM_WORLD`` through mpi4py, with pickled messages (``isend``/``recv``)."""

    def __init__(self) -> None:
        from mpi4py import MPI

        self._mpi = MPI
        self.comm = MPI.COMM_WORLD
        self.rank = self.comm.Get_rank()
        self.size = self.comm.Get_size()
        self._requests: list[Any] = []
        self._status = MPI.Status()

    def send(self, dest: int, obj: Any) -> bool:
        """Send without waiting; completed requests are freed on later calls."""
        self._requests.append(self.comm.isend(obj, dest=dest))
        if len(self._requests) > 64:
            self._requests = [r for r in self._requests if not r.Test()]
        return True

    def poll(self) -> list[tuple[int, Any]]:
        """Everything in MPI's queue now."""
        out = []
        comm, st, any_source = self.comm, self._status, self._mpi.ANY_SOURCE
        while comm.Iprobe(source=any_source, status=st):
            src = st.Get_source()
            out.append((src, comm.recv(source=src)))
        return out

    def wait(self, timeout: float) -> None:
        """Sleep up to ``timeout`` seconds, at most :data:`MPI_POLL`, or until a message."""
        deadline = time.monotonic() + max(0.0, timeout)
        while not self.comm.Iprobe(source=self._mpi.ANY_SOURCE):
            left = deadline - time.monotonic()
            if left <= 0:
                return
            time.sleep(min(MPI_POLL, left))


class LocalTransport(Transport):
    """Unix datagram sockets in one folder, one per rank: for one host without MPI.

    Datagrams on a Unix socket are reliable and ordered; a send to a rank whose socket is
    gone (the process died) returns ``False``.
    """

    def __init__(self, folder: str | Path, rank: int, size: int) -> None:
        self.folder = Path(folder)
        self.rank, self.size = rank, size
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        path = self._path(rank)
        with contextlib.suppress(FileNotFoundError):
            path.unlink()
        self.sock.bind(str(path))
        self.sock.setblocking(False)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
        self._frag = 0
        self._pieces: dict[tuple[int, int], list[bytes]] = {}

    def _path(self, rank: int) -> Path:
        return self.folder / f"rank{rank}.sock"

    def send(self, dest: int, obj: Any) -> bool:
        """Send ``obj`` in one datagram, or in pieces of :data:`DATAGRAM` bytes."""
        data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        if len(data) <= DATAGRAM:
            return self._send(dest, data)
        self._frag += 1
        n = -(-len(data) // DATAGRAM)
        for i in range(n):
            piece = pickle.dumps((_FRAGMENT, self._frag, i, n,
                                  data[i * DATAGRAM:(i + 1) * DATAGRAM]))
            if not self._send(dest, piece):
                return False
        return True

    def _send(self, dest: int, data: bytes) -> bool:
        """Send one datagram; wait up to a second when the receiver's buffer is full."""
        deadline = time.monotonic() + 1.0
        while True:
            try:
                self.sock.sendto(data, str(self._path(dest)))
                return True
            except (FileNotFoundError, ConnectionRefusedError):
                return False
            except BlockingIOError:
                if time.monotonic() > deadline:
                    return False
                time.sleep(0.001)

    def poll(self) -> list[tuple[int, Any]]:
        """Every datagram waiting in the socket."""
        out: list[tuple[int, Any]] = []
        while True:
            try:
                data, addr = self.sock.recvfrom(1 << 20)
            except BlockingIOError:
                return out
            src = int(Path(addr).stem[4:]) if addr else -1
            obj = pickle.loads(data)
            if type(obj) is tuple and len(obj) == 5 and obj[0] == _FRAGMENT:
                _, ident, i, n, piece = obj
                parts = self._pieces.setdefault((src, ident), [b""] * n)
                parts[i] = piece
                if all(parts):
                    del self._pieces[(src, ident)]
                    out.append((src, pickle.loads(b"".join(parts))))
                continue
            out.append((src, obj))

    def wait(self, timeout: float) -> None:
        """``select`` on the socket: wakes as soon as a datagram arrives."""
        select.select([self.sock], [], [], max(0.0, timeout))

    def ready(self, timeout: float) -> bool:
        """Wait until every rank's socket exists (they start at about the same time)."""
        deadline = time.monotonic() + timeout
        while not all(self._path(r).exists() for r in range(self.size)):
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)
        return True

    def close(self) -> None:
        """Close and remove this rank's socket."""
        self.sock.close()
        with contextlib.suppress(FileNotFoundError):
            self._path(self.rank).unlink()
