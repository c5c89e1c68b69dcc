"""A fleet of one is the single-robot run; the fleet's sighting filter changes no reading."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from des_robot.core.loader import load_model
from des_robot.core.robot import Body
from des_robot.experiments.build import build_simulation, prepare
from des_robot.experiments.fleet import prepare_fleet
from des_robot.experiments.recipes import navigator
from des_robot.experiments.resolve import resolved_run
from des_robot.experiments.scenario import Member, load_scenario
from des_robot.geometry import Obstacle, Pose, World, footprint
from des_robot.geometry.movers import Mover
from des_robot.geometry.robot import body_for
from des_robot.runtime.fleet import Fleet
from des_robot.runtime.options import RunOptions
from des_robot.trace.records import RobotTrace, Trace

ROOT = Path(__file__).resolve().parent.parent
UNTIL = 60.0


def _plain(records, drop=("robot",)):
    return [{k: v for k, v in r.items() if k not in drop} for r in records]


@pytest.mark.parametrize("seed", [0, 3])
def test_a_fleet_of_one_gives_the_single_run_s_trace(seed):
    sc = load_scenario(ROOT / "sim" / "experiment1.py")
    one = prepare(sc, seed=seed, trace=Trace())
    one.sim.run(UNTIL)
    fleet_sc = dataclasses.replace(sc, robots=[Member("robot", start=sc.start)])
    prep = prepare_fleet(fleet_sc, seed=seed, trace=Trace())
    prep.fleet.run(UNTIL)
    single = one.sim.trace.records
    fleet = prep.fleet.sims[0].trace.records
    # the fleet adds the robot's name to each record and writes no scan records (docs/fleet.md)
    assert all(r["robot"] == "robot" for r in fleet)
    single = [r for r in single if r["kind"] != "scan"]
    assert len(single) > 100
    assert _plain(fleet) == single


def _room() -> World:
    return World("hall", shapely.box(-30.0, -30.0, 30.0, 30.0),
                 movers=[Mover("cart", Body(((-0.3, -0.3), (0.3, -0.3), (0.3, 0.3),
                                             (-0.3, 0.3))),
                               ((0.0, 3.0), (0.0, -20.0)), (0.4,))])


def test_sighting_filter_keeps_every_reading_of_robots_and_movers_firing_together():
    model = load_model(ROOT / "models" / "labmate.py")
    world = _room()
    fleet = Fleet(world, trace=Trace())
    starts = [("a", Pose(0.0, 0.0)), ("b", Pose(10.0, 0.0, math.pi)),
              ("c", Pose(-12.0, 0.0))]
    for k, (name, pose) in enumerate(starts):
        run = resolved_run(model, world, pose, [navigator(period=0.7)], seed=k,
                           options=RunOptions(record_scans=False))
        sim = build_simulation(run, trace=RobotTrace(name, fleet.trace), env=fleet.env)
        fleet.add(name, sim)
    for sim in fleet.sims:  # they stand: the readings below are known exactly
        sim.driver.go = lambda distance, direction: None
        sim.driver.turn = lambda angle, direction: None
    fleet.run(4.0)
    n = len(fleet.sims)
    t = fleet.env.now - 0.1
    cart = fleet.tracks[0]
    lowered = 0
    for i, sim in enumerate(fleet.sims):
        ring = sim.ring
        firings = [(t, sim.driver.pose_at_time(t), tuple(range(ring.n)))]
        # a and b fire at the same instant and see each other and the cart
        values = np.full(ring.n, ring.y_max)
        ring.read_into(world, [(p, g) for _, p, g in firings], values)
        before = values.copy()
        fleet._sightings(i, firings, values)
        # every other robot and the mover as walls, read the plain way: the same bits
        others = [Obstacle(fleet.names[j], footprint(fleet.sims[j].driver.pose_at_time(t),
                                                     body_for(model)))
                  for j in range(n) if j != i]
        others.append(Obstacle("cart", cart.footprint_at(t)))
        with_all = World("with", world.boundary, others)
        expected = np.minimum(before, ring.ranges(with_all, firings[0][1]))
        np.testing.assert_array_equal(values, expected)
        lowered += int((values < before).sum())
    assert lowered > 0  # a and b saw each other or the cart
    # with every reading 1 m, b (10 m off) and c (12 m) are ruled out by the bound alone
    # (their poses are not computed); the mover always goes to the exact test
    a = fleet.sims[0]
    short = [(t, a.driver.pose_at_time(t), tuple(range(a.ring.n)))]
    kept = [ref[0] for ref in fleet._candidates(0, short, np.full(a.ring.n, 1.0),
                                                 a.ring.mount_radius)]
    assert kept == [n]
    full = [ref[0] for ref in fleet._candidates(0, short, before, a.ring.mount_radius)]
    assert {1, n} <= set(full)  # with the readings as they were, b and the cart may be seen
    # a reading that is not a number gives no bound: every robot goes to the exact test
    odd = np.full(a.ring.n, 1.0)
    odd[3] = np.nan
    assert [ref[0] for ref in fleet._candidates(0, short, odd, a.ring.mount_radius)] == \
        [ref[0] for ref in sorted(fleet._seen_ref[0] + fleet._seen_movers[0])]
