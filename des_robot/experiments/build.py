"""The one simulation builder: a resolved run (or one robot of it) made a Simulation.

Scenarios (:func:`prepare`), fleets, the timing study's runs
and the logical-sensor requests all build their simulation here, from a
:class:`~des_robot.experiments.resolve.Resolved` run, so every run is wired the same way: the
process network of :class:`Simulation`, the sonar kernel loaded before the clock starts, then
each recipe's client connected in order, made from the same narrow :class:`Frame` that a live
run's client process builds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from des_robot.experiments.recipes import Frame
from des_robot.experiments.resolve import Overrides, Resolved, ResolvedRobot, RunView, resolve
from des_robot.experiments.scenario import Scenario, naming
from des_robot.runtime.system import ClientDef, Simulation

__all__ = ["Prepared", "build_simulation", "frame_of", "prepare"]


def build_simulation(run: Resolved, robot: ResolvedRobot | None = None, *, trace: Any = None,
                     env: Any = None) -> Simulation:
    """Build (not run) the simulation of one robot of a resolved run, with its clients.

    Parameters
    ----------
    run : Resolved
        The resolved run (:func:`~des_robot.experiments.resolve.resolve`).
    robot : ResolvedRobot, optional
        Which of its robots (default: the one robot of a single run).
    trace : Trace, optional
        Where records go (a fresh in-memory trace if omitted).
    env : simpy.Environment, optional
        A fleet's shared environment.

    Returns
    -------
    Simulation
        Ready to :meth:`~des_robot.runtime.system.Simulation.run`.
    """
    r = run.robot if robot is None else robot
    sim = Simulation(r.model, run.world, r.start, timing=r.timing, seed=r.seed,
                     options=r.options, trace=trace, env=env)
    sim.plant.warm(r.start)
    frame = frame_of(sim, r.goal)
    for recipe in r.clients:
        sim.add_client(ClientDef(recipe.spec(r.model), recipe.make(frame), recipe.decision_time))
    if robot is None and run.world.movers:  # a single run with movers: a fleet of one
        from des_robot.runtime.fleet import with_movers
        sim.movers = with_movers(sim, scripts=run.scenario.scripts)
    elif robot is None and run.scenario.scripts:
        raise ValueError(f"the scenario has {len(run.scenario.scripts)} mover script(s) but "
                         f"world {run.world.name!r} has no movers")
    return sim


def frame_of(sim: Simulation, goal: tuple[float, float] | None = None) -> Frame:
    """The frame a recipe builds its client from, in a simulation (with its ground truth)."""
    return Frame(sim.model, sim.world, goal, sim.timing, sim.ring, sim.schedule, sim.seed,
                 report_goal=sim.goal_reached, pose_at_time=sim.driver.pose_at_time)


@dataclass(frozen=True)
class Prepared(RunView):
    """A scenario made concrete: the resolved run and its built simulation (not run).

    ``scenario``, ``model``, ``world``, ``start``, ``goal``, ``timing`` and ``options`` read
    the run (:class:`~des_robot.experiments.resolve.RunView`).
    """

    run: Resolved
    sim: Simulation


def prepare(sc: Scenario, *, world: str | None = None, seed: int | None = None,
            trace: Any = None, timing: Mapping[str, Any] | None = None,
            supervisors: Sequence[str] | None = None) -> Prepared:
    """Resolve a single-robot scenario and build its simulation (not run).

    ``world``, ``seed``, ``timing`` and ``supervisors`` are as for
    :func:`~des_robot.experiments.resolve.resolve` (the command line's overrides).

    Parameters
    ----------
    sc : Scenario
        The scenario, as :func:`~des_robot.experiments.scenario.load_scenario` returns it.
    world : str, optional
        A world name or file instead of the scenario's.
    seed : int, optional
        The run's seed instead of the scenario's.
    trace : Trace, optional
        Where the run's records go (:class:`~des_robot.trace.records.Trace`); by default
        a trace kept in memory.
    timing : mapping, optional
        Overrides of :class:`~des_robot.runtime.params.Timing` on top of the scenario's.
    supervisors : sequence of str, optional
        Names of the model's supervisors to enforce instead of the scenario's own.

    Returns
    -------
    Prepared
        The resolved run and its simulation; run it with ``prepared.sim.run(until)``.

    Raises
    ------
    ModelLoadError
        If the model file cannot be loaded (naming the model file and line), or if the
        scenario cannot be made a run: an unknown world, a pose outside free space, a
        client that cannot be built; the message names the scenario file.
    """
    run = resolve(sc, Overrides(world=world, timing=timing or {}, supervisors=supervisors),
                  seed=seed)
    with naming(sc):
        sim = build_simulation(run, trace=trace)
    return Prepared(run, sim)
