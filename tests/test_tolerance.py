"""Closed-form tolerance formulas against the exact cone geometry (shapely) and Monte Carlo."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import LineString, Polygon

from des_robot.analysis.tolerance import (
    SonarParams,
    approach,
    approach_regions,
    check_reading,
    half_width,
    max_rotation,
    measurement_time,
    min_ring_sensors,
    min_width,
    overlap_start,
    overlap_start_printed,
    overlap_start_small_angle,
    region_width,
    ring,
    rotate,
    rotation_footprints,
    rotation_regions,
    sideways,
    sideways_regions,
    speed_of_sound,
    x_min,
)

P = SonarParams()
TAN = math.tan(P.theta)
N_MC = 200_000
# Monte Carlo bound: a fraction estimated from n Bernoulli samples has standard error
# sqrt(p (1 - p) / n); 5 standard errors give a false-failure chance below 1e-6 per check
# (and the seeds are fixed, so a run is reproducible anyway).
SIGMAS = 5.0


# -- exact geometry with shapely ---------------------------------------------------------


def cone(theta: float = P.theta, length: float = 40.0) -> Polygon:
    """The simplified beam: a triangle with its apex at the sensor (origin), looking along +y."""
    half = length * math.tan(theta)
    return Polygon([(0.0, 0.0), (-half, length), (half, length)])


def moved(poly: Polygon, dx: float = 0.0, dy: float = 0.0) -> Polygon:
    return affinity.translate(poly, dx, dy)


def turned(poly: Polygon, phi: float, r: float = P.r) -> Polygon:
    """Rotate the sensor's cone by ``phi`` about the robot centre at (0, -r)."""
    return affinity.rotate(poly, phi, origin=(0.0, -r), use_radians=True)


def cut(poly: Polygon, depth: float) -> tuple[float, float]:
    """Lateral extent of ``poly`` on the line y = depth."""
    seg = poly.intersection(LineString([(-100.0, depth), (100.0, depth)]))
    xmin, _, xmax, _ = seg.bounds
    return xmin, xmax


def fraction_inside(rng, polys, lo, hi, depth, n=N_MC):
    """Monte Carlo: share of points uniform on [lo, hi] at ``depth`` lying in every poly."""
    xs = rng.uniform(lo, hi, n)
    ys = np.full(n, depth)
    inside = np.ones(n, dtype=bool)
    for poly in polys:
        inside &= shapely.contains_xy(poly, xs, ys)
    return inside.mean()


def assert_fills(found: np.ndarray, lo: float, hi: float, gap: float = 0.01) -> None:
    """Every sample lies in [lo, hi] and they reach both ends (the region is tight)."""
    assert found.size > 100
    assert np.all((found >= lo) & (found <= hi))
    assert found.min() - lo < gap
    assert hi - found.max() < gap


def assert_fraction(estimate: float, p: float, n: int = N_MC) -> None:
    se = math.sqrt(max(p * (1 - p), 1e-12) / n)
    assert abs(estimate - p) <= SIGMAS * se, (estimate, p, se)


# -- parameters --------------------------------------------------------------------------


def test_default_parameters_are_the_documented_ones():
    assert P.theta_deg == pytest.approx(11.0)
    assert (P.y_min, P.y_max, P.v_r, P.w_r, P.t_d, P.r) == (0.15, 10.7, 0.3, 0.5, 0.05, 0.3)
    assert P.v_s == pytest.approx(343.21, abs=0.01)


def test_speed_of_sound_follows_temperature():
    assert speed_of_sound(0.0) == pytest.approx(331.3)
    assert speed_of_sound(30.0) == pytest.approx(331.3 * math.sqrt(1 + 30 / 273.15))
    assert SonarParams(temperature_c=30.0).v_s == pytest.approx(speed_of_sound(30.0))
    with pytest.raises(ValueError, match=r"above absolute zero \(-273.15 deg C\)"):
        speed_of_sound(-300.0)
    with pytest.raises(ValueError, match="either v_s or temperature_c"):
        SonarParams(v_s=340.0, temperature_c=10.0)


@pytest.mark.parametrize("degrees", [0.0, -5.0, 90.0, 95.0])
def test_theta_outside_0_90_degrees_is_refused(degrees):
    with pytest.raises(ValueError, match=r"theta must be in \(0, 90\) degrees"):
        SonarParams(theta=math.radians(degrees))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"y_min": 2.0, "y_max": 1.0}, r"y_min must be < y_max"),
        ({"y_min": 0.0}, r"y_min must be > 0 m"),
        ({"v_s": 0.0}, r"v_s must be > 0"),
        ({"v_r": -0.3}, r"v_r must be > 0"),
        ({"w_r": 0.0}, r"w_r must be > 0"),
        ({"t_d": -1.0}, r"t_d must be >= 0 s"),
        ({"r": -0.1}, r"r must be >= 0 m"),
        ({"y_max": math.nan}, r"must be finite numbers: \['y_max'\]"),
    ],
)
def test_bad_parameters_are_refused_naming_the_limit(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SonarParams(**kwargs)


def test_every_parameter_problem_is_reported_at_once():
    with pytest.raises(ValueError, match=r"theta must be .*; v_r must be > 0.*; t_d must be"):
        SonarParams(theta=2.0, v_r=0.0, t_d=-1.0)


# -- one sensor ---------------------------------------------------------------------------


@pytest.mark.parametrize("y", [0.15, 0.5, 2.0, 10.7])
def test_region_width_is_the_cone_cut_at_range_y(y):
    lo, hi = cut(cone(), y)
    assert region_width(P, y) == pytest.approx(hi - lo, rel=1e-12)
    assert half_width(P, y) == pytest.approx(y * TAN)


def test_region_width_monte_carlo():
    rng = np.random.default_rng(1)
    y, span = 3.0, 1.0  # sample on [-1, 1] m; the footprint is 2 * 3 tan(11 deg) = 1.166 m
    share = fraction_inside(rng, [cone()], -span, span, y)
    assert_fraction(share, region_width(P, y) / (2 * span))


def test_best_tolerance_and_measurement_time():
    assert x_min(P) == pytest.approx(0.15 * math.tan(math.radians(11)))  # 0.02916 m
    assert min_width(P) == pytest.approx(2 * x_min(P))  # 0.0583 m
    lo, hi = cut(cone(), P.y_min)
    assert min_width(P) == pytest.approx(hi - lo)
    assert measurement_time(P) == pytest.approx(2 * 10.7 / speed_of_sound(20.0))  # 0.06235 s


@pytest.mark.parametrize("y", [0.1, 0.149, 10.71, -1.0])
def test_reading_outside_the_sensor_range_is_refused(y):
    message = r"outside the sensor range \[y_min, y_max\] = \[0.15, 10.7\] m"
    with pytest.raises(ValueError, match=message):
        check_reading(P, y)
    with pytest.raises(ValueError, match=r"\[y_min, y_max\]"):
        region_width(P, y)


# -- approaching the point ----------------------------------------------------------------


@pytest.mark.parametrize(("y", "dy"), [(2.0, 0.5), (5.0, 4.0), (1.0, 0.85)])
def test_approach_shrinks_the_region_by_dy_tan_theta(y, dy):
    a = approach(P, y, dy)
    lo, hi = cut(moved(cone(), dy=dy), y)
    assert a.width == pytest.approx(hi - lo, rel=1e-12)
    assert a.shrink == pytest.approx(dy * TAN)
    assert region_width(P, y) - a.width == pytest.approx(2 * a.shrink)
    # Monte Carlo: points uniform over the first footprint; the share still seen after the
    # move is (z - dx) / z.
    rng = np.random.default_rng(2)
    z = y * TAN
    share = fraction_inside(rng, [moved(cone(), dy=dy)], -z, z, y)
    assert_fraction(share, (z - a.shrink) / z)


def test_approach_time_is_the_move_plus_decision_plus_one_reading():
    a = approach(P, 2.0, 0.6)
    assert a.move_time == pytest.approx(0.6 / 0.3 + 0.05)  # the paper's t_y + t_d
    assert a.time == pytest.approx(a.move_time + 2 * 10.7 / P.v_s)


def test_approach_edge_lies_in_the_two_side_strips():
    # Walls ending at a random edge e, coming from the left or from the right, at depth y.
    # Whenever the first cone sees the wall and the second (after dy) does not, the edge
    # must lie in one of the two strips of width dx = dy tan(theta), and both strips occur.
    y, dy = 2.0, 0.8
    (region,) = approach_regions(P, y, dy, y_new=3.0)
    assert region.width == pytest.approx(approach(P, y, dy).edge_tolerance)
    rng = np.random.default_rng(3)
    edges = rng.uniform(-1.0, 1.0, 4000)
    from_left = rng.random(4000) < 0.5
    walls = [
        LineString([(-50.0, y), (e, y)]) if left else LineString([(e, y), (50.0, y)])
        for e, left in zip(edges, from_left, strict=True)
    ]
    seen1 = shapely.intersects(cone(), walls)
    seen2 = shapely.intersects(moved(cone(), dy=dy), walls)
    lost = edges[seen1 & ~seen2]
    assert lost.size > 100
    (l_lo, l_hi), (r_lo, r_hi) = region.intervals
    # Every lost edge is in one strip, and the edges on each side fill their strip.
    assert_fills(lost[lost < 0.0], l_lo, l_hi)
    assert_fills(lost[lost > 0.0], r_lo, r_hi)


def test_approach_same_point_gives_the_narrower_footprint():
    (region,) = approach_regions(P, 2.0, 0.5, y_new=1.5)
    assert region.width == pytest.approx(2 * 1.5 * TAN)
    assert region.probability == 1.0


def test_approach_refuses_impossible_moves_and_readings():
    with pytest.raises(ValueError, match=r"closer than y_min = 0.15 m"):
        approach(P, 2.0, 1.9)
    with pytest.raises(ValueError, match=r"dy must be > 0"):
        approach(P, 2.0, 0.0)
    with pytest.raises(ValueError, match=r"impossible in a static scene"):
        approach_regions(P, 2.0, 0.5, y_new=1.2)


# -- moving sideways ----------------------------------------------------------------------


SIDEWAYS_CASES = [(2.0, 0.2), (2.0, -0.35), (0.5, 0.05), (8.0, 2.5)]


@pytest.mark.parametrize(("y", "dx"), SIDEWAYS_CASES)
def test_sideways_overlap_and_union_match_the_geometry(y, dx):
    s = sideways(P, y, dx)
    c1, c2 = cone(), moved(cone(), dx=dx)
    lo, hi = cut(c1.intersection(c2), y)
    assert s.overlap == pytest.approx(hi - lo, rel=1e-9)
    lo, hi = cut(c1.union(c2), y)
    assert s.union == pytest.approx(hi - lo, rel=1e-9)
    # The printed "y tan(theta) - 2 dx" does not match the geometry.
    assert abs((y * TAN - 2 * abs(dx)) - s.overlap) > 0.1 * s.overlap


@pytest.mark.parametrize(("y", "dx"), SIDEWAYS_CASES)
def test_sideways_probability_monte_carlo(y, dx):
    # Assumption under test: the measured point is uniform over the union of the footprints.
    s = sideways(P, y, dx)
    c1, c2 = cone(), moved(cone(), dx=dx)
    lo, hi = cut(c1.union(c2), y)
    rng = np.random.default_rng(4)
    share = fraction_inside(rng, [c1, c2], lo, hi, y)
    assert_fraction(share, s.probability)
    assert s.probability == pytest.approx((2 * y * TAN - abs(dx)) / (2 * y * TAN + abs(dx)))


def test_sideways_time():
    s = sideways(P, 2.0, 0.2)
    assert s.move_time == pytest.approx(math.pi / 0.5 + 0.2 / 0.3 + 0.05)
    assert s.time == pytest.approx(s.move_time + measurement_time(P))


def test_sideways_farther_reading_puts_the_edge_in_the_strip_left_behind():
    # A wall from the left ending at e: sensor 1 sees it, sensor 2 (moved right) reads farther
    # exactly when the whole visible part of the wall lies in the strip [-z, dx - z].
    y, dx = 2.0, 0.3
    (region,) = sideways_regions(P, y, dx, y_new=4.0)
    ((lo, hi),) = region.intervals
    z = y * TAN
    assert (lo, hi) == pytest.approx((-z, dx - z))
    rng = np.random.default_rng(5)
    edges = rng.uniform(-1.0, 1.0, 4000)
    walls = [LineString([(-50.0, y), (e, y)]) for e in edges]
    lost = edges[shapely.intersects(cone(), walls) & ~shapely.intersects(moved(cone(), dx), walls)]
    assert_fills(lost, lo, hi)


@pytest.mark.parametrize("dx", [0.3, -0.3])
def test_sideways_nearer_reading_puts_the_object_in_the_newly_covered_strip(dx):
    # A background wall at y and a small object at y_new < y: sensor 1 reads y, sensor 2
    # reads y_new exactly when the object is in the second cone but not the first.
    y, y_new = 2.0, 1.2
    (region,) = sideways_regions(P, y, dx, y_new=y_new)
    ((lo, hi),) = region.intervals
    assert region.depth == y_new
    assert hi - lo == pytest.approx(abs(dx))
    rng = np.random.default_rng(6)
    xs = rng.uniform(-1.0, 1.0, 20_000)
    ys = np.full(xs.size, y_new)
    hit = ~shapely.contains_xy(cone(), xs, ys) & shapely.contains_xy(moved(cone(), dx), xs, ys)
    found = xs[hit]
    assert_fills(found, lo, hi)


@settings(max_examples=60, deadline=None)
@given(
    y=st.floats(min_value=0.2, max_value=10.0),
    share=st.floats(min_value=0.01, max_value=0.99),
    sign=st.sampled_from([1.0, -1.0]),
)
def test_sideways_same_reading_regions_partition_the_union(y, share, sign):
    dx = sign * share * 2 * y * TAN
    inside, outside = sideways_regions(P, y, dx)
    s = sideways(P, y, dx)
    assert inside.width == pytest.approx(s.overlap)
    assert inside.width + outside.width == pytest.approx(s.union)
    assert inside.probability + outside.probability == pytest.approx(1.0)
    assert outside.width == pytest.approx(2 * abs(dx))


def test_sideways_refuses_moves_without_overlap():
    with pytest.raises(ValueError, match=r"must be below 2\*y\*tan\(theta\) = 0.7775"):
        sideways(P, 2.0, 0.8)
    with pytest.raises(ValueError, match=r"non-zero"):
        sideways(P, 2.0, 0.0)


# -- rotating -----------------------------------------------------------------------------


ANGLES_DEG = [0.5, 2.0, 5.0, 10.0, 15.0, 20.0, 21.5, -7.0]


@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_overlap_start_is_where_the_inner_edges_cross(deg):
    phi = math.radians(deg)
    both = cone(length=200.0).intersection(turned(cone(length=200.0), phi))
    assert overlap_start(P, phi) == pytest.approx(both.bounds[1], rel=1e-9)


def test_printed_overlap_start_is_where_the_edge_crosses_the_other_axis():
    # What the paper's formula computes: the depth at which the rotated cone's edge reaches
    # the first sensor's axis (x = 0), not where the cones begin to overlap.
    for deg in (1.0, 5.0, 10.0):
        phi = math.radians(deg)
        on_axis = turned(cone(), phi).intersection(LineString([(0.0, 0.0), (0.0, 40.0)]))
        assert overlap_start_printed(P, phi) == pytest.approx(on_axis.bounds[1], rel=1e-9)
        assert overlap_start_printed(P, phi) > 1.9 * overlap_start(P, phi)
    # Beyond phi = theta that edge never meets the axis and the printed formula goes negative.
    assert overlap_start_printed(P, math.radians(15.0)) < 0.0


def test_small_angle_form_of_the_overlap_start():
    for deg, rel in [(0.05, 0.003), (0.5, 0.03)]:
        phi = math.radians(deg)
        exact = overlap_start(P, phi)
        assert overlap_start_small_angle(P, phi) == pytest.approx(exact, rel=rel)
        assert overlap_start_small_angle(P, phi) == pytest.approx(P.r * phi / (2 * TAN))


@pytest.mark.parametrize("y", [0.2, 1.0, 4.0, 10.0])
def test_rotation_limit_for_a_reading(y):
    limit = max_rotation(P, y)
    assert limit == pytest.approx(2 * math.atan(y * TAN / (P.r + y)))
    assert overlap_start(P, limit) == pytest.approx(y, rel=1e-9)
    c1 = cone(length=60.0)
    just_in = c1.intersection(turned(cone(length=60.0), 0.999 * limit))
    just_out = c1.intersection(turned(cone(length=60.0), 1.001 * limit))
    line = LineString([(-100.0, y), (100.0, y)])
    assert just_in.intersects(line)
    assert not just_out.intersects(line)
    rotate(P, y, 0.999 * limit)
    with pytest.raises(ValueError, match=r"beyond its limit 2\*atan\(y\*tan\(theta\)/\(r\+y\)\)"):
        rotate(P, y, 1.001 * limit)


def test_rotation_beyond_two_theta_is_refused():
    with pytest.raises(ValueError, match=r"beyond its limit 2\*theta = 22 degrees"):
        rotate(P, 5.0, math.radians(23.0))
    with pytest.raises(ValueError, match=r"beyond its limit 2\*theta"):
        overlap_start(P, math.radians(-22.0))
    with pytest.raises(ValueError, match=r"non-zero angle"):
        rotate(P, 5.0, 0.0)
    wide = SonarParams(theta=math.radians(40.0))
    with pytest.raises(ValueError, match=r"beyond its limit 90 - theta = 50 degrees"):
        rotate(wide, 5.0, math.radians(55.0))


@pytest.mark.parametrize(("y", "deg"), [(2.0, 10.0), (2.0, -4.0), (0.8, 8.0), (9.0, 20.0)])
def test_rotation_footprints_and_probability(y, deg):
    phi = math.radians(deg)
    c1, c2 = cone(length=60.0), turned(cone(length=60.0), phi)
    f1, f2 = rotation_footprints(P, y, phi)
    assert f1 == pytest.approx(cut(c1, y), rel=1e-9)
    assert f2 == pytest.approx(cut(c2, y), rel=1e-9)
    rot = rotate(P, y, phi)
    lo, hi = cut(c1.intersection(c2), y)
    assert rot.overlap == pytest.approx(hi - lo, rel=1e-9)
    lo, hi = cut(c1.union(c2), y)
    assert rot.union == pytest.approx(hi - lo, rel=1e-9)
    rng = np.random.default_rng(7)
    assert_fraction(fraction_inside(rng, [c1, c2], lo, hi, y), rot.probability)
    assert rot.move_time == pytest.approx(abs(phi) / 0.5 + 0.05)


def test_rotation_is_not_a_sideways_move_of_r_phi():
    # The paper substitutes dx = r phi. To first order in phi the rotated footprint's inner
    # edge moves by (r + y sec^2(theta)) phi, so away from the robot the overlap is much
    # smaller than 2 y tan(theta) - r phi.
    y, phi = 4.0, math.radians(5.0)
    overlap = rotate(P, y, phi).overlap  # 1.1719 m
    first_order = 2 * y * TAN - (P.r + y / math.cos(P.theta) ** 2) * phi  # 1.1666 m
    assert overlap == pytest.approx(first_order, rel=0.01)
    as_sideways = 2 * y * TAN - P.r * phi  # 1.5289 m
    assert as_sideways - overlap > 0.3


def test_rotation_nearer_reading_region_in_the_second_frame():
    # Objects at depth y_new along the *rotated* sensor's axis; sensor 1 reads y (it misses
    # them), sensor 2 reads y_new: they lie in the returned region of the second frame.
    y, y_new, phi = 2.0, 1.2, math.radians(8.0)
    (region,) = rotation_regions(P, y, phi, y_new=y_new)
    assert region.frame == "second"
    ((lo, hi),) = region.intervals
    rng = np.random.default_rng(8)
    u = rng.uniform(-1.0, 1.0, 20_000)  # lateral coordinate in the second frame
    pts = [turned(shapely.Point(x, y_new), phi) for x in u]
    xs = np.array([p.x for p in pts])
    ys = np.array([p.y for p in pts])
    c1, c2 = cone(), turned(cone(), phi)
    hit = ~shapely.contains_xy(c1, xs, ys) & shapely.contains_xy(c2, xs, ys)
    found = u[hit]
    assert_fills(found, lo, hi)


def test_rotation_farther_reading_region():
    y, phi = 2.0, math.radians(8.0)
    (region,) = rotation_regions(P, y, phi, y_new=3.0)
    f1, f2 = rotation_footprints(P, y, phi)
    # Rotating left moves the footprint left: the first footprint's right part is left behind.
    assert region.intervals == ((f2[1], f1[1]),)


# -- a ring of sensors --------------------------------------------------------------------


def test_ring_of_24_neighbours():
    g = ring(P, 2.0, 24)
    assert math.degrees(g.phi) == pytest.approx(15.0)  # < 2 theta = 22 degrees
    # Neighbouring cones on the ring, built with shapely: the overlap starts at d_o.
    c1, c2 = cone(length=60.0), turned(cone(length=60.0), g.phi)
    assert g.d_o == pytest.approx(c1.intersection(c2).bounds[1], rel=1e-9)
    assert g.d_o == pytest.approx(0.6296, abs=1e-4)
    lo, hi = cut(c1.intersection(c2), 2.0)
    assert g.overlap == pytest.approx(hi - lo, rel=1e-9)
    assert g.gain == pytest.approx(2 * 2.0 * TAN - g.overlap)  # 0.607 m narrower
    assert g.time == pytest.approx(2 * measurement_time(P) + P.t_d)
    lo, hi = cut(c1.union(c2), 2.0)
    rng = np.random.default_rng(9)
    assert_fraction(fraction_inside(rng, [c1, c2], lo, hi, 2.0), g.probability)


def test_ring_conditions():
    assert min_ring_sensors(P) == 17  # 360 / 17 = 21.2 < 22 <= 360 / 16 = 22.5 degrees
    assert ring(P, 10.0, 17).d_o == pytest.approx(7.53, abs=0.01)  # phi = 21.2 degrees
    with pytest.raises(ValueError, match=r"beyond the limit 2\*theta = 22 degrees.*N >= 17"):
        ring(P, 10.0, 16)
    with pytest.raises(ValueError, match=r"beyond its limit .* d_o = 0.6296"):
        ring(P, 0.6, 24)
    with pytest.raises(ValueError, match=r"integer >= 2"):
        ring(P, 2.0, 1)
