"""Movers: the world format and its schema, refusals, sensing and touching a moving obstacle."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from des_robot.cli import main
from des_robot.core.loader import load_model
from des_robot.core.robot import Body
from des_robot.errors import InvalidWorld
from des_robot.geometry import Motion, Obstacle, Pose, World
from des_robot.geometry.movers import Mover
from des_robot.geometry.pair import pair_contact
from des_robot.geometry.robot import body_for
from des_robot.geometry.world_io import _MOVER_KEYS, load_world, schema, world_from_dict
from des_robot.runtime.fleet import Fleet, with_movers
from des_robot.runtime.system import Simulation
from des_robot.trace.trajectory import mover_paths, plot_trajectory

ROOT = Path(__file__).resolve().parent.parent
LABMATE = ROOT / "models" / "labmate.py"
WORKSHOP = ROOT / "sim" / "worlds" / "workshop.json"


@pytest.fixture(scope="module")
def model():
    return load_model(LABMATE)


def _room(movers=(), obstacles=()) -> World:
    return World("room", shapely.box(0.0, 0.0, 12.0, 6.0), obstacles, movers=movers)


def _cart(**kw) -> Mover:
    args = {"name": "cart", "body": Body.rectangle(0.8, 0.6),
            "path": ((0.6, 3.0), (10.0, 3.0)), "speeds": (0.8,), "start": 1.0}
    args.update(kw)
    return Mover(**args)


def _sim(model, world) -> Simulation:
    sim = Simulation(model, world, Pose(3.0, 3.0, 0.0))
    sim.movers = with_movers(sim)
    return sim


# -- the format ------------------------------------------------------------------------------

DOC = {"name": "aisle", "boundary": [[0, 0], [12, 0], [12, 4], [0, 4]],
       "poses": {"start": [3, 2, 0]},
       "movers": [{"name": "cart", "kind": "cart", "box": [0.8, 0.6],
                   "path": [[0.6, 2], [10, 2], [10, 3]], "speed": [0.8, 0.5], "start": 1,
                   "stop": 30, "on_contact": "continue"},
                  {"name": "person", "circle": 0.25, "path": [[6, 0.5], [6, 3.5]],
                   "speed": 1.2, "loop": True}]}


def test_movers_load_from_the_world_format_and_walk_their_paths():
    w = world_from_dict(DOC)
    cart, person = w.movers
    assert cart.kind == "cart"
    assert cart.on_contact == "continue"
    assert cart.stop == 30.0
    assert cart.speeds == (0.8, 0.5)
    assert person.speeds == (1.2, 1.2)
    assert cart.position_at(0.5) == (0.6, 2.0)  # waits for its start
    x, y = cart.position_at(1.0 + 4.7 / 0.8)
    assert math.isclose(x, 5.3)
    assert y == 2.0
    assert cart.position_at(29.0)[0] == 10.0
    assert cart.position_at(100.0) == \
        cart.position_at(30.0)
    # the loop walks back to its first waypoint and round again
    lap = 2 * 3.0 / 1.2
    assert np.allclose(person.position_at(lap + 1.0), person.position_at(1.0))
    assert math.isclose(person.body.radius, 0.25)
    again = world_from_dict(w.to_dict())  # the round trip keeps every field
    assert again.movers == w.movers


def test_units_scale_a_movers_lengths_and_speeds():
    doc = copy.deepcopy(DOC)
    doc["units"] = "cm"
    doc["boundary"] = [[0, 0], [1200, 0], [1200, 400], [0, 400]]
    doc["poses"] = {"start": [300, 200, 0]}
    doc["movers"] = [{"name": "cart", "box": [80, 60], "path": [[60, 200], [1000, 200]],
                      "speed": 80}]
    cart = world_from_dict(doc).movers[0]
    assert cart.path == ((0.6, 2.0), (10.0, 2.0))
    assert cart.speeds == (0.8,)
    assert math.isclose(cart.body.radius, 0.5)


def test_the_schema_names_every_mover_key_and_accepts_the_shipped_worlds():
    jsonschema = pytest.importorskip("jsonschema")
    s = schema()
    assert set(s["properties"]["movers"]["items"]["properties"]) == _MOVER_KEYS
    jsonschema.validate(json.loads(WORKSHOP.read_text()), s)
    jsonschema.validate(DOC, s)
    bad = copy.deepcopy(DOC)
    bad["movers"][0]["speed"] = 0
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, s)
    both = copy.deepcopy(DOC)
    both["movers"][1]["box"] = [1, 1]  # two outlines
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(both, s)


def test_bad_movers_are_refused_with_every_problem_named():
    doc = {"name": "bad", "boundary": [[0, 0], [12, 0], [12, 4], [0, 4]],
           "obstacles": [{"name": "bench", "polygon": [[5, 1], [6, 1], [6, 3], [5, 3]]}],
           "poses": {"start": [1, 2, 0]},
           "movers": [
               {"name": "a", "box": [0.8, 0.6], "path": [[3, 2]], "speed": 1},
               {"name": "b", "box": [0.8, 0.6], "path": [[3, 0.6], [9, 0.6]], "speed": -1},
               {"name": "c", "circle": 0.2, "path": [[3, 3.5], [9, 3.5]], "speed": 1,
                "start": 5, "stop": 2},
               {"name": "d", "circle": 0.3, "path": [[2, 2], [9, 2]], "speed": 1},
               {"name": "e", "circle": 0.3, "box": [1, 1], "path": [[3, 3], [4, 3]],
                "speed": 1},
               {"name": "f", "circle": 0.2, "path": [[8, 3.5], [8, 3.5]], "speed": 1,
                "on_contact": "bounce", "colour": "red"},
               {"name": "g", "polygon": [[1, 1], [2, 1], [2, 2]], "path": [[8, 1], [9, 1]],
                "speed": 1},
               {"name": "bench", "circle": 0.2, "path": [[1, 2], [4, 2]], "speed": 1},
               {"name": "h", "circle": 0.3, "path": [[3.2, 3.5], [3.2, 1.5]], "speed": 1},
               {"name": "i", "circle": 0.3, "path": [[3.4, 3.4], [3.4, 1.4]], "speed": 1},
           ]}
    with pytest.raises(InvalidWorld) as err:
        world_from_dict(doc)
    text = "\n".join(err.value.problems)
    for expected in (
        "movers[0] ('a').path: must be a list of at least 2",
        "movers[1] ('b').speed: must be > 0",
        "mover 'c': stop must be after start (5 s)",
        "mover 'd': leg 0 runs through an obstacle",
        "movers[4] ('e'): give exactly one outline",
        "movers[5] ('f'): unknown keys ['colour']",
        "movers[5] ('f').on_contact",
        "movers[6] ('g').polygon",
        "mover name 'bench' is also an obstacle's",
        "mover 'bench': starts on pose 'start'",
        "movers 'h' and 'i' start on each other",
    ):
        assert expected in text, (expected, text)
    assert "leg 0 goes nowhere" in world_from_dict_problems(
        {**doc, "movers": [{"name": "f", "circle": 0.2, "path": [[8, 3.5], [8, 3.5]],
                            "speed": 1}]})


def world_from_dict_problems(doc) -> str:
    with pytest.raises(InvalidWorld) as err:
        world_from_dict(doc)
    return "\n".join(err.value.problems)


def test_a_bad_mover_file_is_one_line_per_problem_at_the_command_line(tmp_path, capsys):
    doc = copy.deepcopy(DOC)
    doc["movers"][0]["speed"] = [0.8, 0.0]
    path = tmp_path / "aisle.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InvalidWorld) as err:
        load_world(path)
    assert "movers[0] ('cart').speed: must be > 0" in str(err.value)


def test_des_robot_worlds_lists_the_movers(capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    assert main(["worlds"]) == 0
    out = capsys.readouterr().out
    line = next(row for row in out.splitlines() if row.startswith("workshop"))
    assert "1 movers (cart)" in line


# -- sensing ---------------------------------------------------------------------------------

def test_the_ring_sees_a_mover_at_the_firing_instant_as_a_static_obstacle_there(model):
    """Readings of a firing at t equal those of a static obstacle where the mover is at t."""
    cart = _cart(path=((8.0, 0.8), (8.0, 5.2)), speeds=(0.9,), start=0.5)
    sim = _sim(model, _room([cart]))
    sim.env.run(until=4.0)
    group = list(range(sim.ring.n))
    for t in (1.3, 2.71, 3.5):
        moving = np.full(sim.ring.n, np.nan)
        sim.plant.readings([(t, group)], moving)
        x, y = cart.position_at(t)
        static = _room(obstacles=[Obstacle("cart-at-t", cart.outline(x, y))])
        other = Simulation(model, static, Pose(3.0, 3.0, 0.0))
        fixed = np.full(other.ring.n, np.nan)
        other.plant.readings([(0.0, group)], fixed)
        assert np.allclose(moving, fixed, atol=1e-9), t
    # and the readings do change as it walks: the front transducer's at 1.3 s and 2.71 s
    early, late = np.full(sim.ring.n, np.nan), np.full(sim.ring.n, np.nan)
    sim.plant.readings([(1.3, group)], early)
    sim.plant.readings([(2.71, group)], late)
    assert not np.allclose(early, late)


def test_a_mover_that_waits_then_leaves_opens_the_robots_front(model):
    """The deadlock's "external help": an obstacle in front that moves away at t = T."""
    block = Mover("helper", Body.rectangle(0.6, 1.0), ((4.2, 3.0), (4.2, 5.4)), (0.5,),
                  start=3.0)
    sim = _sim(model, _room([block]))
    sim.env.run(until=9.0)
    front = int(np.argmin(np.abs(np.angle(np.exp(1j * sim.ring.angles)))))
    group = [front]
    before, after = np.full(sim.ring.n, np.nan), np.full(sim.ring.n, np.nan)
    sim.plant.readings([(2.9, group)], before)
    sim.plant.readings([(8.5, group)], after)
    assert before[front] < 1.0 < after[front]
    recs = [r for r in sim.trace.records if r["kind"] == "mover"]
    assert [(r["t"], r["v"]) for r in recs] == [(0.0, 0.0), (3.0, 0.5), (7.8, 0.0)]
    assert sim.movers.mover("helper").position(2.99) == (4.2, 3.0)


# -- touching --------------------------------------------------------------------------------

def test_contact_with_a_mover_is_at_the_time_pair_contact_predicts(model):
    cart = _cart()
    sim = _sim(model, _room([cart]))
    sim.env.run(until=10.0)
    hit = [r for r in sim.trace.records if r["kind"] == "collision"]
    assert len(hit) == 1
    body = body_for(model)
    expected = 1.0 + pair_contact(Pose(3.0, 3.0, 0.0), Motion.translate(0.0), body,
                                  Pose(0.6, 3.0, 0.0), Motion.translate(0.8), cart.body, 60.0)
    # the cart's front (0.6 + 0.4) meets the robot's back (3 - 0.381) after 1.619 m
    assert math.isclose(expected, 1.0 + (3.0 - 0.381 - 1.0) / 0.8, abs_tol=1e-5)
    assert math.isclose(hit[0]["t"], expected, abs_tol=1e-6)
    assert hit[0]["other"] == "cart"
    assert hit[0]["side"] == "back"
    assert hit[0]["bumper"] == "back"
    assert any(r["kind"] == "emergency" and r["t"] == hit[0]["t"] for r in sim.trace.records)
    stop = [r for r in sim.trace.records if r["kind"] == "mover"][-1]
    assert stop["v"] == 0.0
    assert stop["other"] == "robot"
    assert stop["t"] == hit[0]["t"]
    # it stopped where it touched: it stays there
    assert math.isclose(sim.movers.mover("cart").position(9.0)[0], 0.6 + 0.8 * (
        hit[0]["t"] - 1.0), abs_tol=1e-9)


def test_a_mover_that_keeps_going_touches_once_on_the_side(model):
    person = Mover("person", Body.regular(0.25, 16), ((3.0, 0.5), (3.0, 5.5)), (0.7,),
                   on_contact="continue")
    sim = _sim(model, _room([person]))
    sim.env.run(until=12.0)
    hit = [r for r in sim.trace.records if r["kind"] == "collision"]
    assert len(hit) == 1
    assert hit[0]["side"] == "right"
    assert hit[0]["bumper"] is None
    # it walked on to the end of its path, through where the robot stands
    assert sim.movers.mover("person").position(11.0) == (3.0, 5.5)
    assert sim.movers.mover_contacts == 1


def test_a_mover_may_not_start_on_the_robot(model):
    cart = _cart(path=((3.2, 3.0), (9.0, 3.0)))
    with pytest.raises(ValueError, match="mover 'cart' starts on robot 'robot'"):
        _sim(model, _room([cart]))


def test_a_fleet_of_two_robots_and_a_mover(model):
    """Fleet.run moves the world's movers too; the contact names the mover."""
    from des_robot.trace.records import RobotTrace, Trace
    world = _room([_cart()])
    shared = Trace()
    fleet = Fleet(world, env=None, trace=shared)
    for name, start in (("r0", Pose(3.0, 3.0, 0.0)), ("r1", Pose(9.0, 1.0, math.pi / 2))):
        fleet.add(name, Simulation(model, world, start, env=fleet.env,
                                   trace=RobotTrace(name, shared)))
    fleet.run(8.0)
    hits = [r for sim in fleet.sims for r in sim.trace.records if r["kind"] == "collision"]
    assert [(r["robot"], r["other"]) for r in hits] == [("r0", "cart")]
    assert [r["mover"] for r in shared.records if r["kind"] == "mover"] == ["cart"] * 3
    assert fleet.mover_contacts == 1
    assert fleet.contacts == 0


def test_without_movers_a_single_run_is_untouched(model):
    sim = Simulation(model, _room(), Pose(3.0, 3.0, 0.0))
    assert with_movers(sim) is None
    assert sim.sightings is None


def test_the_trajectory_draws_the_walked_path(model, tmp_path):
    cart = _cart(on_contact="stop")
    sim = _sim(model, _room([cart]))
    sim.run(10.0)
    walked = mover_paths(sim.trace.records)
    assert walked["cart"][0] == (0.6, 3.0)
    assert math.isclose(walked["cart"][-1][0],
                                                            3.0 - 0.381 - 0.4, abs_tol=1e-5)
    drawn = plot_trajectory(sim.world, sim.trace.records, [tmp_path / "with.svg"])[0]
    static = [r for r in sim.trace.records if r["kind"] != "mover"]
    bare = plot_trajectory(sim.world, static, [tmp_path / "without.svg"])[0]
    assert drawn.read_bytes() != bare.read_bytes()


def test_a_script_moves_a_mover_while_the_run_goes(model):
    """The scenario hook: ``go`` replaces a mover's path from now on."""
    cart = _cart(path=((8.0, 1.0), (8.0, 5.0)), speeds=(0.5,), start=100.0)  # it waits
    sim = _sim(model, _room([cart]))
    track = sim.movers.mover("cart")

    def script():
        yield sim.env.timeout(2.0)
        track.go([(6.0, 3.0), (3.0, 3.0)], 1.0)  # round to the robot's front, then into it

    sim.env.process(script())
    sim.env.run(until=12.0)
    recs = [r for r in sim.trace.records if r["kind"] == "mover"]
    assert [(r["t"], r["v"]) for r in recs[:2]] == [(0.0, 0.0), (2.0, 1.0)]
    assert math.isclose(recs[2]["t"], 2.0 + math.hypot(2.0, 2.0))
    assert (recs[2]["x"], recs[2]["y"]) == (6.0, 3.0)
    assert math.isclose(recs[2]["heading"], math.pi, abs_tol=1e-9)
    hit = [r for r in sim.trace.records if r["kind"] == "collision"]
    assert len(hit) == 1
    # its left end (x - 0.4) meets the robot's front (3.381) after 6 - 3.781 m
    assert math.isclose(hit[0]["t"], recs[2]["t"] + (6.0 - 0.4 - 3.381), abs_tol=1e-5)
    assert hit[0]["other"] == "cart"
    assert hit[0]["side"] == "front"  # the box's left end meets the robot's front
    assert track.halted == "robot"
    with pytest.raises(InvalidWorld, match="must be > 0"):
        track.go([(5.0, 1.0)], 0.0)
