"""Scenario glue: a request client recipe, and the run report comparing errors with promises."""

from __future__ import annotations

import functools
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from des_robot.core.sensors import ClientKind
from des_robot.errors import one_of
from des_robot.experiments.recipes import ClientRecipe
from des_robot.studies.requests.client import request_client
from des_robot.studies.requests.results import promise_markdown, promise_rows, promise_summary
from des_robot.studies.requests.rig import Rig
from des_robot.studies.requests.spec import Request, check_request

__all__ = ["request_report", "requests"]


def _check(requests: Sequence[Request], frame: Any, rig: Rig) -> None:
    names = frame.model.sensors
    for req in requests:
        if isinstance(req.sensor, str) and req.sensor not in names:
            raise ValueError(one_of(f"{req.describe()}: logical sensor", req.sensor,
                                    sorted(names)))
        if isinstance(req.sensor, int) and req.sensor >= rig.ring.n:
            raise ValueError(f"{req.describe()}: transducer {req.sensor} is not on the ring "
                             f"(0..{rig.ring.n - 1})")
        check_request(rig.params, req, n_sensors=rig.ring.n)


def requests(reqs: Sequence[Request], *, name: str = "ls-request", priority: int = 3,
             decision_time: float | None = None, pause: float = 0.5,
             slack: float = 0.005, end_run: bool = False) -> ClientRecipe:
    """A client that carries out logical-sensor requests one after another.

    Every request is checked when the scenario is prepared: an unknown sensor, a tolerance
    below the physical limit or a deadline shorter than one measurement is refused then,
    with the planner's :class:`~des_robot.analysis.tolerance.InfeasibleRequest` naming the limit.

    Parameters
    ----------
    reqs : sequence of Request
        The requests, in order.
    name : str
        The client's name.
    priority : int
        Its priority (1..10, 1 highest); below collision avoidance's 1 by default.
    decision_time : float, optional
        Its t_d (default: the run's).
    pause : float
        Seconds between two requests.
    slack : float
        Allowance (m) when deciding that two readings see the same point.
    end_run : bool
        End the run (as its goal) once every request is answered or has failed.
    """
    reqs = tuple(reqs)
    for r in reqs:
        if not isinstance(r, Request):
            raise TypeError(f"client {name!r}: requests must be Request objects, got {r!r}")

    def make(frame: Any) -> Any:
        rig = Rig.of(frame, decision_time=decision_time, slack=slack)
        _check(reqs, frame, rig)
        done = frame.report_goal if end_run else None
        return functools.partial(request_client, requests=reqs, rig=rig, pause=pause,
                                 on_done=done)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority, decision_time)


def request_report(prepared: Any, out: Path) -> list[Path]:
    """Write ``requests.json`` and ``requests.md``: each answer's true error against its promise."""
    records = prepared.sim.trace.records
    rows = promise_rows(records)
    summary = promise_summary(rows)
    js = out / "requests.json"
    js.write_text(json.dumps({"summary": summary, "requests": rows}, indent=2) + "\n",
                  encoding="utf-8")
    md = out / "requests.md"
    md.write_text(promise_markdown(rows, summary), encoding="utf-8")
    return [js, md]
