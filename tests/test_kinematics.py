"""Kinematics: poses, the LABMATE footprint, motion primitives, swept regions, first contact."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from des_robot.geometry import (
    LABMATE,
    Body,
    Motion,
    Obstacle,
    Pose,
    World,
    first_contact,
    footprint,
    footprints,
    pose_at,
    random_free_poses,
    swept,
)
from des_robot.geometry.kinematics import wrap_angle

HALF = LABMATE.length / 2  # 0.381 m
R = LABMATE.radius  # centre to corner


def wall_world(x0, thickness=0.01, half_height=2.0):
    """A big room with one thin vertical wall at x0 .. x0 + thickness."""
    wall = Obstacle("wall", shapely.box(x0, -half_height, x0 + thickness, half_height))
    return World("thin", shapely.box(-60, -60, 60, 60), [wall])


def dense_union(pose, motion, duration, k=721, body=LABMATE):
    ts = np.linspace(0.0, duration, k)
    return [footprint(pose_at(pose, motion, float(t)), body) for t in ts]


# --- poses, bodies, motions ----------------------------------------------------------------------


def test_pose_checks_its_fields():
    assert Pose(1, 2).heading == 0.0
    with pytest.raises(TypeError, match=r"Pose\.x must be a number, got str"):
        Pose("1", 2.0)
    with pytest.raises(TypeError, match=r"Pose\.heading must be a number, got bool"):
        Pose(1.0, 2.0, True)
    with pytest.raises(ValueError, match=r"Pose\.y must be finite, got nan"):
        Pose(1.0, math.nan)


def test_labmate_body_is_a_30_inch_square():
    assert LABMATE.length == pytest.approx(30 * 0.0254)
    assert LABMATE.width == LABMATE.length
    assert LABMATE.radius == pytest.approx(math.hypot(0.381, 0.381))
    with pytest.raises(ValueError, match=r"Body\.rectangle\.width must be > 0, got -1"):
        Body.rectangle(0.5, -1)


def test_motion_is_translation_or_rotation():
    assert Motion.translate(-0.2) == Motion(v=-0.2)
    assert Motion.rotate(0.3).kind == "rotate"
    with pytest.raises(ValueError, match=r"Motion\(v=0\.5, w=0\.1\) combines translation"):
        Motion(0.5, 0.1)
    with pytest.raises(ValueError, match=r"Motion\.v must be finite"):
        Motion(math.inf)


def test_footprint_is_centred_and_oriented():
    body = Body.rectangle(1.0, 0.5)
    fp = footprint(Pose(2.0, 3.0, math.pi / 2), body)
    assert fp.area == pytest.approx(0.5)
    assert (fp.centroid.x, fp.centroid.y) == pytest.approx((2.0, 3.0))
    assert fp.bounds == pytest.approx((1.75, 2.5, 2.25, 3.5))  # long side along the heading


def test_footprints_match_footprint():
    rng = np.random.default_rng(0)
    xy, h = rng.uniform(-5, 5, (20, 2)), rng.uniform(-4, 4, 20)
    many = footprints(xy, h)
    for (x, y), a, poly in zip(xy, h, many, strict=True):
        assert poly.equals(footprint(Pose(float(x), float(y), float(a))))


def test_pose_at_closed_form():
    p = Pose(1.0, 2.0, math.radians(30))
    q = pose_at(p, Motion.translate(0.5), 4.0)
    assert (q.x, q.y, q.heading) == pytest.approx((1 + 2 * math.cos(p.heading),
                                                   2 + 2 * math.sin(p.heading), p.heading))
    r = pose_at(p, Motion.rotate(-0.25), 2.0)
    assert (r.x, r.y, r.heading) == (1.0, 2.0, pytest.approx(p.heading - 0.5))
    assert pose_at(p, Motion(), 9.0) == p


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-5, 5), st.floats(-5, 5), st.floats(-4, 4),
    st.sampled_from(["translate", "rotate"]), st.floats(-2, 2), st.floats(0, 3), st.floats(0, 3),
)
def test_pose_at_composes(x, y, h, kind, speed, t1, t2):
    m = Motion.translate(speed) if kind == "translate" else Motion.rotate(speed)
    p = Pose(x, y, h)
    a = pose_at(pose_at(p, m, t1), m, t2)
    b = pose_at(p, m, t1 + t2)
    assert (a.x, a.y, a.heading) == pytest.approx((b.x, b.y, b.heading), abs=1e-9)


# --- swept regions ----------------------------------------------------------------------------


def test_swept_translation_is_exact():
    p = Pose(0.0, 0.0, math.radians(20))
    region = swept(p, Motion.translate(-0.8), 2.5)
    assert region.area == pytest.approx(LABMATE.width * (LABMATE.length + 2.0))
    assert all(region.buffer(1e-9).covers(f) for f in dense_union(p, Motion.translate(-0.8), 2.5))
    union = shapely.union_all(dense_union(p, Motion.translate(-0.8), 2.5, k=50))
    assert region.symmetric_difference(union).area < 1e-9


@pytest.mark.parametrize("angle_deg", [3.0, 37.0, 89.0, 90.0, 140.0, 200.0, 359.0, -75.0, -250.0])
def test_swept_rotation_contains_every_intermediate_footprint(angle_deg):
    p = Pose(1.0, -2.0, 0.4)
    m = Motion.rotate(math.copysign(0.5, angle_deg))
    duration = abs(math.radians(angle_deg)) / 0.5
    region = swept(p, m, duration)
    samples = dense_union(p, m, duration)
    assert all(region.buffer(1e-9).covers(f) for f in samples)
    # Tight as well: only the tangent-polygon excess and the slivers between samples remain.
    assert region.area <= shapely.union_all(samples).area * 1.005


def test_swept_full_turn_is_the_disc():
    region = swept(Pose(0.0, 0.0), Motion.rotate(1.0), 7.0)
    assert region.area == pytest.approx(math.pi * R * R, rel=2e-3)
    assert region.buffer(1e-9).covers(shapely.Point(0, 0).buffer(R, quad_segs=64))


def test_swept_checks_its_arguments():
    with pytest.raises(ValueError, match="duration must be >= 0, got -1"):
        swept(Pose(0, 0), Motion.translate(1.0), -1.0)
    with pytest.raises(ValueError, match=r"arc_step must be in \(0, 45\] degrees, got 90"):
        swept(Pose(0, 0), Motion.rotate(1.0), 1.0, arc_step=math.pi / 2)
    assert swept(Pose(0, 0), Motion.rotate(1.0), 0.0).equals(footprint(Pose(0, 0)))


# --- first contact ---------------------------------------------------------------------------


def test_fast_motion_cannot_pass_a_thin_wall():
    world = wall_world(4.0, thickness=0.01)
    p, m, duration = Pose(0.0, 0.0), Motion.translate(10.0), 5.0
    # Both ends are free: sampling the motion's end points alone would miss the wall.
    assert not world.collides(footprint(p))
    assert not world.collides(footprint(pose_at(p, m, duration)))
    t = first_contact(world, p, m, duration, tol=1e-6)
    exact = (4.0 - HALF) / 10.0
    assert t is not None
    assert t <= exact <= t + 1e-6
    assert not world.collides(footprint(pose_at(p, m, t)))  # returned time is still free


def test_backward_motion_hits_a_wall_behind():
    world = wall_world(-3.0, thickness=0.01)
    t = first_contact(world, Pose(0.0, 0.0), Motion.translate(-2.0), 50.0, tol=1e-7)
    assert t == pytest.approx((3.0 - 0.01 - HALF) / 2.0, abs=1e-7)


def test_rotation_contact_time_is_analytic():
    world = wall_world(0.5, thickness=0.01, half_height=1.0)
    w = 2.0
    t = first_contact(world, Pose(0.0, 0.0), Motion.rotate(w), 10.0, tol=1e-7)
    # The corner at -45 degrees swings towards +x until its x reaches 0.5.
    exact = (math.pi / 4 - math.acos(0.5 / R)) / w
    assert t is not None
    assert t <= exact <= t + 1e-7


def test_full_turn_between_two_events_still_hits():
    world = wall_world(0.5, thickness=0.01)
    p, m = Pose(0.0, 0.0), Motion.rotate(2 * math.pi)  # one full turn per second
    assert not world.collides(footprint(pose_at(p, m, 1.0)))  # same pose after a turn
    assert first_contact(world, p, m, 1.0) is not None


def test_contact_with_the_boundary():
    world = World("room", shapely.box(0, 0, 5, 4))
    t = first_contact(world, Pose(2.0, 2.0, math.pi / 2), Motion.translate(1.0), 10.0)
    assert t == pytest.approx(2.0 - HALF, abs=1e-6)


def test_no_contact_and_start_in_contact():
    world = wall_world(4.0)
    assert first_contact(world, Pose(0.0, 0.0), Motion.translate(1.0), 3.0) is None
    assert first_contact(world, Pose(0.0, 0.0), Motion.translate(-1.0), 30.0) is None
    assert first_contact(world, Pose(0.0, 0.0), Motion.rotate(1.0), 30.0) is None
    assert first_contact(world, Pose(3.7, 0.0), Motion.translate(-1.0), 1.0) == 0.0
    with pytest.raises(ValueError, match="tol must be > 0, got 0"):
        first_contact(world, Pose(0.0, 0.0), Motion.translate(1.0), 1.0, tol=0)


@settings(max_examples=25, deadline=None)
@given(st.floats(1.0, 20.0), st.floats(0.002, 0.2), st.floats(0.5, 50.0), st.floats(-1.0, 1.0))
def test_first_contact_brackets_the_analytic_time(x0, thickness, speed, y):
    world = wall_world(x0, thickness=thickness)
    t = first_contact(world, Pose(0.0, y), Motion.translate(speed), 200.0 / speed, tol=1e-6)
    exact = (x0 - HALF) / speed
    assert t is not None
    assert t <= exact <= t + 1e-6


def test_random_free_poses_are_free_and_seeded():
    world = wall_world(0.0, thickness=1.0)
    a = random_free_poses(world, 40, np.random.default_rng(9))
    b = random_free_poses(world, 40, np.random.default_rng(9))
    assert a == b
    assert not any(world.collides(footprint(p)) for p in a)
    tiny = World("closet", shapely.box(0, 0, 0.7, 0.7))
    with pytest.raises(ValueError, match=r"found only 0 of 3 free poses in world 'closet'"):
        random_free_poses(tiny, 3, np.random.default_rng(0), max_tries=500)


@given(st.floats(min_value=-100.0, max_value=100.0))
def test_wrap_angle_lands_in_half_open_range_and_keeps_the_direction(angle):
    wrapped = wrap_angle(angle)
    assert -math.pi <= wrapped < math.pi
    assert math.isclose(math.cos(wrapped), math.cos(angle), abs_tol=1e-9)
    assert math.isclose(math.sin(wrapped), math.sin(angle), abs_tol=1e-9)


def test_wrap_angle_on_an_array_is_the_scalar_wrap_elementwise():
    angles = np.array([-7.0, -math.pi, 0.0, math.pi, 3 * math.pi / 2, 20.0])
    assert wrap_angle(angles).tolist() == [wrap_angle(float(a)) for a in angles]
    assert wrap_angle(math.pi) == -math.pi
