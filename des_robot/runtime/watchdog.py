"""Runs that cannot hang unnoticed: the stop signal, the wall-clock watch and signal handlers.

A run can stop for reasons outside its own events:

- ``"watchdog"``: a client keeps simulated time where it is, resumed again and again at one
  instant (it yields ``timeout(0)`` for ever, say). Each client's guard counts the events
  that resume it without the clock moving; past ``FaultOptions.watchdog_events`` the run
  stops, naming the client (:func:`des_robot.runtime.guard.guard`).
- ``"stall"``: simulated time has not moved for ``stall`` wall-clock seconds. A client that
  never yields (``while True: pass``) cannot be seen by any SimPy event, since no event is
  processed any more; :func:`wall_clock` arms an interval timer (``SIGALRM``) whose handler
  runs in the main thread between two bytecodes, looks at the simulated clock and, when it
  has not moved, stops the run, naming the client whose code is on the stack.
- ``"wall-limit"``: the run has taken more than its wall-clock allowance.
- ``"SIGINT"``, ``"SIGTERM"``: the process was asked to stop (:func:`stop_on_signals`).

All of them raise the internal :class:`~des_robot.errors.StopSignal` inside the simulation
loop; :meth:`Simulation.run` turns it into an ``end`` record that gives the reason and the
public error :class:`~des_robot.errors.RunStopped` for the caller.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

import simpy

from des_robot.errors import StopSignal

__all__ = ["REASONS", "StopSignal", "stop_on_signals", "wall_clock"]

REASONS = ("watchdog", "stall", "wall-limit", "SIGINT", "SIGTERM")
"""Why a run can be stopped from outside its events (the ``reason`` of its ``end`` record)."""

TICK = 0.25
"""Wall-clock seconds between two looks of :func:`wall_clock` at the simulated clock."""

MIN_TICK = 0.001
"""The shortest period of the watch's timer (s): a smaller ``--wall-limit`` or ``--stall``
is judged at the first look, a millisecond in."""


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextmanager
def wall_clock(env: simpy.Environment, *, limit: float | None = None,
               stall: float | None = None,
               locate: Callable[[FrameType | None], tuple[str | None, str]] | None = None
               ) -> Iterator[None]:
    """Watch a run's wall-clock time while the block runs.

    Parameters
    ----------
    env : simpy.Environment
        The run's environment (its ``now`` is watched).
    limit : float, optional
        Wall-clock seconds after which the run is stopped (``"wall-limit"``).
    stall : float, optional
        Wall-clock seconds without simulated time advancing after which the run is stopped
        (``"stall"``).
    locate : callable, optional
        ``locate(frame) -> (client, where)``: the client whose code the interrupted frame
        belongs to (or ``None``) and a ``file:line`` of it, for the message.

    Notes
    -----
    The watch is an interval timer (``signal.setitimer(ITIMER_REAL)``) and a ``SIGALRM``
    handler, so it works only in the main thread of a process on a POSIX system; elsewhere
    the block runs unwatched. The previous handler and timer are restored on exit.
    """
    if (limit is None and stall is None) or not _main_thread() \
            or not hasattr(signal, "setitimer"):
        yield
        return
    for name, value in (("wall limit", limit), ("stall", stall)):
        if value is not None and not (value > 0 and math.isfinite(value)):
            raise ValueError(f"{name} must be a positive number of seconds, got {value!r}")
    started = time.monotonic()
    seen = [env.now, started]  # the simulated time last seen, and since when
    fired = [False]

    def disarm() -> None:
        # fire once: disarm before anything else, so that no tick lands while the handler
        # looks for the client or while the stopped run unwinds and writes its outputs (a
        # tiny period used to raise again and again)
        fired[0] = True
        signal.setitimer(signal.ITIMER_REAL, 0.0)

    def look(_signum: int, frame: FrameType | None) -> None:
        if fired[0]:
            return
        now = time.monotonic()
        if limit is not None and now - started >= limit:
            disarm()
            raise StopSignal("wall-limit", f"wall-clock limit of {limit:g} s reached")
        if env.now != seen[0]:
            seen[0], seen[1] = env.now, now
        elif stall is not None and now - seen[1] >= stall:
            disarm()
            client, where = locate(frame) if locate is not None else (None, "?")
            who = f"client {client!r}" if client is not None else "the run"
            raise StopSignal("stall", f"{who} kept simulated time at t={env.now:.3f} s for "
                                   f"{stall:g} s of wall-clock time ({where})", client)

    previous = signal.signal(signal.SIGALRM, look)
    # look every TICK s, or sooner for a shorter limit, but not more often than MIN_TICK:
    # a timer of a microsecond would spend the run in its handler
    tick = max(MIN_TICK, min(TICK, *(v for v in (limit, stall) if v is not None)))
    signal.setitimer(signal.ITIMER_REAL, tick, tick)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


@contextmanager
def stop_on_signals() -> Iterator[dict[str, Any]]:
    """Turn SIGINT and SIGTERM into one :class:`~des_robot.errors.StopSignal` while it runs.

    Yields a dict whose ``"signal"`` entry names the signal once one has come. A second
    signal while the run is being stopped (the trace closed, the summary written) is
    ignored, so the files are finished. Outside the main thread the block runs as is.
    """
    state: dict[str, Any] = {"signal": None}
    if not _main_thread():
        yield state
        return

    def stop(signum: int, _frame: FrameType | None) -> None:
        if state["signal"] is not None:
            return
        name = signal.Signals(signum).name
        state["signal"] = name
        raise StopSignal(name, f"stopped by {name}")

    previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield state
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
