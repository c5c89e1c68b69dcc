"""One run of the timing study: a scheme, N sensors, K processors and a seed, to its metrics.

:func:`run` is what a sweep sends to its workers: it takes a picklable :class:`RunSpec`,
builds the simulation from the scenario file (the model variant with N transducers, the
scheme's clients), runs it, and returns the metrics computed from the trace as a JSON-able
dict. A worker loads each scenario, model and world once.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from des_robot.core.interpretation import Bands
from des_robot.core.loader import load_file, load_model
from des_robot.core.model import Model
from des_robot.core.robot import Feed
from des_robot.errors import ModelLoadError, one_of
from des_robot.experiments.build import build_simulation
from des_robot.experiments.recipes import ClientRecipe
from des_robot.experiments.resolve import Overrides, resolve
from des_robot.experiments.scenario import Scenario, load_scenario, naming, scenario_world
from des_robot.geometry import World
from des_robot.geometry.robot import ring_for
from des_robot.runtime.system import Simulation
from des_robot.studies.timing.bound import reaction_bound
from des_robot.studies.timing.metrics import avoiding
from des_robot.studies.timing.models import REACTION, SCHEMES, Scheme, study_table
from des_robot.studies.timing.onsets import close_onsets
from des_robot.studies.timing.sensing import (
    SensorCosts,
    ahead_sensor,
    close_entry,
    interpretation_for,
    with_sensors,
)
from des_robot.studies.timing.stats import describe
from des_robot.trace.metrics import (
    Decision,
    Onset,
    decisions,
    execution_intervals,
    onset_to_reaction,
    server_metrics,
)
from des_robot.trace.records import Trace

__all__ = ["RunSpec", "Study", "ahead", "build", "check_study", "close_threshold", "load_study",
           "logical_sizes", "reactions", "run", "sensor_bands", "study_defaults",
           "study_world"]


def ahead(model: Model) -> dict[str, str]:
    """The logical sensor facing the direction of travel, by motion state.

    Where the model's reaction declares, per state, the input that looks where the robot
    goes (``Reaction(ahead={state: input})``), those states and the logical sensors wired to
    those inputs. Otherwise the motion states are those the commands bound to ``forward``
    and ``backward`` lead to from the initial state (FORWARD and BACKWARD on the LABMATE),
    each with the logical sensor whose transducers look nearest its direction of travel.

    Raises
    ------
    ValueError
        If the robot binds no command to ``forward`` (the study drives forward).
    """
    robot = model.robot
    bound = robot.bindings if robot is not None else {}
    aut = model.automaton
    decl = model.reactions.of(REACTION)
    cmd = next((c for c, a in bound.items() if a == "forward"), None)
    if cmd is None or aut.next_state(aut.initial, cmd) is None:
        raise ValueError(f"model {model.name!r}: the timing study needs a command bound "
                         f"to 'forward' that the automaton accepts at rest (Robot.bindings)")
    if decl is not None and decl.ahead:
        feeds = model.inputs_of(decl.table)
        return {state: feeds[col] for state, col in decl.ahead.items() if col in feeds}
    out: dict[str, str] = {}
    for action, backward in (("forward", False), ("backward", True)):
        cmd = next((c for c, a in bound.items() if a == action), None)
        state = aut.next_state(aut.initial, cmd) if cmd is not None else None
        if state is not None:
            out[state] = ahead_sensor(model, backward=backward)
    return out


def study_defaults(study: Study) -> tuple[int, int]:
    """The grid point a study runs unvaried: the model's transducers and the processors.

    Raises
    ------
    ValueError
        If the model has no robot or no sonar ring.
    """
    robot = study.model.robot
    if robot is None or robot.sonar is None:
        raise ValueError(f"model {study.model.name!r}: the timing study needs the robot "
                         f"and its sonar ring (Model(robot=Robot(sonar=SonarRing(...))))")
    return robot.sonar.n, int(study.scenario.timing.get("processors", 0))


def reactions(records: Sequence[Mapping[str, Any]], model: Model, world: World,
              scheme: Scheme, *, first: bool = False, decs: Sequence[Decision] | None = None,
              ) -> tuple[list[Onset], dict[str, Any]]:
    """A run's close onsets ahead and their reactions (``onset_to_reaction``'s summary).

    ``first``: the first onset only (a replay's), the others still returned. ``decs``: the
    run's decisions, if already read from ``records``.
    """
    horizon = float(records[-1]["t"])
    table = model.tables[study_table(model)]
    facing = ahead(model)
    looks = {s: model.sensors[ls].sensors for s, ls in facing.items()}
    threshold = close_threshold(model, next(iter(facing.values())))
    onsets = close_onsets(records, world, ring_for(model), looks, threshold, horizon=horizon)
    found = avoiding(decisions(records) if decs is None else decs, scheme.roles,
                     tuple(table.domains.get("state", ())))
    return onsets, onset_to_reaction(onsets[:1] if first else onsets, found, horizon)


def logical_sizes(model: Model) -> list[int]:
    """The transducers of each logical sensor the study's table reads, in wiring order."""
    return [len(model.sensors[ls].sensors)
            for ls in dict.fromkeys(model.inputs_of(study_table(model)).values())]


def sensor_bands(model: Model, sensor: str) -> Bands:
    """The interpretation the reaction table reads ``sensor`` through."""
    decl = model.reactions.of(REACTION)
    feeds = model.wiring.get(decl.table, {}) if decl is not None else {}
    feed = next((f for f in feeds.values() if isinstance(f, Feed) and f.sensor == sensor),
                None)
    bands = model.bands_for(feed) if feed is not None else None
    return bands if bands is not None else interpretation_for(model, sensor)


def close_threshold(model: Model, sensor: str) -> float:
    """The close-entry reading of ``sensor`` as the reaction table reads it (m)."""
    return close_entry(sensor_bands(model, sensor))


@dataclass(frozen=True)
class Study:
    """A scenario file's timing study: the scenario, its model, schemes and sensor costs.

    A scenario file may define, besides ``scenario``, ``costs = SensorCosts(...)`` and
    ``schemes = {name: Scheme(...)}``; the built-in :data:`~.models.SCHEMES` and default
    :class:`~.sensing.SensorCosts` are used otherwise.
    """

    scenario: Scenario
    model: Model
    schemes: dict[str, Scheme]
    costs: SensorCosts
    path: Path


_STUDIES: dict[str, Study] = {}
_WORLDS: dict[tuple[str, str], World] = {}


def load_study(path: str | Path) -> Study:
    """Load (once per process) the study a scenario file defines.

    The file's ``scenario`` is a :class:`Scenario` or a function returning one (called with
    its defaults), as ``des-robot run`` takes it
    (:func:`~des_robot.experiments.scenario.load_scenario`).

    Raises
    ------
    ModelLoadError
        If the file cannot be loaded, defines no ``scenario``, or its ``costs`` or
        ``schemes`` have the wrong type (naming the file).
    """
    key = str(Path(path).resolve())
    hit = _STUDIES.get(key)
    if hit is not None:
        return hit
    sc = load_scenario(path)  # a Scenario, or a function of parameters called with defaults
    module = load_file(path)
    costs = getattr(module, "costs", SensorCosts())
    if not isinstance(costs, SensorCosts):
        raise ModelLoadError(f"{path}: `costs` must be a SensorCosts, got {costs!r}")
    schemes = getattr(module, "schemes", SCHEMES)
    if not (isinstance(schemes, dict) and schemes
            and all(isinstance(s, Scheme) for s in schemes.values())):
        raise ModelLoadError(f"{path}: `schemes` must be a non-empty dict of Scheme objects")
    model = load_model(Path(key).parent / sc.model)
    study = Study(sc, model, dict(schemes), costs, Path(key))
    _STUDIES[key] = study
    return study


def study_world(study: Study, name: str | None) -> World:
    """The world ``name`` (or the scenario's), looked up as ``prepare`` does, loaded once."""
    name = name or study.scenario.world
    key = (str(study.path), name)
    hit = _WORLDS.get(key)
    if hit is not None:
        return hit
    w = scenario_world(study.scenario, name if name != study.scenario.world else None)
    _WORLDS[key] = w
    return w


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep; ``replication`` is also the seed."""

    scenario: str
    scheme: str
    sensors: int
    processors: int
    replication: int
    until: float
    world: str | None = None
    io: str | None = None
    """How transducers are read (``serial`` or ``parallel``), for both schemes alike;
    ``None``: the study's costs."""
    read_time: float | None = None
    """Per-transducer read time (s); ``None``: the study's costs."""
    interpret_time: float | None = None
    """Per-transducer interpretation time (s); ``None``: the study's costs."""
    timing: tuple[tuple[str, float], ...] = field(default=())
    """Overrides of :class:`~des_robot.runtime.params.Timing`."""

    def params(self) -> dict[str, Any]:
        """The grid point: every parameter but the replication."""
        out: dict[str, Any] = {"scheme": self.scheme, "sensors": self.sensors,
                               "processors": self.processors}
        if self.world is not None:
            out["world"] = self.world
        if self.io is not None:
            out["io"] = self.io
        if self.read_time is not None:
            out["read_time"] = self.read_time
        if self.interpret_time is not None:
            out["interpret_time"] = self.interpret_time
        out.update(dict(self.timing))
        return out

    def key(self, name: str) -> str:
        """A stable identity of this run within a study named ``name`` (for resuming)."""
        return json.dumps({"scenario": name, **self.params(), "until": self.until,
                           "replication": self.replication}, sort_keys=True)


def build(spec: RunSpec, *, world: World | None = None,
          clients: Sequence[ClientRecipe] | None = None,
          start: tuple[float, float, float] | None = None, noise: bool = True,
          ) -> tuple[Simulation, Study, Model, World, Scheme, SensorCosts]:
    """The simulation of one run, ready to run, and what its metrics need.

    The keywords make a variant of the run (a witness's replay, :mod:`.replay`): another
    world, other clients than the scheme's, another start pose, no sonar noise.
    """
    study = load_study(spec.scenario)
    sc = study.scenario
    if start is not None or not noise:
        sc = dataclasses.replace(sc, start=sc.start if start is None else start,
                                 noise=sc.noise if noise else ())
    scheme = study.schemes.get(spec.scheme)
    if scheme is None:
        raise ValueError(one_of("scheme", spec.scheme, sorted(study.schemes)))
    model = with_sensors(study.model, spec.sensors)
    world = study_world(study, spec.world) if world is None else world
    changes = {**dict(spec.timing), "processors": spec.processors}
    if "n_groups" in changes:  # a count, though a sweep carries it as a number
        changes["n_groups"] = int(changes["n_groups"])
    costs = dataclasses.replace(
        study.costs,
        read=study.costs.read if spec.read_time is None else spec.read_time,
        interpret=study.costs.interpret if spec.interpret_time is None else spec.interpret_time,
        io=study.costs.io if spec.io is None else spec.io)
    resolved = resolve(sc, Overrides(world=world, timing=changes, model=model,
                                     clients=scheme.clients(costs) if clients is None
                                     else clients),
                       seed=spec.replication, door="timing")
    sim = build_simulation(resolved, trace=Trace())
    return sim, study, model, world, scheme, costs


def check_study(spec: RunSpec) -> None:
    """Build (not run) one run of a study, so that what it lacks is said before any runs.

    The study needs the model's robot with a sonar ring, a reaction table wired to the
    model's logical sensors (``Model.reactions``, ``Model.wiring``), commands bound to
    ``forward`` and ``get-position``, and every scheme's clients buildable; varying the
    number of sensors needs an evenly spaced ring and four logical sensors, one per side.

    Raises
    ------
    ModelLoadError
        One line naming the scenario file (or the model file) and the part that is missing
        or wrong; a configuration error, never a run's failure.
    """
    study = load_study(spec.scenario)
    with naming(study.scenario):
        sim, study, model, *_ = build(spec)
        ahead(model)
        bound = set(model.robot.bindings.values()) if model.robot is not None else set()
        lacking = [a for a in ("forward", "get-position") if a not in bound]
        if lacking:  # the navigation rule of both schemes: forward at rest, else feedback
            raise ValueError(f"model {model.name!r}: the timing study's navigation needs "
                             f"commands bound to {lacking!r} (Robot.bindings)")
        for name in study.schemes:
            if name != spec.scheme:
                build(dataclasses.replace(spec, scheme=name))
    del sim


def run(spec: RunSpec) -> dict[str, Any]:
    """Run one grid point with one seed and return its metrics (a JSON-able dict)."""
    sim, study, model, world, scheme, costs = build(spec)
    wall = time.perf_counter()
    sim.run(spec.until)
    wall = time.perf_counter() - wall
    records = sim.trace.records
    horizon = float(records[-1]["t"])
    decs = decisions(records)
    ring = ring_for(model)
    _, reaction = reactions(records, model, world, scheme, decs=decs)
    logical = logical_sizes(model)
    bound = (reaction_bound(scheme.bound, spec.sensors, sim.timing, costs, y_max=ring.y_max,
                            logical=logical)
             if scheme.bound is not None else None)
    return {
        "key": spec.key(study.scenario.name),
        "params": spec.params(),
        "replication": spec.replication,
        "seed": spec.replication,
        "until": spec.until,
        "horizon": horizon,
        "response_time": describe(execution_intervals(decs)),
        "reaction_latency": reaction,
        "bound": bound.as_dict() if bound is not None else None,
        "server": server_metrics(records, decs, sim.timing, horizon),
        "collisions": sum(1 for r in records if r["kind"] == "collision"),
        "costs": dataclasses.asdict(costs),
        "timing": sim.timing.as_dict(),
        "wall_seconds": round(wall, 6),
    }
