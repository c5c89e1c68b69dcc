"""The signals that stop a live process, taken from its first moments on.

A launcher forwards Ctrl-C as SIGUSR2 and SIGTERM as SIGUSR1 (``mpirun`` passes those on to
every rank); a process may also get SIGINT or SIGTERM itself. Each is turned into a reason
(``"SIGINT"``, ``"SIGTERM"``) handed to the current ``stop`` callback, or kept in
:data:`PENDING` until one is set: a signal that comes while the process is still loading
the model is not lost, and does not kill it before it can write its part.
"""

from __future__ import annotations

import signal
from collections.abc import Callable
from typing import Any

__all__ = ["PENDING", "install", "on_stop", "restore"]

PENDING: list[str] = []
"""The reasons received so far, oldest first."""

_NAMES = {signal.SIGTERM: "SIGTERM", signal.SIGUSR1: "SIGTERM", signal.SIGINT: "SIGINT",
          signal.SIGUSR2: "SIGINT"}
_callback: list[Callable[[str], None]] = []


def _handler(sig: int, _frame: Any) -> None:
    reason = _NAMES[signal.Signals(sig)]
    PENDING.append(reason)
    for cb in _callback:
        cb(reason)


def install() -> dict[int, Any]:
    """Take SIGTERM, SIGINT, SIGUSR1 and SIGUSR2 from now on; return the former handlers."""
    return {sig: signal.signal(sig, _handler) for sig in _NAMES}


def restore(former: dict[int, Any]) -> None:
    """Give the signals back to the handlers :func:`install` returned."""
    for sig, handler in former.items():
        signal.signal(sig, handler)


def on_stop(callback: Callable[[str], None]) -> None:
    """Call ``callback(reason)`` on each later signal (replacing an earlier callback)."""
    _callback[:] = [callback]
