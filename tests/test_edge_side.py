"""Which side of an approach's strips an edge is on: the paper's small turns either way.

Geometry first (the turn angle, from the repo's cone model and the analysis's rotated
footprint), then the side test on synthetic edges read with the ring's own scan, then
requests in simulation on placements drawn with a seed of their own (not the sweep's).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from des_robot.analysis.tolerance import SonarParams, max_rotation
from des_robot.core.loader import load_file
from des_robot.experiments.recipes import collision_avoidance
from des_robot.geometry import Pose, load_world
from des_robot.runtime import Timing
from des_robot.runtime.system import ring_for
from des_robot.studies.requests import Frame, Reading, Request, classify, fuse, sonar_params
from des_robot.studies.requests.doorway import placement, placements
from des_robot.studies.requests.edge import (
    MARGIN,
    edge_shift,
    side_angle_small,
    side_test,
    side_turn,
    strip_end,
)
from des_robot.studies.requests.trial import run_request

ROOT = Path(__file__).resolve().parent.parent
PARAMS = SonarParams(r=0.38)
SEED = 99  # placements of these tests; experiment 4's sweep uses seed 4


@pytest.fixture(scope="module")
def world():
    return load_world(ROOT / "sim" / "worlds" / "doorway.json")


@pytest.fixture(scope="module")
def ring(labmate):
    return ring_for(labmate)


@pytest.fixture(scope="module")
def params(labmate, ring):
    return sonar_params(ring, Timing.for_robot(labmate.robot), 0.05)


# -- the turn angle --------------------------------------------------------------------------

@pytest.mark.parametrize("y", [0.8, 1.5, 2.5])
@pytest.mark.parametrize("deg", [1.0, 3.0, 6.0])
def test_a_turn_moves_the_cone_edge_by_about_y_tan_phi_plus_the_apex_swing(y, deg):
    """s(phi) = r sin(phi) + (y + r(1 - cos phi)) tan(theta + phi) - y tan(theta): at first
    order phi (r + y / cos^2 theta); the apex's swing r phi is a fifth of it at 1.5 m."""
    phi = math.radians(deg)
    s = edge_shift(PARAMS, y, phi)
    theta, r = PARAMS.theta, PARAMS.r
    exact = r * math.sin(phi) + (y + r * (1 - math.cos(phi))) * math.tan(theta + phi) \
        - y * math.tan(theta)
    assert s == pytest.approx(exact, rel=1e-12)
    assert s == pytest.approx(phi * (r + y / math.cos(theta) ** 2), rel=0.03)
    assert s == pytest.approx(y * math.tan(phi) + r * math.sin(phi), rel=0.06)
    assert s > y * math.tan(phi)  # the apex's swing is on top of y tan(phi)
    # and the small-angle inverse gives back the turn
    assert side_angle_small(PARAMS, y, s) == pytest.approx(phi, rel=0.03)


def test_side_turn_is_the_smallest_turn_whose_cone_holds_the_strip_end(ring):
    back = Pose(2.0, 0.2, math.radians(80.0))
    first = Frame.of(ring, back, 0)
    pose = _approached(ring, back, 0.8)  # 0.8 m along transducer 0's axis
    for side in (-1, 1):
        end = strip_end(first, 2.3, ring.theta, side)
        phi = side_turn(ring, pose, 0, end, side)
        assert phi > 0

        def off(a: float, side: int = side, end: tuple[float, float] = end) -> float:
            f = Frame.of(ring, Pose(pose.x, pose.y, pose.heading - side * a), 0)
            lat, dep = f.local(end)
            return side * math.atan2(lat, dep)

        assert off(phi) == pytest.approx(ring.theta - MARGIN, abs=1e-9)
        assert off(phi * 0.99) > ring.theta - MARGIN
        # about the strip's width over (r + y'): the small-angle formula, margin aside
        dx = 0.8 * math.tan(ring.theta)
        small = side_angle_small(PARAMS, 1.5, dx) + MARGIN
        assert phi == pytest.approx(small, rel=0.15)


def test_no_turn_reaches_a_strip_almost_beside_the_sensor(ring):
    back = Pose(2.0, 0.0, math.radians(82.5))
    first = Frame.of(ring, back, 0)
    there = _approached(ring, back, 5.85)  # from 6 m to 0.15 m: the strip ends 70 degrees
    with pytest.raises(ValueError, match="no turn up to 60 degrees brings the point"):
        side_turn(ring, there, 0, strip_end(first, 6.0, ring.theta, -1), -1)


def test_a_strip_wider_than_one_turned_cone_takes_steps_within_max_rotation(ring, params):
    """From 2.5 m to 0.75 m the strips are 0.34 m wide, more than the 0.29 m the narrow cone
    spans: one turn could not cover a strip and keep it next to the approach's cone."""
    first = Frame.of(ring, Pose(2.0, 0.0, math.radians(82.5)), 0)
    axis = first.axis
    there = Pose(2.0 + 1.75 * math.cos(axis), 1.75 * math.sin(axis), math.radians(82.5))
    test = side_test(ring, params, there, 0, first, 2.5)
    assert len(test.left) == len(test.right) == 2
    step = max_rotation(params, 0.75 - 2.5 * (1 - math.cos(ring.theta)))
    assert all(abs(t) < step for t in test.turns()[:2])
    near = side_test(ring, params, Pose(2.0 + 0.7 * math.cos(axis), 0.7 * math.sin(axis),
                                        math.radians(82.5)), 0, first, 2.5)
    assert len(near.left) == len(near.right) == 1
    assert near.turns() == pytest.approx((near.left[0], -(near.left[0] + near.right[0])))


# -- the side test on synthetic edges, read with the ring's own cone model ------------------

def _reading(ring, world, pose, k=0):
    scan = ring.scan(world, pose)
    return Reading(Frame.of(ring, pose, k), float(scan.ranges[k]), k, 0.0)


def _approached(ring, pose, dy, k=0):
    axis = pose.heading + float(ring.angles[k])
    return Pose(pose.x + dy * math.cos(axis), pose.y + dy * math.sin(axis), pose.heading)


@pytest.mark.parametrize("jamb", ["west", "east"])
@pytest.mark.parametrize("frac", [0.62, 0.8, 0.97])
@pytest.mark.parametrize("dy", [0.6, 1.2])
def test_the_side_where_the_reading_changes_holds_the_edge(world, ring, params, jamb, frac, dy):
    """A doorway's corner left (west jamb) or right (east) of the axis, in the strip the
    approach's cone left: the turn towards it reads nearer (the corner), the other turn
    reads no nearer, and the fused claim is the one strip, holding the corner."""
    d = 2.2
    z, z_new = d * math.tan(ring.theta), (d - dy) * math.tan(ring.theta)
    offset = z_new + frac * (z - z_new)  # inside the strip, beyond the narrow cone
    place = placement(world, ring, jamb, d, offset)
    a = _reading(ring, world, place.start)
    assert a.y == pytest.approx(math.hypot(d, offset), abs=1e-6)  # the corner
    there = _approached(ring, place.start, dy)
    b = _reading(ring, world, there)
    assert classify(a.frame, a.y, b.frame, b.y, ring.theta) == "farther"
    test = side_test(ring, params, there, 0, a.frame, a.y)
    side = [_reading(ring, world, Pose(there.x, there.y, there.heading + h))
            for h in test.headings()]
    n_left = len(test.left)
    towards = side[:n_left] if jamb == "west" else side[n_left:]
    away = side[n_left:] if jamb == "west" else side[:n_left]
    assert any(classify(b.frame, b.y, t.frame, t.y, ring.theta) == "nearer" for t in towards)
    assert all(t.y > b.y - 0.01 or t.y > 3.0 for t in away)
    claim = fuse("approach", [a, b], params, side=side)
    assert claim.label == f"edge in the {'left' if jamb == 'west' else 'right'} strip"
    assert claim.contains(place.corner)
    assert claim.probability == 1.0
    # one strip of width dx at most (on the arc, whose ends curve back towards the apex,
    # the strip is up to about 1 % wider than on the flat footprint)
    dx = dy * math.tan(ring.theta)
    assert claim.span <= 1.02 * dx
    assert math.dist(claim.estimate(), place.corner) <= 1.02 * dx / 2
    # without the side test the same readings only give the two strips
    both = fuse("approach", [a, b], params)
    assert len(both.intervals) == 2
    assert both.contains(place.corner)


# -- in simulation, through the server, with collision avoidance -----------------------------

@pytest.fixture(scope="module")
def tuned():
    return load_file(ROOT / "sim" / "tuned.py").TUNED


@pytest.mark.parametrize("tol", [0.6, 0.4, 0.3])
def test_approach_with_the_side_test_meets_its_tolerance(labmate, world, ring, tuned, tol):
    """Placements of another seed than the sweep's: every answer holds the corner and is
    within half the tolerance of it; every edge is told to be on its jamb's side, by turns
    sent as the robot's own commands; the worst-case time bound holds."""
    places = placements(world, ring, 10, np.random.default_rng(SEED + int(tol * 10)))
    edges = 0
    for i, p in enumerate(places):
        req = Request(0, tolerance=tol, strategies=("approach",), standoff=0.7)
        trial = run_request(labmate, world, p.start, req, seed=i,
                            avoidance=collision_avoidance(**tuned))
        r = trial.record
        assert r is not None, trial.failure
        assert r["first_truth"] == pytest.approx(list(p.corner))
        assert r["within"], (i, r["label"])
        assert r["met"], (i, r["label"], r["error"])
        assert r["time"] <= r["expected_time"]
        assert r["edge_tolerance"] == pytest.approx(
            (r["readings"][0][1] - 0.5 * tol / math.tan(ring.theta)) * math.tan(ring.theta),
            rel=0.02)
        steps = [s for s in trial.records if s["kind"] == "plan_step"
                 and s.get("purpose") == "edge side"]
        if r["outcome"] == "farther":
            edges += 1
            assert r["label"] == f"edge in the {'left' if p.jamb == 'west' else 'right'} strip"
            turns = [s for s in steps if s["action"] == "turn"]
            assert turns
            assert all(s["status"] == "done" for s in turns)
            assert turns[0]["commands"][0].startswith("TURN-LEFT ")
            assert turns[-1]["commands"][0].startswith("TURN-RIGHT ")
        else:
            assert not steps
    assert edges >= 2  # the test is about edges: placements that lose the corner


def test_edge_side_false_keeps_the_two_strips(labmate, world, ring, tuned):
    p = placement(world, ring, "east", 2.3, 0.4)
    req = Request(0, tolerance=0.4, strategies=("approach",), standoff=0.7, edge_side=False)
    r = run_request(labmate, world, p.start, req, avoidance=collision_avoidance(**tuned)).record
    assert r is not None
    assert r["outcome"] == "farther"
    assert len(r["region"]["intervals"]) == 2
    assert r["within"]
    assert not r["met"]
    assert r["edge_tolerance"] is None


def test_edge_side_must_be_a_bool():
    with pytest.raises(ValueError, match="edge_side must be True or False, got 'yes'"):
        Request(0, tolerance=0.4, edge_side="yes")
