"""The tolerance planner's choices on hand-computed cases."""

from __future__ import annotations

import math

import pytest
from helpers import T_M, TAN, WIDTH_1, X_MIN, Y
from hypothesis import given, settings
from hypothesis import strategies as st

from des_robot.analysis.tolerance import (
    STRATEGIES,
    InfeasibleRequest,
    Move,
    Read,
    SonarParams,
    Turn,
    plan,
    rotate,
)
from des_robot.errors import DesRobotError

P = SonarParams()


# -- hand-computed choices ----------------------------------------------------------------


def test_a_loose_tolerance_needs_one_reading():
    # 0.8 m >= 2 y tan(theta) = 0.7775 m: the first reading already suffices, in t_m.
    best = plan(P, Y, tolerance=0.8)
    assert best.strategy == "repeat"
    assert best.steps == (Read(0),)
    assert best.time == pytest.approx(T_M)
    assert best.tolerance == pytest.approx(WIDTH_1)
    assert best.probability == 1.0


def test_a_tolerance_is_reached_fastest_by_approaching():
    # Width 0.3 m needs a range y' = 0.3 / (2 tan) = 0.771683 m, so dy = 2 - y' = 1.228317 m.
    # Time: two readings + one decision + the drive = 2 t_m + t_d + dy / v_r = 4.269093 s.
    # (Only deterministic plans qualify at the default min_probability = 1.)
    best = plan(P, Y, tolerance=0.3)
    dy = Y - 0.3 / (2 * TAN)
    assert best.strategy == "approach"
    assert best.steps[1] == Move("forward", pytest.approx(dy))
    assert best.steps[::2] == (Read(0), Read(0))
    assert best.time == pytest.approx(2 * T_M + 0.05 + dy / 0.3)
    assert best.time == pytest.approx(4.269093, abs=1e-6)
    assert best.tolerance == pytest.approx(0.3)


def test_a_deadline_is_spent_driving_towards_the_point():
    # 3 s leave 3 - 2 t_m - t_d = 2.825297 s of driving: dy = 0.847589 m, and the width is
    # 2 (2 - 0.847589) tan = 0.448012 m.
    best = plan(P, Y, deadline=3.0)
    dy = (3.0 - 2 * T_M - 0.05) * 0.3
    assert best.strategy == "approach"
    assert best.time == pytest.approx(3.0)
    assert best.tolerance == pytest.approx(2 * (Y - dy) * TAN)
    assert best.tolerance == pytest.approx(0.448012, abs=1e-6)


def test_a_deadline_too_short_for_a_second_reading_gives_one_reading():
    # Any second reading costs at least 2 t_m + t_d = 0.1747 s > 0.1 s.
    best = plan(P, Y, deadline=0.1)
    assert best.strategy == "repeat"
    assert best.tolerance == pytest.approx(WIDTH_1)


def test_no_deadline_drives_up_to_y_min():
    # The approach stops at y_min: dy = 1.85 m, width 2 x_min = 0.058314 m,
    # time 2 t_m + t_d + 1.85 / 0.3 = 6.341370 s.
    best = plan(P, Y, deadline=math.inf)
    assert best.strategy == "approach"
    assert best.tolerance == pytest.approx(2 * X_MIN)
    assert best.time == pytest.approx(2 * T_M + 0.05 + 1.85 / 0.3)


def test_tolerance_below_the_physical_limit_is_infeasible():
    with pytest.raises(
        InfeasibleRequest,
        match=r"tolerance 0.01 m is below the physical limit 2\*x_min = 2\*y_min\*tan\(theta\) "
        r"= 0.05831 m",
    ) as info:
        plan(P, Y, tolerance=0.01)
    best = info.value.best
    assert best is not None
    assert best.strategy == "approach"
    assert best.tolerance == pytest.approx(2 * X_MIN)


def test_deadline_shorter_than_one_measurement_is_refused_naming_t_m():
    message = r"shorter than one measurement t_m = 2\*y_max/v_s = 0.06235 s"
    with pytest.raises(InfeasibleRequest, match=message) as info:
        plan(P, Y, deadline=0.05)
    assert info.value.best is not None
    assert info.value.best.steps == (Read(0),)


def test_infeasible_request_is_a_value_error_of_des_robot():
    assert issubclass(InfeasibleRequest, ValueError)
    assert issubclass(InfeasibleRequest, DesRobotError)


def test_sideways_at_a_given_probability():
    # Sideways alone to width 0.7 m: dx = 0.777521 - 0.7 = 0.077521 m; the point is in the
    # overlap with probability 0.7 / (0.777521 + 0.077521) = 0.818673 >= 0.5.
    # Time 2 t_m + t_d + pi / w_r (two quarter turns) + dx / v_r = 6.716293 s.
    best = plan(P, Y, tolerance=0.7, strategies=["sideways"], min_probability=0.5)
    dx = WIDTH_1 - 0.7
    assert best.strategy == "sideways"
    assert best.steps == (
        Read(0),
        Turn(-math.pi / 2),
        Move("forward", pytest.approx(dx)),
        Turn(math.pi / 2),
        Read(0),
    )
    assert best.probability == pytest.approx(0.7 / (WIDTH_1 + dx))
    assert best.time == pytest.approx(2 * T_M + 0.05 + math.pi / 0.5 + dx / 0.3)
    assert best.time == pytest.approx(6.716293, abs=1e-6)


def test_sideways_cannot_reach_a_tolerance_at_a_higher_probability():
    # Probability >= 0.9 allows dx <= 2z (1 - 0.9) / (1 + 0.9) = 0.040922 m, so the best
    # sideways width is 0.777521 - 0.040922 = 0.736599 m > 0.7 m.
    with pytest.raises(InfeasibleRequest, match=r"not reachable with probability >= 0.9") as info:
        plan(P, Y, tolerance=0.7, strategies=["sideways"], min_probability=0.9)
    best = info.value.best
    assert best is not None
    assert best.tolerance == pytest.approx(WIDTH_1 - WIDTH_1 * 0.1 / 1.9)
    assert best.probability == pytest.approx(0.9)


def test_the_neighbour_sensor_is_the_fastest_second_reading():
    # N = 24: phi = 15 deg. In the first sensor's frame the neighbour sits at
    # (-r sin phi, -r (1 - cos phi)) = (-0.077646, -0.010222); its inner edge (at phi - theta
    # = 4 deg from the axis) meets the line at depth 2 at
    # x = -0.077646 - (2 + 0.010222) tan(4 deg) = -0.218214, its outer edge (26 deg) at
    # x = -0.077646 - 2.010222 tan(26 deg) = -1.058097. Overlap with [-0.388761, 0.388761]:
    # 0.388761 - 0.218214 = 0.170547 m; union 0.388761 + 1.058097 = 1.446857 m;
    # probability 0.117874. Time 2 t_m + t_d = 0.174703 s: no plan with two readings is faster.
    best = plan(P, Y, tolerance=0.2, min_probability=0.1)
    assert best.strategy == "neighbour"
    assert best.steps == (Read(0), Read(1))
    assert best.tolerance == pytest.approx(0.170547, abs=1e-6)
    assert best.probability == pytest.approx(0.117874, abs=1e-6)
    assert best.time == pytest.approx(2 * T_M + 0.05)


def test_the_neighbour_sensor_wins_a_short_deadline():
    # Within 0.2 s: the neighbour gives 0.1705 m; rotating for the remaining 0.0253 s turns
    # only 0.0126 rad (width ~0.75 m) and driving covers 7.6 mm (width ~0.775 m).
    best = plan(P, Y, deadline=0.2, min_probability=0.1)
    assert best.strategy == "neighbour"
    assert best.tolerance == pytest.approx(0.170547, abs=1e-6)


def test_probabilistic_strategies_are_out_at_probability_one():
    # The neighbour's overlap holds the point with probability 0.118 only.
    message = r"with strategies \['neighbour'\] at probability >= 1"
    with pytest.raises(InfeasibleRequest, match=message) as info:
        plan(P, Y, tolerance=0.2, strategies=["neighbour"])
    assert info.value.best is None


def test_below_x_min_with_a_probability_by_approaching_then_moving_sideways():
    # At y_min the one-sensor width is 2 x_min = 0.058314 m. A sideways move at probability
    # >= 0.9 may be dx = 2 x_min (0.1 / 1.9) = 0.003069 m, giving 0.055245 m.
    # Time: three readings, two decisions, the drive of 1.85 m, two quarter turns and dx:
    # 3 t_m + 2 t_d + 1.85 / 0.3 + pi / 0.5 + dx / 0.3 = 12.747137 s.
    best = plan(
        P, Y, deadline=math.inf, strategies=["approach", "approach+sideways"], min_probability=0.9
    )
    dx = 2 * X_MIN * 0.1 / 1.9
    assert best.strategy == "approach+sideways"
    assert best.tolerance == pytest.approx(2 * X_MIN - dx)
    assert best.probability == pytest.approx(0.9)
    assert best.time == pytest.approx(3 * T_M + 2 * 0.05 + 1.85 / 0.3 + math.pi / 0.5 + dx / 0.3)


def test_approach_then_rotate_is_optimal_on_a_fine_grid():
    # With probability >= 0.5 a small turn narrows the overlap about (r + y sec^2) / w_r
    # ~ 1.2 m per second of turning, driving only 2 tan(theta) v_r = 0.117 m per second, so
    # the planner drives part of the way and then turns. Check its choice against a brute
    # force search over 1500 drive lengths.
    best = plan(P, Y, tolerance=0.3, strategies=["approach+rotate"], min_probability=0.5)
    assert best.strategy == "approach+rotate"
    assert best.tolerance <= 0.3 * (1 + 1e-9)
    assert best.probability >= 0.5 - 1e-12

    def fastest_turn(y_new):
        lo, hi = 0.0, 2 * math.atan(y_new * TAN / (P.r + y_new)) * (1 - 1e-9)
        if rotate(P, y_new, hi).overlap > 0.3:
            return None
        for _ in range(60):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if rotate(P, y_new, mid).overlap > 0.3 else (lo, mid)
        return hi if rotate(P, y_new, hi).probability >= 0.5 else None

    times = []
    for i in range(1, 1501):
        dy = 1.85 * i / 1500
        phi = fastest_turn(max(Y - dy, 0.15))
        if phi is not None:
            times.append(3 * T_M + 2 * 0.05 + dy / 0.3 + phi / 0.5)
    assert best.time == pytest.approx(min(times), abs=2e-3)
    assert best.time <= min(times) + 1e-9
    assert best.time < 4.269093 - 0.5  # clearly faster than driving alone


@settings(max_examples=15, deadline=None)
@given(width=st.floats(min_value=0.06, max_value=0.77), p_min=st.sampled_from([1.0, 0.9, 0.5]))
def test_tolerance_plans_meet_the_tolerance(width, p_min):
    best = plan(P, Y, tolerance=width, min_probability=p_min)
    assert best.tolerance <= width * (1 + 1e-9)
    assert best.probability >= p_min - 1e-9
    if p_min == 1.0:  # nothing beats driving to exactly the right range
        assert best.time == pytest.approx(2 * T_M + 0.05 + (Y - width / (2 * TAN)) / 0.3)


@settings(max_examples=15, deadline=None)
@given(deadline=st.floats(min_value=0.07, max_value=20.0), p_min=st.sampled_from([1.0, 0.9]))
def test_deadline_plans_meet_the_deadline(deadline, p_min):
    best = plan(P, Y, deadline=deadline, min_probability=p_min)
    assert best.time <= deadline * (1 + 1e-9)
    assert best.probability >= p_min - 1e-9
    assert best.tolerance <= WIDTH_1 * (1 + 1e-12)


def test_a_deadline_too_short_for_the_chosen_strategies():
    # A sideways move needs at least pi / w_r = 6.28 s of turning.
    with pytest.raises(InfeasibleRequest, match=r"deadline 1 s is too short") as info:
        plan(P, Y, deadline=1.0, strategies=["sideways"], min_probability=0.5)
    assert info.value.best is not None
    assert info.value.best.strategy == "repeat"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({}, r"exactly one of tolerance= or deadline="),
        ({"tolerance": 0.3, "deadline": 3.0}, r"exactly one of"),
        ({"tolerance": 0.3, "strategies": ["teleport"]}, r"must be one of \['repeat'"),
        ({"tolerance": 0.3, "strategies": []}, r"must not be empty"),
        ({"tolerance": 0.3, "min_probability": 0.0}, r"min_probability must be in \(0, 1\]"),
        ({"tolerance": -0.3}, r"tolerance must be a width > 0 m"),
        ({"deadline": 0.0}, r"deadline must be a time > 0 s"),
        ({"tolerance": 0.3, "n_sensors": 1}, r"n_sensors must be an integer >= 2"),
    ],
)
def test_bad_requests_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        plan(P, Y, **kwargs)


def test_a_reading_out_of_range_is_refused():
    with pytest.raises(ValueError, match=r"outside the sensor range"):
        plan(P, 11.0, tolerance=0.3)


def test_a_single_strategy_may_be_given_as_a_string():
    assert plan(P, Y, tolerance=0.3, strategies="approach").strategy == "approach"


def test_strategy_names():
    assert set(STRATEGIES) >= {"repeat", "approach", "sideways", "rotate", "neighbour"}


def test_a_tolerance_the_first_reading_meets_needs_no_strategy():
    # 2 * 2.13 * tan(11 deg) = 0.828 m <= 0.9 m: one reading answers, even if the caller
    # only allowed the neighbour strategy (this used to be refused as unreachable).
    p = SonarParams()
    got = plan(p, 2.13, tolerance=0.9, strategies=("neighbour",), min_probability=0.1)
    assert got.strategy == "repeat"
    assert got.tolerance == pytest.approx(2 * 2.13 * math.tan(math.radians(11)))
    assert got.probability == 1.0
