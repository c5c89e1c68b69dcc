"""Every scenario field reaches every front door: a run, a fleet, live, the timing study, the paper.

Each front door builds its run through the one resolver (``experiments/resolve.py``); before
it, each had its own copy, and the copies had drifted (a fleet ignored its supervisors, the
timing study dropped ``hold`` and ``faults``). One scenario sets every field away from its
default; each test builds the run the way its front door does and looks at what was built.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import pytest
from helpers import SilentTransport

from des_robot.experiments import seeds as seeds_module
from des_robot.experiments.build import prepare
from des_robot.experiments.fleet import prepare_fleet
from des_robot.experiments.scenario import load_scenario
from des_robot.geometry.sonar.noise import ProportionalGaussian
from des_robot.live.roles import LiveOptions, Node, RobotProcess, ServerProcess, Setup
from des_robot.studies.timing.runner import RunSpec, build

ROOT = Path(__file__).resolve().parent.parent

FIELDS = '''
import math
from des_robot import Scenario, collision_avoidance, navigator
from des_robot.experiments.scenario import Member
from des_robot.geometry.sonar.noise import ProportionalGaussian
from des_robot.runtime.faults import FaultOptions

scenario = Scenario(
    "fields", model={model!r}, world="lab", start="start", until=5.0,
    clients=[collision_avoidance(), navigator(period=0.5)],
    supervisors=["at-most-two-turns"], hold="reaction", stale="clear",
    faults=FaultOptions(max_age=5.0), noise=[ProportionalGaussian(0.02)],
    timing={{"server_window": 0.07}}, seed=7,{robots}
)
'''
"""Every field away from its default: the supervisor, hold, stale, faults, noise, timing, seed."""

EXPECTED_SEED = 7


def _write(tmp_path: Path, *, fleet: bool = False) -> Path:
    robots = ('\n    robots=[Member("a", "start"), Member("b", (9.2, 1.0, 0.0))],'
              if fleet else "")
    path = tmp_path / ("fleet.py" if fleet else "fields.py")
    path.write_text(FIELDS.format(model=str(ROOT / "models" / "labmate.py"), robots=robots),
                    encoding="utf-8")
    return path


@dataclasses.dataclass
class Built:
    """What a front door built for one robot: its server, plant, timing and seed."""

    server: Any
    noise: tuple[Any, ...]
    timing: Any
    seed: int


def _run(tmp_path: Path) -> Built:
    sim = prepare(load_scenario(_write(tmp_path))).sim
    return Built(sim.server, sim.plant.noise, sim.timing, sim.seed)


def _fleet(tmp_path: Path) -> Built:
    prep = prepare_fleet(load_scenario(_write(tmp_path, fleet=True)))
    sim = prep.fleet.sims[0]
    return Built(sim.server, sim.plant.noise, sim.timing, sim.seed)


def _live(tmp_path: Path) -> Built:
    opts = LiveOptions(str(_write(tmp_path)), str(tmp_path / "out"), transport="local")
    setup = Setup.load(opts)
    size = len(setup.names)
    srv = ServerProcess(Node(SilentTransport(0, size), setup, opts))
    robot = RobotProcess(Node(SilentTransport(1, size), setup, opts))
    return Built(srv.server, robot.plant.noise, setup.timing,
                 setup.seed)


def _timing(tmp_path: Path) -> Built:
    # a sweep's replication is its seed: run the scenario's seed as the replication
    spec = RunSpec(str(_write(tmp_path)), "distributed", 24, 0, EXPECTED_SEED, 5.0)
    sim, *_ = build(spec)
    return Built(sim.server, sim.plant.noise, sim.timing, sim.seed)


def _paper(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Built:
    built: list[Any] = []

    def spy(*args: Any, **kw: Any) -> Any:
        prep = prepare(*args, **kw)
        built.append(prep.sim)
        return prep

    # the report's tables over seeds run each seed through seeds.run_seeds
    monkeypatch.setattr(seeds_module, "prepare", spy)
    seeds_module.run_seeds(_write(tmp_path), "lab", [EXPECTED_SEED], until=1.0)
    (sim,) = built
    return Built(sim.server, sim.plant.noise, sim.timing, sim.seed)


DOORS = ["run", "fleet", "live", "timing", "paper"]

CHECKS = {
    "supervisors": lambda b: [name for name, _ in b.server.supervisors] == ["at-most-two-turns"],
    "hold": lambda b: b.server.hold == "reaction",
    "stale": lambda b: b.server.stale == "clear",
    "faults": lambda b: b.server.faults.max_age == 5.0,
    "noise": lambda b: [type(n) for n in b.noise] == [ProportionalGaussian]
    and b.noise[0].k == 0.02,
    "timing": lambda b: b.timing.server_window == 0.07 and b.server.timing.server_window == 0.07,
    "seed": lambda b: b.seed == EXPECTED_SEED,
}


@pytest.mark.parametrize("field", list(CHECKS))
@pytest.mark.parametrize("door", DOORS)
def test_every_scenario_field_is_in_effect_at_every_front_door(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, door: str, field: str) -> None:
    build_it = {"run": _run, "fleet": _fleet, "live": _live, "timing": _timing,
                "paper": lambda p: _paper(p, monkeypatch)}[door]
    built = build_it(tmp_path)
    assert CHECKS[field](built), f"{field} is not in effect in the {door} front door"


def test_a_front_door_refuses_a_field_it_cannot_honour(tmp_path: Path) -> None:
    from des_robot.errors import ModelLoadError

    fleet = _write(tmp_path, fleet=True)
    with pytest.raises(ModelLoadError, match=r"robots=: fleets do not run live"):
        Setup.load(LiveOptions(str(fleet), str(tmp_path / "out"), transport="local"))
    with pytest.raises(ModelLoadError, match=r"robots=: the timing study runs one robot"):
        build(RunSpec(str(fleet), "distributed", 24, 0, 0, 5.0))


def test_a_scenario_does_not_change_the_robots_figures(tmp_path: Path) -> None:
    from des_robot.errors import ModelLoadError

    path = _write(tmp_path)
    path.write_text(path.read_text(encoding="utf-8").replace(
        '{"server_window": 0.07}', '{"server_window": 0.07, "v_r": 0.9}'), encoding="utf-8")
    with pytest.raises(ModelLoadError, match=r"timing\['v_r'\]: the robot's Drive.speed is the "
                                             r"model's figure"):
        prepare(load_scenario(path))
    # a study's own variant of the robot may (the timing sweep's --vary v_r=...)
    sim, *_ = build(RunSpec(str(_write(tmp_path)), "distributed", 24, 0, 0, 5.0,
                            timing=(("v_r", 0.9),)))
    assert sim.timing.v_r == 0.9


def test_a_fleet_refuses_reports_and_live_refuses_shared_processors(tmp_path: Path) -> None:
    from des_robot.errors import ModelLoadError

    fleet = _write(tmp_path, fleet=True)
    fleet.write_text(fleet.read_text(encoding="utf-8").replace(
        "seed=7,", "seed=7, reports=[lambda prep, out: []],"), encoding="utf-8")
    with pytest.raises(ModelLoadError, match=r"reports=: reports are written from one robot"):
        prepare_fleet(load_scenario(fleet))
    single = _write(tmp_path)
    single.write_text(single.read_text(encoding="utf-8").replace(
        '{"server_window": 0.07}', '{"server_window": 0.07, "processors": 1}'),
        encoding="utf-8")
    assert prepare(load_scenario(single)).sim.cpu is not None  # the simulator models them
    with pytest.raises(ModelLoadError, match=r"timing\['processors'\]: a live run"):
        Setup.load(LiveOptions(str(single), str(tmp_path / "out"), transport="local"))
