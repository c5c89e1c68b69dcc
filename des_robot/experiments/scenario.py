"""Scenarios: the experimental frame of a run (model, world, start, goal, clients, timing).

A scenario file is a Python file that defines ``scenario = Scenario(...)``; it names the model
file by a path relative to itself, so a model never names a world and a scenario never
redefines the robot.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from des_robot.core.loader import load_file, load_watch
from des_robot.errors import DeclarationError, DesRobotError, ModelLoadError, one_line
from des_robot.experiments.recipes import ClientRecipe
from des_robot.geometry import Body, Pose, World, footprint, load_world
from des_robot.runtime.faults import FaultOptions

__all__ = [
    "Member",
    "Scenario",
    "load_scenario",
    "scenario_poses",
    "scenario_world",
]


@dataclass(frozen=True)
class Member:
    """One robot of a fleet scenario: its name, start and, where they differ, model and clients.

    Parameters
    ----------
    name : str
        Unique within the fleet; every trace record of the robot carries it.
    start : str or tuple
        A pose name of the world, or ``(x, y[, heading_deg])``.
    model : str, optional
        Path of its model file, relative to the scenario file (default: the scenario's).
    clients : sequence of ClientRecipe, optional
        Its clients (default: the scenario's).
    goal : str or tuple, optional
        Its goal, for clients that need one (default: the scenario's).

    Examples
    --------
    >>> from des_robot import Scenario, navigator
    >>> sc = Scenario("pair", model="m.py", clients=[navigator()],
    ...               robots=[Member("r1", start=(1.0, 1.0)), Member("r2", start=(3.0, 1.0, 180))])
    >>> [m.name for m in sc.robots]
    ['r1', 'r2']
    """

    name: str
    start: str | tuple[float, ...]
    model: str | None = None
    clients: Sequence[ClientRecipe] | None = None
    goal: str | tuple[float, ...] | None = None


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
        World name (looked up beside the scenario and in its ``worlds/``, then in the
        current folder, then among the shipped worlds) or path of a world file.
    start, goal : str or tuple, optional
        A pose name of the world, or ``(x, y[, heading_deg])``.
    until : float
        Simulated seconds.
    seed : int
        The run's seed.
    timing : mapping
        Overrides of :class:`~des_robot.runtime.params.Timing`.
    description : str
        One line for documentation.
    stale : {"keep", "clear"}
        What the server does with commands arriving during one of its decisions.
    hold : {"motion", "reaction", "none"}
        Whether a running motion's priority is held against lower ones: any motion's,
        only a commanding sensor's, or none.
    noise : sequence
        Sonar noise models (:mod:`des_robot.geometry.sonar.noise`), seeded by the run.
    reports : sequence of callables
        Scenario-specific outputs: ``f(prepared, out_dir) -> paths``, called after a run.
    faults : FaultOptions, optional
        The server's fault tolerance and the message faults
        (:class:`~des_robot.runtime.faults.FaultOptions`); none: the paper's server.
    supervisors : sequence of str
        Names of the model's supervisors (``Model.supervisors``) the server enforces.
    scripts : sequence of callable
        Mover scripts: ``script(env, movers)``, SimPy process functions started with the
        run that move the world's movers (``movers[name].go(path, speeds)``).
    robots : sequence of Member
        A fleet sharing the world, each robot with its own server, controller and clients;
        none (the default): the one robot of ``model``, ``start`` and ``clients``.
    source : pathlib.Path, optional
        The scenario file; set by :func:`load_scenario` (relative paths are from its folder).

    Raises
    ------
    DeclarationError
        Listing every problem: a client that is not a recipe, two clients of one name, a
        seed, horizon, timing, report or supervisor list of the wrong kind, a bad member.

    Examples
    --------
    >>> from des_robot import Scenario, navigator, collision_avoidance
    >>> sc = Scenario("hallway", model="../models/labmate.py", world="hallway",
    ...               clients=[navigator(), collision_avoidance(mirror=True)], until=60)
    >>> [c.name for c in sc.clients], sc.seed
    (['navigator', 'collision-avoidance'], 0)
    >>> Scenario("x", model="m.py", clients=[navigator(), navigator()], seed=-1)
    Traceback (most recent call last):
    ...
    des_robot.errors.DeclarationError: 2 invalid declaration in 'scenario x':
      - two clients are named 'navigator' (clients[1])
      - seed must be a whole number >= 0, got -1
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
    """Whether a running motion's priority is held against lower ones: ``"motion"``,
    ``"reaction"`` (only a commanding sensor's) or ``"none"``."""
    noise: Sequence[Any] = ()
    """Sonar noise models (:mod:`des_robot.geometry.sonar.noise`), seeded by the run."""
    reports: Sequence[Callable[[Any, Path], list[Path]]] = ()
    """Extra outputs: ``f(prepared, out_dir) -> paths`` called after a run (maps, tables)."""
    faults: FaultOptions | None = None
    """The server's fault tolerance and the message faults
    (:class:`~des_robot.runtime.faults.FaultOptions`; none: the paper's server)."""
    supervisors: Sequence[Any] = ()
    """The supervisors the server enforces in the run: names of the model's
    (``Model.supervisors``) or :class:`~des_robot.supervisory.Supervisor` objects the scenario
    declares itself (a sensor-event supervisor, say); see ``docs/supervisory.md``."""
    scripts: Sequence[Callable[..., Any]] = ()
    """Mover scripts: each ``script(env, movers)`` is a SimPy process function started with
    the run, which moves the world's movers while it goes (``movers[name].go(path,
    speeds)``, :class:`~des_robot.runtime.fleet.MoverTrack`); the world must have movers
    (docs/worlds.md, "Movers")."""
    robots: Sequence[Member] = ()
    """A fleet: the robots sharing the world, each with its own server, controller and
    clients (none: the one robot of ``model``, ``start`` and ``clients``; docs/fleet.md)."""
    source: Path | None = None

    def __post_init__(self) -> None:
        """Refuse, at declaration, fields that could only fail later and far from the file.

        Raises
        ------
        DeclarationError
            Listing every problem: a client entry that is not a recipe (naming its index),
            two clients of one name, a seed, horizon, timing or report of the wrong kind.
        """
        problems: list[str] = []
        if not isinstance(self.name, str) or not self.name:
            problems.append(f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.model, (str, Path)):
            problems.append(f"model must be the path of a model file, got {self.model!r}")
        if not isinstance(self.world, (str, Path, World)):
            problems.append(f"world must be a world name or a .json path, got {self.world!r}")
        problems += _client_problems(self.clients)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            problems.append(f"seed must be a whole number >= 0, got {self.seed!r}")
        if (isinstance(self.until, bool) or not isinstance(self.until, (int, float))
                or not math.isfinite(self.until) or self.until <= 0):
            problems.append(f"until must be a positive number of seconds, got {self.until!r}")
        if not isinstance(self.timing, Mapping):
            problems.append(f"timing must be a mapping of Timing parameters, got "
                            f"{self.timing!r}")
        if isinstance(self.reports, (str, bytes)) or not isinstance(self.reports, Sequence):
            problems.append(f"reports must be a list of functions, got {self.reports!r}")
        else:
            problems += [f"reports[{i}] is {r!r}, not a function" for i, r in
                         enumerate(self.reports) if not callable(r)]
        sups = self.supervisors
        if isinstance(sups, (str, bytes)) or not isinstance(sups, Sequence) \
                or not all(isinstance(n, str) or _is_supervisor(n) for n in sups):
            problems.append(f"supervisors must be a list of supervisor names or Supervisor "
                            f"objects, got {self.supervisors!r}")
        if isinstance(self.scripts, (str, bytes)) or not isinstance(self.scripts, Sequence):
            problems.append(f"scripts must be a list of mover scripts (functions of env and "
                            f"movers), got {self.scripts!r}")
        else:
            problems += [f"scripts[{i}] is {f!r}, not a function" for i, f in
                         enumerate(self.scripts) if not callable(f)]
        problems += _member_problems(self.robots)
        if problems:
            name = self.name if isinstance(self.name, str) else ""
            raise DeclarationError(problems, subject=f"scenario {name}" if name else "scenario")


def _is_supervisor(obj: Any) -> bool:
    """Whether ``obj`` is a declared :class:`~des_robot.supervisory.Supervisor`."""
    from des_robot.analysis.supervisory.supervisor import Supervisor
    return isinstance(obj, Supervisor)


def _client_problems(clients: Any) -> list[str]:
    """What is wrong with a scenario's ``clients`` (each entry named by its index)."""
    if isinstance(clients, (str, bytes)) or not isinstance(clients, Sequence):
        return [f"clients must be a list of client recipes (navigator(), "
                f"collision_avoidance(), custom(...)), got {clients!r}"]
    problems: list[str] = []
    seen: set[str] = set()
    for i, c in enumerate(clients):
        if not isinstance(c, ClientRecipe):
            hint = f"; write {c}() to use the stock recipe" if isinstance(c, str) else ""
            problems.append(f"clients[{i}] is {c!r} ({type(c).__name__}), not a client recipe "
                            f"such as navigator() or custom(name, process, priority=...){hint}")
        elif not callable(c.make):
            problems.append(f"clients[{i}] ({c.name!r}) has a factory that is not callable: "
                            f"{c.make!r}")
        elif c.name in seen:
            problems.append(f"two clients are named {c.name!r} (clients[{i}])")
        else:
            seen.add(c.name)
    return problems


def _member_problems(robots: Any) -> list[str]:
    """What is wrong with a scenario's ``robots`` (each entry named by its index)."""
    if isinstance(robots, (str, bytes)) or not isinstance(robots, Sequence):
        return [f"robots must be a list of Member(name, start, ...), got {robots!r}"]
    problems: list[str] = []
    seen: set[str] = set()
    for i, m in enumerate(robots):
        if not isinstance(m, Member):
            problems.append(f"robots[{i}] is {m!r}, not a Member(name, start, ...)")
        elif not isinstance(m.name, str) or not m.name or "/" in m.name:
            problems.append(f"robots[{i}] has name {m.name!r}; a robot's name is a "
                            f"non-empty string without '/'")
        elif m.name in seen:
            problems.append(f"two robots are named {m.name!r} (robots[{i}])")
        else:
            seen.add(m.name)
            if m.clients is not None:
                problems += [f"robots[{i}] ({m.name}): {p}" for p in
                             _client_problems(m.clients)]
    return problems


def scenario_parameters(func: Callable[..., Any]) -> dict[str, Any]:
    """The parameters a scenario function declares, with their defaults.

    A scenario file may define ``scenario`` as a function whose keyword parameters (each
    with a default) are what ``des-robot run --set NAME=VALUE`` sets.
    """
    import inspect

    out: dict[str, Any] = {}
    for name, p in inspect.signature(func).parameters.items():
        out[name] = None if p.default is inspect.Parameter.empty else p.default
    return out


_KINDS = {bool: "true or false", int: "a whole number", float: "a finite number",
          str: "text"}
"""What a scenario parameter takes, by the type of its default (a value of another type is
refused; ``None`` defaults take anything)."""


def _checked(path: str | Path, name: str, value: Any, default: Any) -> Any:
    """``value`` for the parameter ``name`` whose default is ``default``, checked by type."""
    kind = type(default)
    if default is None or kind not in _KINDS:
        return value
    ok = (isinstance(value, bool) if kind is bool else
          (isinstance(value, int) and not isinstance(value, bool)) if kind is int else
          (isinstance(value, (int, float)) and not isinstance(value, bool)
           and math.isfinite(value)) if kind is float else isinstance(value, str))
    if not ok:
        raise ModelLoadError(f"{path}: scenario parameter {name} takes {_KINDS[kind]}, "
                             f"got {value!r}")
    return float(value) if kind is float else value


def declared_parameters(path: str | Path) -> dict[str, Any] | None:
    """The parameters a scenario file's ``scenario`` function declares, with their defaults.

    ``None`` when ``scenario`` is a :class:`Scenario` (it takes no parameters).

    Raises
    ------
    ModelLoadError
        If the file cannot be loaded.
    """
    sc = getattr(load_file(path), "scenario", None)
    if callable(sc) and not isinstance(sc, Scenario):
        return scenario_parameters(sc)
    return None


def load_scenario(path: str | Path, params: Mapping[str, Any] | None = None, *,
                  seed: int | None = None) -> Scenario:
    r"""Load the ``scenario`` a file defines (a ``Scenario``, or a function returning one).

    ``params`` are passed to a scenario function as keyword arguments, each checked against
    the type of the parameter's default (a float parameter takes an int too). ``seed`` (the
    run's seed) is passed too when the function declares a ``seed`` parameter and
    ``params`` does not set it, so that one seed draws whatever the function draws (a
    fleet's start poses) as well as the run's own randomness.

    Parameters
    ----------
    path : str or pathlib.Path
        The scenario file.
    params : mapping, optional
        Keyword arguments of a scenario function (``des-robot run --param NAME=VALUE``).
    seed : int, optional
        The run's seed, passed to a scenario function that declares ``seed``.

    Returns
    -------
    Scenario
        The scenario, its ``source`` set to the file's resolved path.

    Raises
    ------
    ModelLoadError
        If the file cannot be loaded or defines no ``Scenario`` named ``scenario``, or a
        parameter is not declared or has a value of the wrong kind.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "sc.py").write_text(
    ...     "from des_robot import Scenario, navigator\n"
    ...     "def scenario(until: float = 60.0):\n"
    ...     "    return Scenario('short', model='m.py', clients=[navigator()], until=until)\n")
    >>> load_scenario(folder / "sc.py", {"until": 5}).until
    5.0
    >>> from des_robot import ModelLoadError
    >>> try:
    ...     load_scenario(folder / "sc.py", {"untl": 5})
    ... except ModelLoadError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    scenario() declares no parameter 'untl' (it declares ['until'])
    """
    module = load_file(path)
    sc = getattr(module, "scenario", None)
    params = dict(params or {})
    if callable(sc) and not isinstance(sc, Scenario):
        declared = scenario_parameters(sc)
        if seed is not None and "seed" in declared and "seed" not in params:
            params["seed"] = seed
        args: dict[str, Any] = {}
        for name, value in params.items():
            if name not in declared:
                raise ModelLoadError(f"{path}: scenario() declares no parameter {name!r} (it "
                                     f"declares {sorted(declared)!r})")
            args[name] = _checked(path, name, value, declared[name])
        with load_watch(path, "running scenario()"):  # a draw that never ends, say
            try:
                sc = sc(**args)
            except (DesRobotError, ValueError, TypeError) as exc:
                text = one_line(exc)
                call = ", ".join(f"{k}={v!r}" for k, v in args.items())
                raise ModelLoadError(f"{path}: scenario({call}): {text}") from None
        if not isinstance(sc, Scenario):
            raise ModelLoadError(f"{path}: scenario() returned {type(sc).__name__}, not a "
                                 f"Scenario")
    elif params:
        raise ModelLoadError(f"{path}: its scenario is a Scenario, not a function of "
                             f"parameters (given {sorted(params)!r})")
    if not isinstance(sc, Scenario):
        raise ModelLoadError(f"{path}: defines no `scenario = Scenario(...)` (nor a "
                             f"function `scenario` returning one)")
    return dataclasses.replace(sc, source=Path(path).resolve())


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


def scenario_world(sc: Scenario, name: str | None = None) -> World:
    """The world of a scenario, or ``name`` given on the command line instead.

    A path is relative to the scenario file when the scenario names it, to the current
    directory when given on the command line; a bare name is looked up in the scenario's
    folder and its ``worlds/``, then in the current folder, then among the shipped worlds
    (:func:`~des_robot.geometry.world_io.world_dirs`).
    """
    base = sc.source.parent if sc.source is not None else Path.cwd()
    if isinstance(sc.world, World) and name is None:
        return sc.world  # made by code (a fleet's tiled labs, say)
    text = name or str(sc.world)
    if text.endswith(".json") or "/" in text or "\\" in text:
        path = Path(text)
        return load_world(path if path.is_absolute() or name is not None else base / path)
    return load_world(text, scenario=sc.source)


def scenario_poses(sc: Scenario, w: World, body: Body | None = None
                   ) -> tuple[Pose, tuple[float, float] | None]:
    """The scenario's start pose and goal in ``w``, refused when not in free space.

    ``body`` is the robot's footprint (the model's, :func:`~des_robot.geometry.robot.body_for`;
    the default geometry body if omitted).
    """
    import shapely

    start = _pose(w, sc.start, "start")
    if not w.contains_free(footprint(start) if body is None else footprint(start, body)):
        raise ValueError(f"the robot starts inside an obstacle or outside world {w.name!r} "
                         f"at ({start.x:g}, {start.y:g})")
    if sc.goal is None:
        return start, None
    g = _pose(w, sc.goal, "goal")
    if not w.contains_free(shapely.Point(g.x, g.y)):
        raise ValueError(f"goal ({g.x:g}, {g.y:g}) is inside an obstacle or outside world "
                         f"{w.name!r}")
    return start, (g.x, g.y)


@contextmanager
def naming(sc: Scenario) -> Iterator[None]:
    """Turn an error made of a scenario into one line naming its file.

    A :class:`~des_robot.errors.ModelLoadError` (which names a model file already) goes on as
    it is; any other des-robot error, ``ValueError`` or ``TypeError`` becomes a
    ``ModelLoadError`` naming the scenario file. A scenario made by code (no file) keeps the
    original error.
    """
    try:
        yield
    except ModelLoadError:
        raise
    except (DesRobotError, ValueError, TypeError) as exc:
        if sc.source is None:
            raise
        raise ModelLoadError(f"{_shown(sc.source)}: {one_line(exc)}") from exc


def _shown(path: Path) -> str:
    """``path`` relative to the current directory when it is below it (as the user typed)."""
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)
