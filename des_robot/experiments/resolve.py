"""The one resolver: a scenario, the command line's overrides and a seed, made one resolved run.

Every front door (``des-robot run``, a fleet, ``des-robot live``, the timing study, the
requests and mapping studies, the paper's build) turns its scenario into a run here, so each
field of a :class:`~des_robot.experiments.scenario.Scenario` means the same everywhere: the
model and world are loaded, the poses checked in free space, the timing derived from the
model's robot (with the scenario's and the caller's overrides), the noise, server policy,
faults and supervisors gathered into one :class:`~des_robot.runtime.options.RunOptions`. A
field that a front door cannot honour is refused with one line naming it, never dropped.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from des_robot.core.loader import load_model
from des_robot.core.model import Model
from des_robot.errors import one_of
from des_robot.experiments.recipes import ClientRecipe
from des_robot.experiments.scenario import (
    Scenario,
    _pose,
    naming,
    scenario_poses,
    scenario_world,
)
from des_robot.geometry import Pose, World, footprint
from des_robot.geometry.robot import body_for
from des_robot.runtime.faults import FaultOptions
from des_robot.runtime.options import RunOptions, StuckRule
from des_robot.runtime.params import Timing

__all__ = ["DOORS", "ROBOT_FIGURES", "Overrides", "Resolved", "ResolvedRobot", "RunView", "resolve",
           "resolved_run", "robot_seed"]

DOORS = ("run", "live", "timing")
"""The front doors a scenario can be resolved for: a simulated run (one robot or a fleet,
the paper's and the studies' runs too), a live run, a run of the timing study."""

_UNHONOURED: dict[str, dict[str, str]] = {
    "live": {
        "robots": "fleets do not run live (a live run is one robot: its server, robot and "
                  "client processes)",
        "reports": "reports are computed from a simulated run's objects; a live run writes "
                   "its own outputs (docs/live.md)",
    },
    "timing": {
        "robots": "the timing study runs one robot, not a fleet",
        "reports": "the timing study writes its own results, not a scenario's reports",
    },
}
"""Per front door, the scenario fields it cannot honour and why."""


ROBOT_FIGURES = {"v_r": ("drive", "Drive.speed"), "w_r": ("drive", "Drive.turn_rate"),
                 "stop_time": ("drive", "Drive.stop_time"),
                 "start_time": ("drive", "Drive.start_time"),
                 "v_s": ("sonar", "SonarRing.speed_of_sound"),
                 "n_groups": ("sonar", "SonarRing.firing_groups")}
"""The :class:`~des_robot.runtime.params.Timing` figures that belong to the robot: where the
model declares that part of the robot, a scenario's ``timing=`` may not change them (the
model is the single source of every robot figure). A study's own variants (the timing
sweep's ``--vary v_r=...``) still may, through :class:`Overrides`."""


def _robot_figures(timing: Mapping[str, Any], model: Model) -> list[str]:
    """The scenario's timing keys that would change a figure the model's robot declares."""
    robot = model.robot
    out = []
    for key in timing:
        part = ROBOT_FIGURES.get(key)
        if part is not None and robot is not None and getattr(robot, part[0]) is not None:
            out.append(f"timing[{key!r}]: the robot's {part[1]} is the model's figure "
                       f"({model.name}); a scenario does not change the robot, declare it "
                       f"in the model")
    return out


def robot_seed(seed: int, k: int) -> int:
    """The seed of the ``k``-th robot of a fleet run under ``seed`` (robot 0 gets ``seed``)."""
    return seed + 1_000_003 * k


@dataclass(frozen=True)
class ResolvedRobot:
    """One robot of a resolved run: its model, poses, clients, timing, seed and options."""

    name: str | None
    """The robot's name in a fleet (``None``: the one robot of a single run)."""
    model: Model
    start: Pose
    goal: tuple[float, float] | None
    clients: tuple[ClientRecipe, ...]
    timing: Timing
    seed: int
    options: RunOptions


@dataclass(frozen=True)
class Resolved:
    """A scenario made concrete and checked, ready for any front end to build and run.

    Attributes
    ----------
    scenario : Scenario
        The scenario as loaded.
    world : World
        The world (the scenario's, or the one given on the command line).
    robots : tuple of ResolvedRobot
        The robots: one for a single run, each member for a fleet.
    seed : int
        The run's seed (the command line's, else the scenario's).
    until : float
        Simulated seconds.
    fleet : bool
        Whether the scenario is a fleet (``robots=``).
    """

    scenario: Scenario
    world: World
    robots: tuple[ResolvedRobot, ...]
    seed: int
    until: float
    fleet: bool = False

    @property
    def robot(self) -> ResolvedRobot:
        """The one robot of a single run."""
        if self.fleet:
            raise ValueError(f"scenario {self.scenario.name!r} is a fleet of "
                             f"{len(self.robots)} robots, not one robot")
        return self.robots[0]

    @property
    def model(self) -> Model:
        """The single robot's model."""
        return self.robot.model

    @property
    def start(self) -> Pose:
        """The single robot's start."""
        return self.robot.start

    @property
    def goal(self) -> tuple[float, float] | None:
        """The single robot's goal."""
        return self.robot.goal

    @property
    def timing(self) -> Timing:
        """The single robot's timing."""
        return self.robot.timing

    @property
    def options(self) -> RunOptions:
        """The single robot's run options."""
        return self.robot.options


class RunView:
    """Shorthands for an object that holds a resolved single-robot run as ``run``.

    :class:`~des_robot.experiments.build.Prepared` (a run built in the simulator) and live's
    ``Setup`` (a run resolved by every rank) both hold a :class:`Resolved` run; this is the
    one place that reads its scenario, world, seed and its one robot's figures.
    """

    run: Resolved

    @property
    def scenario(self) -> Scenario:
        """The scenario."""
        return self.run.scenario

    @property
    def world(self) -> World:
        """The world."""
        return self.run.world

    @property
    def seed(self) -> int:
        """The run's seed."""
        return self.run.seed

    @property
    def model(self) -> Model:
        """The robot's model."""
        return self.run.robot.model

    @property
    def start(self) -> Pose:
        """The start pose."""
        return self.run.robot.start

    @property
    def goal(self) -> tuple[float, float] | None:
        """The goal, if any."""
        return self.run.robot.goal

    @property
    def timing(self) -> Timing:
        """The run's time constants (the model's robot's, with the scenario's overrides)."""
        return self.run.robot.timing

    @property
    def options(self) -> RunOptions:
        """The run's options (server policy, faults, noise, supervisors)."""
        return self.run.robot.options


def _options(sc: Scenario, model: Model, names: Sequence[str], *, scans: bool,
             faults: FaultOptions | None) -> RunOptions:
    sups = []
    own = {s.name: s for s in sc.supervisors if not isinstance(s, str)}
    for name in names:
        if not isinstance(name, str):  # a Supervisor the scenario declares
            sups.append(name)
            continue
        if name in own:
            sups.append(own[name])
            continue
        if name not in model.supervisors:
            raise ValueError(f"supervisor {name!r}: the model declares none of that name "
                             f"(it declares {sorted(model.supervisors)!r}"
                             + (f"; the scenario {sorted(own)!r}" if own else "") + ")")
        sups.append(model.supervisors[name])
    return RunOptions(stale=sc.stale, hold=sc.hold,
                      faults=faults if faults is not None else (sc.faults or FaultOptions()),
                      noise=sc.noise, supervisors=sups, record_scans=scans,
                      stuck=StuckRule())


@dataclass(frozen=True)
class Overrides:
    """What a front door changes of a scenario: the command line's options, a study's variant.

    Parameters
    ----------
    world : str or World, optional
        A world given on the command line (or already loaded) instead of the scenario's.
    until : float, optional
        Simulated seconds instead of the scenario's.
    timing : mapping, optional
        Overrides of :class:`~des_robot.runtime.params.Timing` on top of the scenario's.
    supervisors : sequence of str, optional
        Names of the model's supervisors to enforce instead of the scenario's own.
    faults : FaultOptions, optional
        Fault options instead of the scenario's (a live run's ``--on-client-error``).
    model : Model, optional
        A model instead of the scenario's model file (the timing study's variants).
    clients : sequence of ClientRecipe, optional
        Clients instead of the scenario's (the timing study's schemes).
    """

    world: str | World | None = None
    until: float | None = None
    timing: Mapping[str, Any] = field(default_factory=dict)
    supervisors: Sequence[str] | None = None
    faults: FaultOptions | None = None
    model: Model | None = None
    clients: Sequence[ClientRecipe] | None = None


def resolve(sc: Scenario, over: Overrides | None = None, *, seed: int | None = None,
            door: str = "run") -> Resolved:
    """Resolve a scenario for a front door: load, check and gather everything a run needs.

    Parameters
    ----------
    sc : Scenario
        The scenario (as :func:`~des_robot.experiments.scenario.load_scenario` returns it).
    over : Overrides, optional
        What the front door changes (the command line's world, horizon, timing, supervisors).
    seed : int, optional
        The run's seed instead of the scenario's.
    door : {"run", "live", "timing"}
        The front door asking (see :data:`DOORS`): a field it cannot honour is refused.

    Returns
    -------
    Resolved

    Raises
    ------
    ModelLoadError
        If the model file cannot be loaded (naming it and its line), or the scenario cannot
        be made a run: an unknown world or supervisor, a pose outside free space, a field
        the front door cannot honour; the message names the scenario file.
    """
    over = over or Overrides()
    model, faults = over.model, over.faults
    if door not in DOORS:
        raise ValueError(one_of("door", door, DOORS))
    base = sc.source.parent if sc.source is not None else Path.cwd()
    cache: dict[str, Model] = {}

    def model_of(path: str) -> Model:
        if model is not None:
            return model
        if path not in cache:
            cache[path] = load_model(base / path)
        return cache[path]

    run_seed = sc.seed if seed is None else seed
    horizon = sc.until if over.until is None else over.until
    names = sc.supervisors if over.supervisors is None else over.supervisors
    with naming(sc):
        for fname, why in _UNHONOURED.get(door, {}).items():
            if getattr(sc, fname):
                raise ValueError(f"{fname}=: {why}")
        if sc.robots and sc.reports:
            raise ValueError("reports=: reports are written from one robot's run; a fleet "
                             "writes its own outputs (docs/fleet.md)")
        if door == "live" and (sc.timing.get("processors") or over.timing.get("processors")):
            raise ValueError("timing['processors']: a live run gives every client a process "
                             "of its own; shared processors are the simulator's model")
        w = (over.world if isinstance(over.world, World)
             else scenario_world(sc, over.world))
        changes = {**sc.timing, **over.timing}
        robots: list[ResolvedRobot] = []
        if not sc.robots:
            m = model_of(sc.model)
            start, goal = scenario_poses(sc, w, body_for(m))
            clients = sc.clients if over.clients is None else over.clients
            robots.append(ResolvedRobot(None, m, start, goal, tuple(clients),
                                        Timing.for_robot(m.robot, **changes), run_seed,
                                        _options(sc, m, names, scans=door != "timing",
                                                 faults=faults)))
        for k, member in enumerate(sc.robots):
            m = model_of(member.model or sc.model)
            start = _pose(w, member.start, f"robot {member.name!r}: start")
            if not w.contains_free(footprint(start, body_for(m))):
                raise ValueError(f"robot {member.name!r} starts inside an obstacle or outside "
                                 f"world {w.name!r} at ({start.x:g}, {start.y:g})")
            goal_of = member.goal if member.goal is not None else sc.goal
            goal = None
            if goal_of is not None:
                g = _pose(w, goal_of, f"robot {member.name!r}: goal")
                goal = (g.x, g.y)
            clients = (over.clients if over.clients is not None else sc.clients
                       if member.clients is None else member.clients)
            robots.append(ResolvedRobot(member.name, m, start, goal, tuple(clients),
                                        Timing.for_robot(m.robot, **changes),
                                        robot_seed(run_seed, k),
                                        _options(sc, m, names, scans=False, faults=faults)))
        for robot in robots:  # after Timing has checked the values themselves
            problems = _robot_figures(sc.timing, robot.model)
            if problems:
                raise ValueError(problems[0])
    return Resolved(sc, w, tuple(robots), run_seed, horizon, fleet=bool(sc.robots))


def resolved_run(model: Model, world: World, start: Pose, clients: Sequence[ClientRecipe], *,
                 goal: tuple[float, float] | None = None, timing: Timing | None = None,
                 seed: int = 0, options: RunOptions | None = None, until: float = 600.0,
                 name: str = "run") -> Resolved:
    """A resolved run made from its parts, for studies that run a model without a scenario file.

    The start is the caller's to have checked; the result builds like any resolved run.
    """
    sc = Scenario(name, model=model.name, clients=list(clients), world=world.name,
                  until=until, seed=seed)
    robot = ResolvedRobot(None, model, start, goal, tuple(clients),
                          timing or Timing.for_robot(model.robot), seed,
                          options or RunOptions())
    return Resolved(sc, world, (robot,), seed, until)
