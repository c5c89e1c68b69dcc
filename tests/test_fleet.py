"""Fleets: robots in one environment see each other, touch each other, and trace per seed."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from des_robot.core.loader import load_model
from des_robot.experiments.build import build_simulation
from des_robot.experiments.fleet import run_fleet
from des_robot.experiments.recipes import navigator
from des_robot.experiments.resolve import resolved_run
from des_robot.experiments.scenario import Member, Scenario, load_scenario
from des_robot.geometry import Obstacle, Pose, World, footprint, pose_at
from des_robot.geometry.robot import body_for
from des_robot.runtime.fleet import Fleet
from des_robot.runtime.options import RunOptions
from des_robot.trace.records import RobotTrace, Trace

ROOT = Path(__file__).resolve().parent.parent
LABMATE = ROOT / "models" / "labmate.py"


@pytest.fixture(scope="module")
def model():
    return load_model(LABMATE)


def _room() -> World:
    return World("hall", shapely.box(-30.0, -30.0, 30.0, 30.0))


def _fleet(model, starts, clients=(), world=None):
    world = world or _room()
    shared = Trace()
    fleet = Fleet(world, trace=shared)
    for k, (name, pose) in enumerate(starts):
        run = resolved_run(model, world, pose, clients, seed=k,
                           options=RunOptions(record_scans=False))
        sim = build_simulation(run, trace=RobotTrace(name, shared), env=fleet.env)
        fleet.add(name, sim)
    return fleet


def test_a_standing_robot_is_seen_as_a_wall_would_be(model):
    fleet = _fleet(model, [("a", Pose(0.0, 0.0)), ("b", Pose(3.0, 0.0))])
    fleet.run(2.0)
    a = fleet.sims[0]
    seen = a.bus.current().copy()
    # the same readings as with b's footprint standing in the hall as an obstacle
    with_b = World("with-b", _room().boundary, [Obstacle("b", footprint(Pose(3.0, 0.0),
                                                                         body_for(model)))])
    np.testing.assert_allclose(seen, a.ring.ranges(with_b, Pose(0.0, 0.0)), atol=1e-12)
    assert seen.min() < 3.0  # b is in view
    # alone in the hall nothing is within y_max ahead
    alone = _fleet(model, [("a", Pose(0.0, 0.0))])
    alone.run(2.0)
    assert (alone.sims[0].bus.current() == a.ring.y_max).all()


def test_a_moving_robot_is_seen_where_it_is_at_each_firing(model):
    # b drives across a's front; every firing must see b's outline at the firing's instant
    fleet = _fleet(model, [("a", Pose(0.0, 0.0)), ("b", Pose(4.0, -3.0, math.pi / 2))],
                   clients=[navigator(period=0.7)])
    a, b = fleet.sims
    a.driver.stop = lambda: None  # a stays where it is: only b's motion matters here
    a.driver.go = lambda distance, direction: None
    a.driver.turn = lambda angle, direction: None
    fleet.run(12.0)
    t_now = fleet.env.now
    hall = _room()
    checked = 0
    for dt in np.linspace(0.0, 1.5, 7):
        t = t_now - dt
        pb = b.driver.pose_at_time(t)
        values = np.full(a.ring.n, a.ring.y_max)
        pose = a.driver.pose_at_time(t)
        a.ring.read_into(hall, [(pose, tuple(range(a.ring.n)))], values)
        fleet._sightings(0, [(t, pose, tuple(range(a.ring.n)))], values)
        with_b = World("with-b", hall.boundary, [Obstacle("b", footprint(pb))])
        expected = a.ring.ranges(with_b, pose)
        np.testing.assert_allclose(values, expected, atol=1e-9)
        checked += int((expected < a.ring.y_max).sum())
    assert checked > 0  # b was in view at some of those instants


def test_two_robots_driving_head_on_touch_and_both_are_named(model):
    fleet = _fleet(model, [("east", Pose(0.0, 0.0)), ("west", Pose(4.0, 0.0, math.pi))],
                   clients=[navigator(period=0.7)])
    fleet.run(20.0)
    east, west = fleet.sims
    hits_e = [r for r in east.trace.records if r["kind"] == "collision"]
    hits_w = [r for r in west.trace.records if r["kind"] == "collision"]
    assert len(hits_e) == 1
    assert len(hits_w) == 1
    assert fleet.contacts == 1
    assert hits_e[0]["other"] == "west"
    assert hits_w[0]["other"] == "east"
    assert hits_e[0]["robot"] == "east"
    assert hits_w[0]["robot"] == "west"
    assert hits_e[0]["side"] == "front"
    assert hits_w[0]["side"] == "front"
    # both front bumpers fired: each robot's controller stepped BUMP
    for sim in fleet.sims:
        assert [r["source"] for r in sim.trace.records if r["kind"] == "emergency"] == \
            ["front-bumper"]
    # the contact instant: the two faces met, nothing overlaps, the gap is below a micron
    t = hits_e[0]["t"]
    pe, pw = east.driver.pose_at_time(t), west.driver.pose_at_time(t)
    gap = footprint(pe).distance(footprint(pw))
    assert 0.0 <= gap < 1e-5
    assert not footprint(pe).intersects(footprint(pw))


def test_a_robot_turning_beside_another_touches_it_at_the_first_instant(model):
    from des_robot.geometry import Motion
    from des_robot.geometry.pair import pair_contact

    body = body_for(model)
    a, b = Pose(0.0, 0.0), Pose(0.9, 0.2)
    m = Motion.rotate(0.5)
    t = pair_contact(a, m, body, b, Motion(), body, 6.0)
    assert t is not None
    # brute force: no overlap before t, contact just after
    ts = np.linspace(0.0, t, 400)
    assert not any(footprint(pose_at(a, m, s), body).intersects(footprint(b, body))
                   for s in ts)
    assert footprint(pose_at(a, m, t + 1e-5), body).intersects(footprint(b, body))


def test_two_moving_robots_one_turning_touch_no_later_than_brute_force(model):
    from des_robot.geometry import Motion
    from des_robot.geometry.pair import pair_contact
    body = body_for(model)
    a, ma = Pose(0.0, 0.0), Motion.rotate(0.6)
    b, mb = Pose(2.0, 0.3, math.pi), Motion.translate(0.3)
    t = pair_contact(a, ma, body, b, mb, body, 10.0)
    ts = np.linspace(0.0, 10.0, 20001)
    first = next(s for s in ts if footprint(pose_at(a, ma, s), body).intersects(
        footprint(pose_at(b, mb, s), body)))
    assert t is not None
    assert first - 1e-3 <= t <= first
    assert not footprint(pose_at(a, ma, t), body).intersects(footprint(pose_at(b, mb, t),
                                                                        body))


def test_a_fleet_trace_is_the_same_byte_for_byte_per_seed(tmp_path):
    sc = load_scenario(ROOT / "sim" / "fleet.py", {"robots": 2, "per_lab": 2, "until": 40.0})
    texts = []
    for k, seed in enumerate((3, 3, 4)):
        out = tmp_path / f"run{k}"
        run_fleet(sc, out, seed=seed, plots=False)
        texts.append((out / "trace.jsonl").read_bytes())
    assert texts[0] == texts[1]
    assert texts[0] != texts[2]
    robots = {json.loads(line)["robot"] for line in texts[0].splitlines()}
    assert robots == {"r0000", "r0001"}


def test_the_fleet_summary_counts_each_contact_once(tmp_path):
    sc = Scenario(name="duel", model=str(LABMATE), world="lab", clients=[navigator()],
                  robots=[Member("east", (2.0, 2.4, 0.0)), Member("west", (6.0, 2.4, 180.0))],
                  until=20.0)
    summary, _ = run_fleet(sc, tmp_path / "duel", plots=True)
    assert summary["robots"] == 2
    assert summary["robot_robot"] == 1
    assert summary["pairs"][0]["robots"] == ["east", "west"]
    for name in ("east", "west"):
        own = json.loads((tmp_path / "duel" / "robots" / name / "summary.json").read_text())
        assert own["robot_robot"] == 1
        assert own["robot"] == name
        assert (tmp_path / "duel" / "robots" / name / "server.log").read_text()
    assert (tmp_path / "duel" / "trajectory.png").stat().st_size > 0


def test_robots_may_not_start_on_each_other(model):
    with pytest.raises(ValueError, match="starts on robot"):
        _fleet(model, [("a", Pose(0.0, 0.0)), ("b", Pose(0.5, 0.0))])


def test_two_members_of_one_name_are_refused():
    from des_robot.errors import DeclarationError

    with pytest.raises(DeclarationError, match="two robots are named 'r'"):
        Scenario(name="x", model="m.py", clients=[], robots=[Member("r", (0, 0)),
                                                             Member("r", (2, 2))])


def test_des_robot_run_writes_a_fleet_s_outputs(tmp_path, capsys):
    from des_robot.cli import main

    out = tmp_path / "f"
    code = main(["run", str(ROOT / "sim" / "fleet.py"), "--set", "robots=3", "--until", "10",
                 "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0
    assert "3 robots" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robots"] == 3
    assert sorted(summary["per_robot"]) == ["r0000", "r0001", "r0002"]
    for name in summary["per_robot"]:
        assert (out / "robots" / name / "server.log").is_file()
    assert (out / "trajectory.svg").is_file()


def test_head_on_in_a_narrow_corridor_is_a_backing_up_cycle_not_a_contact(tmp_path):
    sc = load_scenario(ROOT / "sim" / "fleet_corridor.py", {"until": 200.0})
    summary, _ = run_fleet(sc, tmp_path / "c", plots=False)
    assert summary["robot_robot"] == 0
    assert summary["robot_world"] == 0
    assert summary["stuck_robots"] == 2  # both go back and forth in a 0.6 m box
    east = json.loads((tmp_path / "c" / "robots" / "east" / "summary.json").read_text())
    assert east["distance"] > 30  # they keep moving: backing up and driving on


def test_the_run_s_seed_draws_the_fleet_s_starts_unless_set(tmp_path):
    path = ROOT / "sim" / "fleet.py"
    starts = {}
    for seed in (0, 1):
        sc = load_scenario(path, {"robots": 3, "per_lab": 3}, seed=seed)
        starts[seed] = [m.start for m in sc.robots]
    assert starts[0] != starts[1]  # --seed moves the drawn starts too
    # an explicit --set seed wins over --seed
    pinned = load_scenario(path, {"robots": 3, "per_lab": 3, "seed": 0}, seed=1)
    assert [m.start for m in pinned.robots] == starts[0]


def test_a_touch_where_no_bumper_is_stops_the_robot_without_done(model):
    """Issue 21, finding 2: a touch with no bumper is not the normal end of the motion."""
    from des_robot.experiments.recipes import custom
    from des_robot.geometry.contact import Touch

    def turner(ctx):
        msg = ctx.send("TURN-LEFT", 170)
        yield from ctx.outcome(msg)
        yield ctx.env.timeout(60.0)

    fleet = _fleet(model, [("a", Pose(0.0, 0.0))], clients=[custom("turner", turner, priority=5)])
    (sim,) = fleet.sims
    def touch():
        yield fleet.env.timeout(1.0)
        assert sim.controller.state == "LEFT"
        sim.driver.touch(Touch("left", math.pi / 2), "ghost")
    fleet.env.process(touch())
    fleet.run(3.0)
    (hit,) = [r for r in sim.trace.records if r["kind"] == "collision"]
    assert (hit["side"], hit["bumper"], hit["other"]) == ("left", None, "ghost")
    # no bumper on the left and the LABMATE declares no touch event: no FAULT, no DONE (the
    # turn did not run out), the robot at rest and no client's motion held any more
    assert not [r for r in sim.trace.records if r["kind"] == "broadcast"
                and r["command"] == "DONE"]
    assert sim.controller.state == "LEFT"
    assert sim.controller.mover is None
    assert not sim.driver.moving
