"""The sideways promise under several scene models: each Monte Carlo against a check of its own."""

from __future__ import annotations

import math

import numpy as np
import pytest

from des_robot.analysis.tolerance import SonarParams, half_width
from des_robot.analysis.tolerance.scenes import (
    ASSUMPTIONS,
    SCENES,
    _edge_depth,
    scene_frequency,
)

P = SonarParams()
TAN = math.tan(P.theta)


def _within(result, expected: float, k: float = 5.0) -> None:
    se = math.sqrt(expected * (1 - expected) / result.agreed)
    assert abs(result.frequency - expected) <= k * se + 1e-12, (result, expected)


@pytest.mark.parametrize("dx", [0.05, 0.2, -0.3])
def test_the_union_model_is_the_formulas_assumption(dx):
    r = scene_frequency(P, 2.0, dx, "union", trials=50000, seed=1)
    _within(r, r.formula)
    assert r.formula == pytest.approx((2 * half_width(P, 2.0) - abs(dx))
                                      / (2 * half_width(P, 2.0) + abs(dx)))


@pytest.mark.parametrize("dx", [0.05, 0.2, 0.4])
def test_a_point_on_the_first_footprint_is_in_the_overlap_1_minus_dx_over_2z(dx):
    r = scene_frequency(P, 2.0, dx, "first-footprint", trials=50000, seed=2)
    _within(r, 1 - dx / (2 * half_width(P, 2.0)))
    assert r.frequency > r.formula  # the formula is pessimistic for this scene


def _naive_scatterers(y: float, dx: float, eps: float, density: float, trials: int,
                      seed: int, h: float) -> tuple[int, int]:
    """Poisson scatterers drawn whole, both cones read; the first reading kept within h of y."""
    rng = np.random.default_rng(seed)
    top = y + h + eps
    x_lo, x_hi = -top * TAN, dx + top * TAN
    counts = rng.poisson(density * (x_hi - x_lo) * top, trials)
    owner = np.repeat(np.arange(trials), counts)
    px, py = rng.uniform(x_lo, x_hi, owner.size), rng.uniform(0, top, owner.size)
    order = np.lexsort((py, owner))
    owner, px, py = owner[order], px[order], py[order]
    c1, c2 = np.abs(px) <= py * TAN, np.abs(px - dx) <= py * TAN
    t1, i1 = np.unique(owner[c1], return_index=True)  # each trial's nearest in cone 1
    x1, y1 = px[c1][i1], py[c1][i1]
    t2, i2 = np.unique(owner[c2], return_index=True)
    y2 = np.full(trials, np.inf)
    y2[t2] = py[c2][i2]
    keep = np.abs(y1 - y) <= h
    agree = keep & (np.abs(y2[t1] - y1) <= eps)
    hits = agree & (x1 >= dx - y1 * TAN)
    return int(hits.sum()), int(agree.sum())


def test_the_scatterer_model_matches_a_naive_simulation():
    # a wide agreement band, so that another scatterer often answers the second cone
    hits, agreed = _naive_scatterers(1.0, 0.25, 0.15, 5.0, 120_000, seed=3, h=0.02)
    assert agreed > 800  # not vacuous
    naive = hits / agreed
    r = scene_frequency(P, 1.0, 0.25, "scatterers", trials=40000, seed=4, eps=0.15,
                        density=5.0)
    assert 0.4 < naive < 0.8  # the check is not at the trivial end
    se = math.sqrt(naive * (1 - naive) / agreed + r.stderr ** 2)
    assert abs(r.frequency - naive) <= 5 * se, (r.frequency, naive)
    # sparse scatterers, 1 cm resolution: agreeing readings nearly always saw one point
    sparse = scene_frequency(P, 2.0, 0.2, "scatterers", trials=20000, seed=5, density=1.0)
    assert sparse.frequency > 0.95 > sparse.formula


def test_the_walls_nearest_point_is_where_a_cone_edge_meets_it():
    rng = np.random.default_rng(5)
    x = np.linspace(-6, 6, 240_001)
    for _ in range(10):
        slope, d0, off = rng.uniform(-1, 1), rng.uniform(1, 4), rng.uniform(-0.5, 0.5)
        depth = d0 + slope * x
        inside = (np.abs(x - off) <= depth * TAN) & (depth > 0)
        near, at = _edge_depth(np.array([off]), TAN, np.array([d0]), np.array([slope]))
        assert near[0] == pytest.approx(depth[inside].min(), abs=1e-4)
        assert at[0] == pytest.approx(x[inside][np.argmin(depth[inside])], abs=1e-4)


def test_a_tilted_wall_rarely_gives_agreeing_readings_and_then_half_the_time_in_the_overlap():
    wide = scene_frequency(P, 2.0, 0.2, "plane", trials=40000, seed=6)
    # the readings differ by about dx tan(angle): they agree only for |angle| <~ eps/dx
    assert wide.agree_rate == pytest.approx(math.atan(0.01 / 0.2) / math.radians(30), rel=0.1)
    # the nearest point is on a cone edge: the overlap's edge on one side of the tilt,
    # outside the overlap on the other
    _within(wide, 0.5)
    assert ASSUMPTIONS["plane"].startswith("a plane wall")


def test_same_seed_same_result_and_bad_input_is_named():
    a = scene_frequency(P, 2.0, 0.2, "scatterers", trials=3000, seed=9)
    assert a == scene_frequency(P, 2.0, 0.2, "scatterers", trials=3000, seed=9)
    assert set(ASSUMPTIONS) == set(SCENES)
    with pytest.raises(ValueError, match=r"scene 'fog' must be one of"):
        scene_frequency(P, 2.0, 0.2, "fog")
    with pytest.raises(ValueError, match=r"must be below 2\*y\*tan\(theta\)"):
        scene_frequency(P, 2.0, 2.0, "union")
    with pytest.raises(ValueError, match=r"density must be a positive number"):
        scene_frequency(P, 2.0, 0.2, "scatterers", density=0.0)
    with pytest.raises(ValueError, match=r"max_angle must be in \[0, 90 deg - theta\)"):
        scene_frequency(P, 2.0, 0.2, "plane", max_angle=math.radians(85))
    with pytest.raises(ValueError, match=r"trials must be a whole number >= 1"):
        scene_frequency(P, 2.0, 0.2, "plane", trials=0)
