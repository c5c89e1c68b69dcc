"""Scenarios: the experimental frame of a run (model, world, start, goal, clients, timing).

A scenario file is a Python file that defines ``scenario = Scenario(...)``; it names the model
file by a path relative to itself, so a model never names a world and a scenario never
redefines the robot.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from des_robot.core.loader import load_file, load_model
from des_robot.core.model import Model
from des_robot.errors import ModelLoadError
from des_robot.experiments.build import build_simulation
from des_robot.experiments.recipes import ClientRecipe
from des_robot.geometry import Pose, World, footprint, load_world
from des_robot.runtime.params import Timing
from des_robot.runtime.system import Simulation

__all__ = [
    "Prepared",
    "Scenario",
    "load_scenario",
    "prepare",
    "scenario_poses",
    "scenario_world",
]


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
    hold: str = "motion"
    """Whether a running motion's priority is held against lower ones: ``"motion"``/``"none"``."""
    noise: Sequence[Any] = ()
    """Sonar noise models (:mod:`des_robot.geometry.sonar.noise`), seeded by the run."""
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
    base = sc.source.parent if sc.source is not None else Path.cwd()
    model = load_model(base / sc.model)
    w = scenario_world(sc, world)
    start, goal = scenario_poses(sc, w)
    t = Timing().with_(**{**sc.timing, **(timing or {})})
    sim = build_simulation(model, w, start, sc.clients, goal=goal, timing=t,
                           seed=sc.seed if seed is None else seed, trace=trace,
                           noise=sc.noise, stale=sc.stale, hold=sc.hold)
    return Prepared(sc, model, w, start, goal, sim)
