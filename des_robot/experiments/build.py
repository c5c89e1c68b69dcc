"""The one simulation builder: a model, a world, a start and client recipes, made a run.

Scenarios (:func:`des_robot.experiments.scenario.prepare`), the timing study's runs
(:func:`des_robot.experiments.timing.runner.build`) and the logical-sensor requests
(:func:`des_robot.experiments.requests.trial.run_request`) all build their simulation here,
so every run is wired the same way: the process network of :class:`Simulation`, the sonar
kernel loaded before the clock starts, then each recipe's client connected in order.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from des_robot.core.model import Model
from des_robot.experiments.recipes import ClientRecipe, Frame
from des_robot.geometry import Pose, World
from des_robot.runtime.faults import FaultOptions
from des_robot.runtime.params import Timing
from des_robot.runtime.server import PriorityFunction
from des_robot.runtime.system import ClientDef, Simulation

__all__ = ["build_simulation"]


def build_simulation(model: Model, world: World, start: Pose,
                     clients: Iterable[ClientRecipe], *,
                     goal: tuple[float, float] | None = None, timing: Timing | None = None,
                     seed: int = 0, trace: Any = None, noise: Sequence[Any] = (),
                     stale: str = "keep", hold: str = "motion", record_scans: bool = True,
                     priorities: Mapping[str, PriorityFunction] | None = None,
                     faults: FaultOptions | None = None,
                     env: Any = None) -> Simulation:
    """Build (not run) the simulation of ``model`` in ``world`` with the recipes' clients.

    Parameters
    ----------
    model : Model
        The robot model.
    world : World
        Where it runs.
    start : Pose
        Where it starts (the caller has checked that the pose is free).
    clients : iterable of ClientRecipe
        The clients, connected in this order.
    goal : (x, y), optional
        For clients that need one (the goal-directed client).
    timing : Timing, optional
        Time constants (the model's robot's if omitted, :meth:`Timing.for_robot`).
    seed, trace, noise, stale, hold, record_scans, priorities, faults, env
        As for :class:`~des_robot.runtime.system.Simulation` (``env``: a fleet's shared
        environment).

    Returns
    -------
    Simulation
        Ready to :meth:`~des_robot.runtime.system.Simulation.run`.
    """
    sim = Simulation(model, world, start, [], timing=timing or Timing.for_robot(model.robot),
                     seed=seed, trace=trace, priorities=priorities, noise=noise,
                     record_scans=record_scans, stale=stale, faults=faults,
                     hold=hold, env=env)
    # load (or, on a machine's first run, compile) the sonar kernel now: a one-time cost of
    # the set-up, not of the run (des_robot.geometry.sonar.cone_jit)
    sim.ring.ranges(world, start)
    if sim.noise:
        sim.ring.scan(world, start)
    frame = Frame(model, world, goal, sim)
    for recipe in clients:
        sim.add_client(ClientDef(recipe.spec(model), recipe.make(frame), recipe.decision_time))
    return sim
