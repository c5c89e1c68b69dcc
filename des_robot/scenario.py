"""Scenarios: the experimental frame of a run (model, world, start, goal, clients, timing).

A scenario file is a Python file that defines ``scenario = Scenario(...)``; it names the model
file by a path relative to itself, so a model never names a world and a scenario never
redefines the robot.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from des_robot.errors import ModelLoadError
from des_robot.geometry import Pose, World, footprint, load_world
from des_robot.model import Model
from des_robot.runtime import clients as builtin
from des_robot.runtime.params import Timing
from des_robot.runtime.system import ClientDef, ClientProcess, Simulation
from des_robot.sensors import ClientKind, ClientSpec

__all__ = [
    "ClientRecipe",
    "Scenario",
    "collision_avoidance",
    "custom",
    "goal_directed",
    "load_scenario",
    "navigator",
]


@dataclass(frozen=True)
class Frame:
    """What a recipe needs to build its client: the model, world, goal and simulation."""

    model: Model
    world: World
    goal: tuple[float, float] | None
    sim: Simulation


@dataclass(frozen=True)
class ClientRecipe:
    """How to make one client: its name, kind, default priority and process factory."""

    name: str
    kind: ClientKind
    make: Callable[[Frame], ClientProcess]
    priority: int | None = None
    decision_time: float | None = None

    def spec(self, model: Model) -> ClientSpec:
        """The signature: the model's declared priority wins over the recipe's default."""
        declared = model.clients.get(self.name)
        if declared is not None and self.priority is None:
            return declared
        if self.priority is None:
            raise ValueError(f"client {self.name!r} has no priority: declare it in the model's "
                             f"clients or pass priority=")
        return ClientSpec(self.name, self.kind, self.priority)


def collision_avoidance(*, table: str = "table1", mirror: bool = True,
                        angle: float | None = None, name: str = "collision-avoidance",
                        priority: int | None = None) -> ClientRecipe:
    """The commanding sensor: Table 1 (F) over the four logical sensors through T."""

    def make(frame: Frame) -> ClientProcess:
        if table not in frame.model.tables:
            raise ValueError(f"client {name!r}: the model has no table {table!r}; it has "
                             f"{sorted(frame.model.tables)!r}")
        return functools.partial(builtin.collision_avoidance, table=frame.model.tables[table],
                                 mirror=mirror, angle=angle)

    return ClientRecipe(name, ClientKind.COMMANDING_SENSOR, make, priority)


def navigator(*, period: float | None = None, name: str = "navigator",
              priority: int | None = None) -> ClientRecipe:
    """The simple navigator: always GO-FRWD."""

    def make(frame: Frame) -> ClientProcess:
        p = frame.sim.timing.navigator_period if period is None else period
        return functools.partial(builtin.navigator, period=p)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority)


def goal_directed(*, reach: float = 0.5, period: float = 1.0, name: str = "goal-directed",
                  priority: int | None = None) -> ClientRecipe:
    """The goal-directed client of experiment 2 (needs the scenario's goal)."""

    def make(frame: Frame) -> ClientProcess:
        if frame.goal is None:
            raise ValueError(f"client {name!r} needs a goal: give the scenario goal=")
        return functools.partial(builtin.goal_directed, goal=frame.goal, reach=reach,
                                 period=period, angles=frame.sim.ring.angles,
                                 on_goal=frame.sim.goal_reached)

    return ClientRecipe(name, ClientKind.GENERAL_CONTROLLER, make, priority)


def custom(name: str, process: ClientProcess, *, priority: int,
           kind: ClientKind = ClientKind.GENERAL_CONTROLLER,
           decision_time: float | None = None) -> ClientRecipe:
    """A client of your own: ``process(ctx)`` is a generator that yields SimPy events."""
    return ClientRecipe(name, kind, lambda frame: process, priority, decision_time)


@dataclass(frozen=True)
class Scenario:
    """One experiment: which model runs where, with which clients, for how long.

    Parameters
    ----------
    name : str
        Used for output names.
    model : str
        Path of the model file, relative to the scenario file.
    clients : sequence of ClientRecipe
        The clients.
    world : str
        World name (looked up in ``worlds/`` beside the scenario, then ``sim/worlds``) or
        path of a world file.
    start, goal : str or tuple, optional
        A pose name of the world, or ``(x, y[, heading_deg])``.
    until : float
        Simulated seconds.
    seed : int
        The run's seed.
    timing : mapping
        Overrides of :class:`~des_robot.runtime.params.Timing`.
    reports : sequence of callables
        Scenario-specific outputs written after the run.
    """

    name: str
    model: str
    clients: Sequence[ClientRecipe]
    world: str = "lab"
    start: str | tuple[float, ...] = "start"
    goal: str | tuple[float, ...] | None = None
    until: float = 600.0
    seed: int = 0
    timing: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""
    stale: str = "keep"
    """Commands arriving during a server decision: ``"keep"`` or ``"clear"``."""
    noise: Sequence[Any] = ()
    """Sonar noise models (:mod:`des_robot.geometry.sonar_noise`), seeded by the run."""
    reports: Sequence[Callable[[Prepared, Path], list[Path]]] = ()
    """Extra outputs: ``f(prepared, out_dir) -> paths`` called after a run (maps, tables)."""
    source: Path | None = None


def load_scenario(path: str | Path) -> Scenario:
    """Load the ``scenario`` a file defines.

    Raises
    ------
    ModelLoadError
        If the file cannot be loaded or defines no ``Scenario`` named ``scenario``.
    """
    from des_robot.loader import load_file

    module = load_file(path)
    sc = getattr(module, "scenario", None)
    if not isinstance(sc, Scenario):
        raise ModelLoadError(f"{path}: defines no `scenario = Scenario(...)`")
    return Scenario(**{**sc.__dict__, "source": Path(path).resolve()})


def _pose(world: World, value: str | tuple[float, ...], what: str) -> Pose:
    if isinstance(value, str):
        try:
            return world.pose(value)
        except (KeyError, ValueError):
            raise ValueError(f"{what} {value!r} is not a pose of world {world.name!r}; it has "
                             f"{sorted(world.poses)!r}") from None
    if not (isinstance(value, (tuple, list)) and len(value) in (2, 3)
            and all(isinstance(v, (int, float)) for v in value)):
        raise ValueError(f"{what} must be a pose name or (x, y[, heading_deg]), got {value!r}")
    heading = math.radians(value[2]) if len(value) == 3 else 0.0
    return Pose(float(value[0]), float(value[1]), heading)


@dataclass(frozen=True)
class Prepared:
    """A scenario made concrete: the model, the world, the poses and the built simulation."""

    scenario: Scenario
    model: Model
    world: World
    start: Pose
    goal: tuple[float, float] | None
    sim: Simulation


def scenario_world(sc: Scenario, name: str | None = None) -> World:
    """The world of a scenario, or ``name`` given on the command line instead.

    A path is relative to the scenario file when the scenario names it, to the current
    directory when given on the command line; a bare name is looked up in ``worlds/`` beside
    the scenario, then in ``sim/worlds`` of the current directory.
    """
    base = sc.source.parent if sc.source is not None else Path.cwd()
    text = name or sc.world
    if text.endswith(".json") or "/" in text or "\\" in text:
        path = Path(text)
        return load_world(path if path.is_absolute() or name is not None else base / path)
    dirs = list(dict.fromkeys([(base / "worlds").resolve(),
                               (Path.cwd() / "sim" / "worlds").resolve()]))
    return load_world(text, dirs)


def scenario_poses(sc: Scenario, w: World) -> tuple[Pose, tuple[float, float] | None]:
    """The scenario's start pose and goal in ``w``, refused when not in free space."""
    import shapely

    start = _pose(w, sc.start, "start")
    if not w.contains_free(footprint(start)):
        raise ValueError(f"the robot starts inside an obstacle or outside world {w.name!r} "
                         f"at ({start.x:g}, {start.y:g})")
    if sc.goal is None:
        return start, None
    g = _pose(w, sc.goal, "goal")
    if not w.contains_free(shapely.Point(g.x, g.y)):
        raise ValueError(f"goal ({g.x:g}, {g.y:g}) is inside an obstacle or outside world "
                         f"{w.name!r}")
    return start, (g.x, g.y)


def prepare(sc: Scenario, *, world: str | None = None, seed: int | None = None,
            trace: Any = None, timing: Mapping[str, Any] | None = None) -> Prepared:
    """Load the model and world, check the poses, and build the simulation (not run)."""
    from des_robot.loader import load_model

    base = sc.source.parent if sc.source is not None else Path.cwd()
    model = load_model(base / sc.model)
    w = scenario_world(sc, world)
    start, goal = scenario_poses(sc, w)
    t = Timing().with_(**{**sc.timing, **(timing or {})})
    sim = Simulation(model, w, start, [], timing=t, seed=sc.seed if seed is None else seed,
                     trace=trace, noise=sc.noise, stale=sc.stale)
    # load (or, on a machine's first run, compile) the sonar kernel now: a one-time cost of
    # the set-up, not of the run (des_robot.geometry.cone_jit)
    sim.ring.ranges(w, start)
    if sc.noise:
        sim.ring.scan(w, start)
    frame = Frame(model, w, goal, sim)
    for recipe in sc.clients:
        sim.add_client(ClientDef(recipe.spec(model), recipe.make(frame), recipe.decision_time))
    return Prepared(sc, model, w, start, goal, sim)
