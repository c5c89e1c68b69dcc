"""The one guard of client code: it starts a client's process and names the user's file:line.

The simulator and a live client's process both start and drive client generators through
:func:`start_client` and :func:`guard`, so a client that raises, yields something that is not
an event, or keeps simulated time where it is gets the same message in both, naming the
client and the line of the user's own code (as SimPy's ``_describe_frame`` does).
"""

from __future__ import annotations

import functools
import inspect
import traceback
from collections.abc import Callable, Generator
from pathlib import Path
from typing import Any, cast

import simpy

from des_robot.errors import one_line

__all__ = ["ClientFailure", "definition", "guard", "start_client", "user_frame",
           "user_of", "user_summary"]

_PACKAGE = str(Path(__file__).resolve().parent.parent)
_CLIENT_CODE = str(Path(__file__).resolve().parent / "clients.py")

ClientFailure = Callable[[str, str], None]
"""``fail(error, message)``: what a guard does with a client that failed (``error`` is the
exception's class name, or ``"watchdog"``, or ``"TypeError"`` for a bad yield). It may raise
(the simulator stops the run) or return (the client is cut off and the guard ends)."""


def definition(func: Any) -> str:
    """``file:line`` where a function is defined (through partials)."""
    while isinstance(func, functools.partial):
        func = func.func
    code = getattr(func, "__code__", None)
    return f"{code.co_filename}:{code.co_firstlineno}" if code is not None else repr(func)


def user_frame(exc: BaseException) -> str:
    """``file:line`` of the innermost frame of the client's own code."""
    pick = user_summary(exc)
    return f"{pick.filename}:{pick.lineno}" if pick is not None else "?"


def user_summary(exc: BaseException, *, fallback: bool = True
                 ) -> traceback.FrameSummary | None:
    """The innermost frame outside SimPy and des_robot, else (with ``fallback``) the last."""
    return user_of(traceback.extract_tb(exc.__traceback__), fallback=fallback)


def user_of(frames: traceback.StackSummary, *, fallback: bool = True
            ) -> traceback.FrameSummary | None:
    """Of ``frames``, the innermost outside SimPy and des_robot (else, the last)."""
    pick = None
    for f in frames:
        path = str(Path(f.filename).resolve())
        if "simpy" in Path(path).parts:
            continue
        if path.startswith(_PACKAGE) and path != _CLIENT_CODE:
            continue
        pick = f
    if pick is None and frames and fallback:
        pick = frames[-1]
    return pick


def raised(name: str, exc: BaseException) -> str:
    """The message for client ``name`` that raised ``exc``, naming the user's line."""
    return (f"client {name!r} raised {type(exc).__name__}: {one_line(exc)} "
            f"({user_frame(exc)})")


def start_client(name: str, process: Callable[[Any], Any], ctx: Any, fail: ClientFailure
                 ) -> Generator[simpy.Event, Any, None] | None:
    """Call a client's process function on its context; the generator, or ``None`` if it failed.

    A process function that raises, or that is not a generator function, is reported to
    ``fail`` naming the user's line.
    """
    try:
        gen = process(ctx)
    except Exception as exc:
        fail(type(exc).__name__, raised(name, exc))
        return None
    if not inspect.isgenerator(gen):
        fail("TypeError", f"client {name!r}: its process function must be a generator "
                          f"function that yields SimPy events, but it returned {gen!r} "
                          f"({definition(process)})")
        return None
    return cast("Generator[simpy.Event, Any, None]", gen)


def guard(env: simpy.Environment, name: str, gen: Generator[simpy.Event, Any, None],
          fail: ClientFailure, *, watchdog_events: int | None = None,
          hung: type[BaseException] | None = None) -> Generator[simpy.Event, Any, None]:
    """Drive a client's generator, naming the client and its line when it misbehaves.

    It is also the watchdog of the client: resumed ``watchdog_events`` times in a row at one
    instant, the client is reported as ``"watchdog"``. ``hung`` is the exception a live
    process raises into a client that ran too long without yielding (also ``"watchdog"``).
    """
    value: Any = None
    error: BaseException | None = None
    last, same = -1.0, 0
    while True:
        try:
            event = gen.send(value) if error is None else gen.throw(error)
        except StopIteration:
            return
        except Exception as exc:
            if hung is not None and isinstance(exc, hung):
                fail("watchdog", f"client {name!r} raised watchdog: {exc}")
            else:
                fail(type(exc).__name__, raised(name, exc))
            return
        if not isinstance(event, simpy.Event):
            frame = gen.gi_frame
            where = f"{frame.f_code.co_filename}:{frame.f_lineno}" if frame else "?"
            fail("TypeError", f"client {name!r} yielded {event!r}, which is not a SimPy "
                              f"event ({where})")
            return
        error = None
        try:
            value = yield event
        except GeneratorExit:
            gen.close()
            raise
        except BaseException as exc:  # a failed event or an interrupt: hand it on
            error = exc
        if watchdog_events is None:
            continue
        if env.now != last:
            last, same = env.now, 0
        else:
            same += 1
            if same >= watchdog_events:
                frame = getattr(gen, "gi_frame", None)
                where = f"{frame.f_code.co_filename}:{frame.f_lineno}" if frame else "?"
                gen.close()
                fail("watchdog", f"watchdog: client {name!r} was resumed {watchdog_events} "
                                 f"times at t={env.now:.3f} s without simulated time "
                                 f"advancing ({where})")
                return
