"""Experiment 3: the occupancy grid, its accuracy, the map builder and the monitor."""

from __future__ import annotations

import functools
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from des_robot.cli import main
from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.experiments.run import run_scenario
from des_robot.geometry import FiringSchedule, Obstacle, Pose, World
from des_robot.runtime import ClientDef, Position, Simulation
from des_robot.runtime import clients as builtin
from des_robot.runtime.avoidance import AvoidanceConfig
from des_robot.studies.mapping import (
    OccupancyGrid,
    accuracy,
    dilate,
    firing_poses,
    map_builder,
    monitor,
    straight_speeds,
)
from des_robot.studies.mapping.reports import grid_from_records, monitor_log

ROOT = Path(__file__).resolve().parent.parent
THETA = math.radians(11.0)
ROOM = World("room", shapely.box(0.0, 0.0, 6.0, 5.0),
             [Obstacle("box", shapely.box(3.5, 1.5, 4.5, 2.5))])


def test_a_reading_marks_its_arc_occupied_and_its_cone_free():
    g = OccupancyGrid.covering((0.0, 0.0, 4.0, 4.0), cell=0.1, theta=THETA)
    assert (g.nx, g.ny) == (40, 40)
    g.integrate(np.array([[0.5, 2.0]]), np.array([0.0]), np.array([2.0]), y_max=10.7)
    assert g.state_at(2.5, 2.0) == "occupied"
    assert g.state_at(2.45, 2.0 + 2.0 * math.sin(math.radians(9))) == "occupied"  # on the arc
    assert g.state_at(1.0, 2.0) == "free"
    assert g.state_at(3.0, 2.0) == "unknown"  # behind the hit: nothing known
    assert g.state_at(1.5, 2.5) == "unknown"  # outside the cone
    assert g.readings == 1


def test_no_echo_only_clears_up_to_the_trusted_range():
    g = OccupancyGrid.covering((0.0, 0.0, 6.0, 4.0), cell=0.1, theta=THETA, max_range=3.0)
    g.integrate(np.array([[0.2, 2.0]]), np.array([0.0]), np.array([10.7]), y_max=10.7)
    assert g.state_at(3.0, 2.0) == "free"
    assert g.state_at(3.4, 2.0) == "unknown"
    assert not (g.classes() == 1).any()


def test_grid_parameters_are_checked():
    with pytest.raises(ValueError, match="grid needs cell > 0"):
        OccupancyGrid(0.0, 0.0, 0.0, 10, 10, THETA)
    with pytest.raises(ValueError, match="grid needs l_occ > 0 > l_free"):
        OccupancyGrid(0.0, 0.0, 0.1, 10, 10, THETA, l_free=0.2)
    g = OccupancyGrid.covering((0.0, 0.0, 1.0, 1.0), theta=THETA)
    with pytest.raises(ValueError, match=r"\(2, 0.5\) is outside the grid"):
        g.state_at(2.0, 0.5)
    assert OccupancyGrid(**g.settings()).settings() == g.settings()


def test_a_perfect_map_scores_one():
    g = OccupancyGrid.covering(ROOM.bounds, cell=0.1, theta=THETA)
    from des_robot.studies.mapping import truth

    surface, free = truth(ROOM, g)
    g.logodds[surface] = 5.0
    g.logodds[free] = -5.0
    g.seen[:] = 1
    a = accuracy(g, ROOM)
    assert a["occupied_precision"] == a["occupied_recall"] == a["free_correct"] == 1.0
    assert a["coverage"] == 1.0
    assert a["free_in_obstacles"] == 0
    # a map that calls the inside of the box free is caught
    inside = ~surface & ~free
    g.logodds[inside] = -5.0
    assert accuracy(g, ROOM)["free_in_obstacles"] == int(inside.sum()) > 0


def test_dilate_grows_by_whole_cells():
    m = np.zeros((5, 5), dtype=bool)
    m[2, 2] = True
    assert int(dilate(m, 2).sum()) == 25
    assert int(dilate(m, 0).sum()) == 1


def test_firing_poses_go_back_along_the_heading():
    s = FiringSchedule(n=24, n_groups=4, y_max=10.7, v_s=343.0)
    pos = Position(2.0, 1.0, math.pi / 2, 10.05)
    poses = firing_poses(pos, 0.3, 10.0, s)
    assert len(poses) == 4
    first = 10.0 - s.cycle
    assert poses[0].y == pytest.approx(1.0 - 0.3 * (10.05 - first))
    assert poses[3].y == pytest.approx(1.0 - 0.3 * (10.05 - first - 3 * s.t_m))
    assert all(p.x == pytest.approx(2.0) for p in poses)
    assert firing_poses(pos, 0.0, 10.0, s)[0] == Pose(2.0, 1.0, math.pi / 2)


def room_run(labmate, until=40.0, seed=0, speeds=None):
    """Collision avoidance, the navigator, a monitor and a map builder in a small room."""
    sim = Simulation(labmate, ROOM, Pose(1.0, 1.0, 0.3), [], seed=seed)
    grid = OccupancyGrid.covering(ROOM.bounds, cell=0.1, theta=sim.ring.theta)
    ca = labmate.clients["collision-avoidance"]
    config = AvoidanceConfig(labmate.tables["table1"], labmate.inputs_of("table1"),
                             mirror=True)
    sim.add_client(ClientDef(ca, functools.partial(builtin.avoid_collisions, config=config)))
    sim.add_client(ClientDef(labmate.clients["navigator"], builtin.navigator))
    low = functools.partial(ClientSpec, kind=ClientKind.GENERAL_CONTROLLER, priority=10)
    sim.add_client(ClientDef(low("monitor"), monitor))
    sim.add_client(ClientDef(low("map-builder"), functools.partial(
        map_builder, grid=grid, ring=sim.ring, schedule=sim.schedule, v_r=sim.timing.v_r,
        batch=4, speeds=speeds)))
    sim.run(until)
    return sim, grid


def test_the_map_builder_learns_the_straight_motions_the_model_declares(labmate):
    assert straight_speeds(labmate) == {"IDLE": 0.0, "FORWARD": 1.0, "BACKWARD": -1.0}
    learned, _ = room_run(labmate)
    told, _ = room_run(labmate, speeds=straight_speeds(labmate))
    scans = [r for r in told.trace.records if r["kind"] == "map_scan"]
    assert scans
    assert learned.trace.records == told.trace.records
    # told that the robot never moves straight, it uses the scans at rest only
    still, _ = room_run(labmate, speeds={"IDLE": 0.0})
    assert len([r for r in still.trace.records if r["kind"] == "map_scan"]) < len(scans)


def test_monitor_and_map_builder_never_move_the_robot(labmate):
    sim, _grid = room_run(labmate)
    recs = sim.trace.records
    sent = {(r["client"], r["command"]) for r in recs if r["kind"] == "command"}
    assert ("monitor", "GET-POSITION") not in sent
    assert {c for c, _ in sent if c == "monitor"} == set()
    assert {cmd for c, cmd in sent if c == "map-builder"} == {"GET-POSITION"}
    mon = [r for r in recs if r["kind"] == "monitor"]
    assert mon
    assert all(r["message"].startswith(("obstacle close", "clear")) for r in mon)
    assert any(r["message"] == "obstacle close ahead" for r in mon)
    # messages alternate per sensor: close, clear, close, ...
    for name in {r["sensor"] for r in mon}:
        events = [r["event"] for r in mon if r["sensor"] == name]
        assert all(a != b for a, b in itertools.pairwise(events))
    assert "obstacle close ahead (LS-FRWD: f -> c)" in monitor_log(recs)


def test_the_trace_rebuilds_the_builders_map(labmate):
    sim, grid = room_run(labmate)
    rebuilt = grid_from_records(sim.trace.records, sim.ring)
    scans = sum(r["kind"] == "map_scan" for r in sim.trace.records)
    assert scans > 20
    # the builder integrates in batches of 4: the trace holds up to 3 more scans
    assert 0 <= rebuilt.readings - grid.readings < 4 * 24
    online = OccupancyGrid(**grid.settings())
    from des_robot.studies.mapping import integrate

    firsts = [r for r in sim.trace.records if r["kind"] == "map_scan"][: grid.readings // 24]
    integrate(online, sim.ring, sim.schedule.groups,
              [([Pose(*p) for p in r["poses"]], np.asarray(r["ranges"])) for r in firsts])
    assert np.array_equal(online.logodds, grid.logodds)


def test_map_builder_poses_are_where_the_robot_was(labmate):
    sim, _ = room_run(labmate)
    for r in [r for r in sim.trace.records if r["kind"] == "map_scan"][:40]:
        start = r["scan"] - sim.schedule.cycle
        for k, p in enumerate(r["poses"]):
            true = sim.driver.pose_at_time(start + k * sim.schedule.t_m) \
                if start + k * sim.schedule.t_m >= sim.driver.history[0].t0 else None
            if true is not None:
                assert (p[0], p[1]) == pytest.approx((true.x, true.y), abs=1e-6)


def test_the_map_builder_does_not_change_the_control(tmp_path):
    """Experiment 3 drives as experiment 1: its extra clients never win a window against a
    motion command and only delay nothing that matters (a map builder's GET-POSITION that
    opens a window just before a GO-FRWD delays it by one decision, a few milliseconds: the
    same motions, in the same order, within millimetres)."""
    # experiment 1 now reads a noisy sonar with its own figures (docs/simulation.md);
    # experiment 3 keeps the noiseless ones, so its control is compared with its own
    # collision avoidance and navigator alone
    from dataclasses import replace

    from des_robot.experiments.build import prepare
    from des_robot.experiments.scenario import load_scenario

    runs = {}
    sc = load_scenario(ROOT / "sim" / "experiment3.py")
    alone = replace(sc, clients=[c for c in sc.clients
                                 if c.name in ("collision-avoidance", "navigator")])
    for name, scenario in (("experiment1", alone), ("experiment3", sc)):
        prep = prepare(scenario, seed=0)
        prep.sim.run(120.0)
        runs[name] = [(r["x"], r["y"], r["v"], r["w"]) for r in prep.sim.trace.records
                      if r["kind"] == "motion"]
    assert len(runs["experiment1"]) > 10
    one, three = runs["experiment1"], runs["experiment3"]
    assert [m[2:] for m in three] == [m[2:] for m in one]
    gap = max(max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(one, three, strict=True))
    assert gap < 0.005


@pytest.mark.parametrize("world", ["lab", "hallway"])
def test_experiment3_writes_an_accurate_map(tmp_path, world):
    out = tmp_path / world
    result = run_scenario(ROOT / "sim" / "experiment3.py", out, world=world, until=200.0)
    assert {Path(p).name for p in result.extra} == {"map.png", "map.json", "monitor.log"}
    assert (out / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads((out / "map.json").read_text(encoding="utf-8"))
    a = data["accuracy"]
    assert a["occupied_precision"] > 0.8
    assert a["occupied_recall"] > 0.8
    assert a["free_correct"] > 0.85
    assert a["free_in_obstacles"] == 0
    assert data["scans_used"] > 0.2 * data["scans"]
    assert data["monitor"]["messages"] > 0
    log = (out / "monitor.log").read_text(encoding="utf-8")
    assert log.count("\n") == data["monitor"]["messages"] + 1


def test_cli_lists_the_maps(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    code = main(["run", "sim/experiment3.py", "--world", "hallway", "--until", "30",
                 "--out", str(tmp_path / "e3")])
    out = capsys.readouterr().out
    assert code == 0
    assert f"and {tmp_path / 'e3' / 'map.png'}" in out
    assert "map.json" in out
