"""One request in one short simulation: the unit of experiment 4's sweeps and of the tests."""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from des_robot.core.model import Model
from des_robot.core.sensors import ClientKind
from des_robot.experiments.build import build_simulation
from des_robot.experiments.recipes import ClientRecipe, Frame, collision_avoidance
from des_robot.experiments.resolve import resolved_run
from des_robot.geometry import Pose, World
from des_robot.runtime.options import RunOptions
from des_robot.runtime.params import Timing
from des_robot.runtime.system import ClientProcess
from des_robot.studies.requests.client import request_client
from des_robot.studies.requests.rig import Rig
from des_robot.studies.requests.spec import Request

__all__ = ["Trial", "run_request"]


@dataclass(frozen=True)
class Trial:
    """What one request did: its ``measure`` (or ``request_failed``) record and the trace."""

    record: dict[str, Any] | None
    """The ``measure`` record, or ``None`` if the request failed."""
    failure: str | None
    """The failure's reason, or ``None``."""
    cause: str | None
    """Why it failed: ``"infeasible"`` (no plan), ``"lost"``, ``"fault"``, ``"no echo"``."""
    records: list[dict[str, Any]]
    """Every trace record of the run."""
    retries: int
    """How often the request started again."""


def run_request(model: Model, world: World, start: Pose, request: Request, *, seed: int = 0,
                avoidance: bool | ClientRecipe = True, priority: int = 3,
                until: float = 120.0,
                timing: Mapping[str, Any] | None = None, noise: Sequence[Any] = (),
                table: str = "table1") -> Trial:
    """Run ``request`` once from ``start`` (with collision avoidance unless ``avoidance=False``).

    The run ends when the request has been answered (or has failed), or at ``until``.
    Collision avoidance is ``avoidance`` when it is a recipe (experiment 4 passes its own,
    with the tuned figures of ``sim/tuned.py``); with ``True`` it is the stock
    ``collision_avoidance(table=table)``: the table as written, read as the model's
    reaction declares (the LABMATE's Table 1 mirrored, turning away from the close side).
    """
    def make(frame: Frame) -> ClientProcess:
        # unchecked, unlike the ``requests`` recipe: an infeasible request is an outcome here
        return functools.partial(request_client, requests=(request,), rig=Rig.of(frame),
                                 on_done=frame.report_goal)

    recipes = [ClientRecipe("ls-request", ClientKind.GENERAL_CONTROLLER, make, priority)]
    if isinstance(avoidance, ClientRecipe):
        recipes.insert(0, avoidance)
    elif avoidance:
        recipes.insert(0, collision_avoidance(table=table))
    run = resolved_run(model, world, start, recipes,
                       timing=Timing.for_robot(model.robot, **dict(timing or {})), seed=seed,
                       options=RunOptions(noise=noise, record_scans=False), until=until)
    sim = build_simulation(run)
    sim.run(until)
    records = sim.trace.records
    measured = next((r for r in records if r["kind"] == "measure"), None)
    failed = next((r for r in records if r["kind"] == "request_failed"), None)
    retries = sum(1 for r in records if r["kind"] == "request_retry")
    reason = failed["reason"] if failed is not None else (
        None if measured is not None else f"no answer within {until:g} s")
    cause = failed["cause"] if failed is not None else (None if measured is not None
                                                        else "timeout")
    return Trial(measured, reason, cause, records, retries)
