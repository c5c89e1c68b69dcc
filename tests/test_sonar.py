"""Sonar ring: layout, the cone model against the shapely reference, firing schedule, noise."""

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from des_robot.geometry import (
    Dropout,
    FiringSchedule,
    Obstacle,
    Pose,
    ProportionalGaussian,
    SonarRing,
    SpecularMiss,
    World,
    cone_distances,
    load_world,
    noisy_ranges,
    random_free_poses,
    ranges_reference,
)
from des_robot.geometry.sonar.reference import wedge

WORLDS = Path(__file__).resolve().parent.parent / "sim" / "worlds"
RING = SonarRing()


def room(*obstacles):
    return World("room", shapely.box(-6, -6, 6, 6), list(obstacles))


# --- the ring --------------------------------------------------------------------------------


def test_defaults_are_the_labmate_ring():
    assert (RING.n, RING.y_min, RING.y_max, RING.mount_radius) == (24, 0.15, 10.7, 0.38)
    assert RING.theta == pytest.approx(math.radians(11))
    assert RING.theta_deg == pytest.approx(11)


def test_transducers_are_numbered_counter_clockwise_from_the_front():
    deg = np.degrees(RING.angles)
    assert deg[[0, 6, 12, 18]] == pytest.approx([0, 90, 180, 270])
    xy, axis = RING.apexes(Pose(1.0, 2.0, math.pi / 2))
    assert xy[0] == pytest.approx([1.0, 2.38])  # index 0 points along the heading (+y here)
    assert xy[6] == pytest.approx([0.62, 2.0])  # index 6 is on the left
    assert np.hypot(xy[:, 0] - 1.0, xy[:, 1] - 2.0) == pytest.approx(np.full(24, 0.38))
    assert axis[0] == pytest.approx(math.pi / 2)
    shifted = SonarRing(n=4, first_angle=math.radians(45))
    assert np.degrees(shifted.angles) == pytest.approx([45, 135, 225, 315])


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"n": 0}, ValueError, r"SonarRing\.n must be >= 1, got 0"),
        ({"n": 2.0}, TypeError, r"SonarRing\.n must be an int, got float"),
        ({"theta": 0.0}, ValueError, r"SonarRing\.theta must be in \(0, 90\) degrees, got 0 deg"),
        ({"theta": math.pi / 2}, ValueError, r"theta must be in \(0, 90\) degrees, got 90 deg"),
        ({"theta": 11}, ValueError, r"theta must be in \(0, 90\) degrees, got 630\.254 degrees"),
        ({"y_min": 2.0, "y_max": 2.0}, ValueError, r"needs 0 <= y_min < y_max < inf, got y_min=2"),
        ({"y_min": -0.1}, ValueError, r"needs 0 <= y_min < y_max"),
        ({"mount_radius": -1.0}, ValueError, r"SonarRing\.mount_radius must be >= 0, got -1"),
    ],
)
def test_ring_rejects_bad_parameters(kwargs, error, message):
    with pytest.raises(error, match=message):
        SonarRing(**kwargs)


# --- readings on simple scenes ------------------------------------------------------------------


def test_wall_ahead_far_wall_and_blind_zone():
    ring = SonarRing(n=4)
    assert ring.ranges(room(), Pose(0.0, 0.0)).tolist() == pytest.approx([5.62] * 4)
    big = World("hall", shapely.box(-50, -50, 50, 50))
    assert ring.ranges(big, Pose(0.0, 0.0)).tolist() == [10.7] * 4  # nothing in range: y_max
    near = World("box", shapely.box(-0.45, -0.45, 0.45, 0.45))
    assert ring.ranges(near, Pose(0.0, 0.0)).tolist() == [0.15] * 4  # 0.07 m: clipped to y_min


def test_the_cone_sees_off_axis_objects_inside_theta_only():
    # A thin post 3 m ahead of transducer 0, just inside and just outside the 11 degree edge.
    for inside, angle in ((True, 10.9), (False, 11.1)):
        a = math.radians(angle)
        x, y = 0.38 + 3 * math.cos(a), 3 * math.sin(a)
        post = Obstacle("post", shapely.box(x - 1e-4, y, x + 1e-4, y + 0.5))
        reading = SonarRing(n=1).ranges(room(post), Pose(0.0, 0.0))[0]
        if inside:
            assert reading == pytest.approx(3.0, abs=1e-3)
        else:
            assert reading == pytest.approx(5.62)  # the far wall instead


def test_the_reading_is_the_closest_point_not_the_axis_distance():
    # A wall slanted 5 degrees off perpendicular: the closest point lies off the axis.
    slope = math.radians(5)
    wall = shapely.LineString([(2 - 3 * math.sin(slope), -3 * math.cos(slope)),
                               (2 + 3 * math.sin(slope), 3 * math.cos(slope))])
    panel = Obstacle("panel", wall.buffer(0.001, cap_style="flat"))
    r = SonarRing(n=1, mount_radius=0.0).ranges(room(panel), Pose(0.0, 0.0))[0]
    assert r == pytest.approx((2 - 0.001 / math.cos(slope)) * math.cos(slope), abs=1e-6)
    assert r < 2 - 0.001  # shorter than the distance along the axis


@pytest.fixture(scope="module", params=["lab", "hallway"])
def world(request):
    return load_world(request.param, WORLDS)


def test_vectorised_scan_agrees_with_the_shapely_reference(world):
    poses = random_free_poses(world, 200, np.random.default_rng(20240611))
    worst = 0.0
    for pose in poses:
        fast = RING.ranges(world, pose)
        slow = ranges_reference(world, pose, RING)
        worst = max(worst, float(np.abs(fast - slow).max()))
    assert worst < 1e-9
    same = ranges_reference(world, poses[0], SonarRing())
    assert RING.ranges_reference(world, poses[0]) == pytest.approx(same)


def reference_cones(apex, axis, theta, segments):
    lines = shapely.multilinestrings(shapely.linestrings(segments.reshape(-1, 2, 2)))
    out = []
    for (x, y), a in zip(apex, axis, strict=True):
        seen = shapely.intersection(wedge(x, y, a, theta, 1000.0), lines)
        out.append(math.inf if seen.is_empty else shapely.distance(shapely.Point(x, y), seen))
    return np.array(out)


@pytest.mark.parametrize("seed", range(6))
def test_cone_distances_on_random_segment_soups(seed):
    rng = np.random.default_rng(seed)
    apex = rng.uniform(-1, 1, (30, 2))
    axis = rng.uniform(-math.pi, math.pi, 30)
    theta = rng.uniform(0.05, 1.4)
    segments = rng.uniform(-8, 8, (40, 4))
    d, j, t = cone_distances(apex, axis, theta, segments)
    assert d == pytest.approx(reference_cones(apex, axis, theta, segments), abs=1e-9)
    hit = np.isfinite(d)
    p = segments[j, :2] + t[:, None] * (segments[j, 2:] - segments[j, :2])
    assert np.hypot(*(p - apex).T)[hit] == pytest.approx(d[hit], abs=1e-9)


def test_segments_parallel_to_an_edge_ray():
    theta = math.radians(11)
    apex, axis = np.zeros((1, 2)), np.array([theta])  # lower edge ray along +x exactly
    below = np.array([[1.0, -0.5, 3.0, -0.5]])
    on_edge = np.array([[1.0, 0.0, 3.0, 0.0]])
    behind = np.array([[-3.0, 0.5, -1.0, 0.5]])
    assert cone_distances(apex, axis, theta, below)[0][0] == math.inf
    assert cone_distances(apex, axis, theta, on_edge)[0][0] == pytest.approx(1.0)
    assert cone_distances(apex, axis, theta, behind)[0][0] == math.inf
    assert cone_distances(apex, axis, theta, np.zeros((0, 4)))[0][0] == math.inf


def test_scan_reports_segment_point_and_incidence():
    slanted = Obstacle("slanted", shapely.Polygon([(2, -3), (6, -3), (6, 1)]))
    w = room(slanted)
    scan = SonarRing(n=4).scan(w, Pose(0.0, 0.0))
    assert scan.ranges == pytest.approx(np.clip(scan.distances, 0.15, 10.7))
    # Transducer 1 (left) faces the wall y = 6 head on.
    assert scan.points[1] == pytest.approx([0.0, 6.0])
    assert scan.incidence[1] == pytest.approx(0.0)
    assert w.segment_owner[scan.segments[1]] == -1
    # Transducer 0 meets the slanted face at the cone's edge: oblique incidence.
    assert w.segment_owner[scan.segments[0]] == 0
    assert scan.incidence[0] > math.radians(30)
    seg = w.segments[scan.segments[0]]
    line = shapely.LineString([seg[:2], seg[2:]])
    assert line.distance(shapely.Point(scan.points[0])) < 1e-9
    empty = SonarRing(n=2).scan(World("hall", shapely.box(-50, -50, 50, 50)), Pose(0.0, 0.0))
    assert empty.segments.tolist() == [-1, -1]
    assert np.isnan(empty.incidence).all()
    assert np.isinf(empty.distances).all()


# --- firing schedule -------------------------------------------------------------------------


def test_default_schedule_is_four_groups_of_six_spaced_60_degrees():
    fs = FiringSchedule()
    assert len(fs.groups) == 4
    assert sorted(i for g in fs.groups for i in g) == list(range(24))
    for g in fs.groups:
        assert np.diff(np.degrees(RING.angles[list(g)])) == pytest.approx([60] * 5)
    assert fs.t_m == pytest.approx(2 * 10.7 / 343)
    assert fs.cycle == pytest.approx(4 * fs.t_m)


def test_fire_times_follow_the_order():
    fs = FiringSchedule(n=8, n_groups=2, y_max=3.43, v_s=343.0, order=(1, 0))
    times = fs.fire_times(5.0)
    assert fs.t_m == pytest.approx(0.02)
    assert times.tolist() == pytest.approx([5.02, 5.0] * 4)
    ring = SonarRing(n=12, y_max=5.0)
    other = FiringSchedule.for_ring(ring, n_groups=3, v_s=340.0)
    assert (other.n, other.y_max, other.t_m) == (12, 5.0, pytest.approx(10 / 340))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n_groups": 5}, r"n_groups must be >= 1 and divide n=24, got n_groups=5"),
        ({"n_groups": 0}, r"n_groups must be >= 1 and divide n=24, got n_groups=0"),
        ({"order": (0, 1, 1, 2)}, r"order must be a permutation of 0\.\.3, got \(0, 1, 1, 2\)"),
        ({"v_s": 0.0}, r"needs y_max > 0 and v_s > 0, got y_max=10\.7, v_s=0\.0"),
    ],
)
def test_schedule_rejects_bad_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FiringSchedule(**kwargs)


# --- noise ---------------------------------------------------------------------------------


def lab_pose():
    lab = load_world("lab", WORLDS)
    return lab, lab.pose("start")


def test_same_seed_same_readings_different_seed_different():
    lab, pose = lab_pose()
    models = [ProportionalGaussian(0.02), Dropout(0.2), SpecularMiss()]
    a = noisy_ranges(RING, lab, pose, models, np.random.default_rng(5))
    b = noisy_ranges(RING, lab, pose, models, np.random.default_rng(5))
    c = noisy_ranges(RING, lab, pose, models, np.random.default_rng(6))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert ((a >= RING.y_min) & (a <= RING.y_max)).all()


def test_gaussian_error_is_proportional_to_range():
    lab, pose = lab_pose()
    ideal = RING.ranges(lab, pose)
    rng = np.random.default_rng(1)
    draws = np.array([noisy_ranges(RING, lab, pose, [ProportionalGaussian(0.03)], rng)
                      for _ in range(2000)])
    rel = (draws - ideal) / ideal
    unclipped = ideal < RING.y_max * 0.8
    assert rel[:, unclipped].std(axis=0) == pytest.approx(np.full(unclipped.sum(), 0.03), rel=0.1)
    assert abs(rel[:, unclipped].mean()) < 0.003


def test_dropouts_read_y_max_at_the_given_rate():
    lab, pose = lab_pose()
    ideal = RING.ranges(lab, pose)
    rng = np.random.default_rng(2)
    draws = np.array([noisy_ranges(RING, lab, pose, [Dropout(0.25)], rng) for _ in range(800)])
    lost = draws == RING.y_max
    assert lost[:, ideal < RING.y_max].mean() == pytest.approx(0.25, abs=0.02)
    assert np.array_equal(draws[~lost], np.broadcast_to(ideal, draws.shape)[~lost])


def test_specular_misses_only_oblique_hits():
    slanted = Obstacle("slanted", shapely.Polygon([(2, -3), (6, -3), (6, 1)]))
    w = room(slanted)
    ring = SonarRing(n=4)
    scan = ring.scan(w, Pose(0.0, 0.0))
    noisy = noisy_ranges(ring, w, Pose(0.0, 0.0), [SpecularMiss(math.radians(30), p=1.0)],
                         np.random.default_rng(0))
    oblique = scan.incidence > math.radians(30)
    assert oblique.tolist() == [True, False, False, False]
    assert noisy[0] == ring.y_max
    assert noisy[1:] == pytest.approx(scan.ranges[1:])


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: ProportionalGaussian(-0.1), r"ProportionalGaussian\.k must be >= 0, got -0\.1"),
        (lambda: Dropout(1.5), r"Dropout\.p must be in \[0, 1\], got 1\.5"),
        (lambda: SpecularMiss(p=-0.1), r"SpecularMiss\.p must be in \[0, 1\], got -0\.1"),
        (lambda: SpecularMiss(max_incidence=2.0), r"max_incidence must be in \[0, 90\] degrees"),
    ],
)
def test_noise_models_reject_bad_parameters(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_noisy_ranges_checks_rng_and_models():
    lab, pose = lab_pose()
    with pytest.raises(TypeError, match=r"rng must be a numpy\.random\.Generator, got int"):
        noisy_ranges(RING, lab, pose, [Dropout()], 42)
    with pytest.raises(TypeError, match=r"noise model 'loud' has no apply"):
        noisy_ranges(RING, lab, pose, ["loud"], np.random.default_rng(0))


@pytest.mark.parametrize("name", ["lab", "hallway"])
def test_batched_firings_equal_one_firing_at_a_time(name):
    world = load_world(name, WORLDS)
    ring = SonarRing(first_angle=math.radians(7.5))
    poses = random_free_poses(world, 24, np.random.default_rng(5))
    even = [list(range(i, 24, 4)) for i in range(4)]
    ragged = [[0, 1, 2], [5], list(range(6, 24))]
    for groups in (even, ragged):
        firings = [(p, groups[i % len(groups)]) for i, p in enumerate(poses)]
        batched = ring.ranges_batch(world, firings)
        for values, (pose, group) in zip(batched, firings, strict=True):
            np.testing.assert_array_equal(values, ring.ranges(world, pose, group))
    assert ring.ranges_batch(world, []) == []


def test_a_firing_group_reads_its_own_transducers():
    world = load_world("lab", WORLDS)
    ring = SonarRing()
    pose = random_free_poses(world, 1, np.random.default_rng(9))[0]
    full = ring.ranges(world, pose)
    np.testing.assert_array_equal(ring.ranges(world, pose, [7, 3, 20]), full[[7, 3, 20]])
    with pytest.raises(ValueError, match=r"transducer indices must be in 0\.\.23"):
        ring.ranges(world, pose, [24])


def test_the_geometry_caches_do_not_keep_a_world_alive():
    import gc
    import weakref

    from des_robot.geometry import Motion, first_contact

    world = load_world("hallway", WORLDS)
    alive = weakref.ref(world)
    pose = random_free_poses(world, 1, np.random.default_rng(3))[0]
    RING.ranges(world, pose)
    RING.scan(world, pose)
    RING.ranges_batch(world, [(pose, (0, 1))])
    first_contact(world, pose, Motion.translate(0.3), 5.0)
    first_contact(world, pose, Motion.rotate(0.5), 2.0)
    del world
    gc.collect()
    assert alive() is None
