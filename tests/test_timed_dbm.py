"""Difference-bound matrices checked against brute force on grids of rational points."""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from des_robot.analysis.timed.dbm import (
    INF,
    LE_ZERO,
    bound,
    close,
    constrain,
    contains,
    decode,
    down,
    extrapolate,
    extrapolate_lu,
    free,
    includes,
    intersect,
    reset,
    subtract,
    to_string,
    up,
    zero,
)

# Two clocks, constants in [-4, 4]: a zone with integer constants that is not empty holds a
# point whose fractional parts are multiples of 1/(n+1) (the regions' corner points), and
# nothing interesting happens above 4 + 4, so the quarter grid on [0, 9] decides emptiness,
# membership and inclusion exactly.
N = 2
Q = Fraction(1, 4)
GRID = [Q * k for k in range(37)]
POINTS = [(Fraction(0), a, b) for a in GRID for b in GRID]

Atom = tuple[int, int, int, bool]
atoms = st.lists(st.tuples(st.integers(0, N), st.integers(0, N), st.integers(-4, 4),
                           st.booleans()).filter(lambda t: t[0] != t[1]), max_size=5)


def universe(n: int = N) -> np.ndarray:
    """Clocks non-negative, nothing else."""
    z = np.full((n + 1, n + 1), INF, dtype=np.int64)
    z[0, :] = LE_ZERO
    np.fill_diagonal(z, LE_ZERO)
    return z


def sat(cons: list[Atom], p: tuple[Fraction, ...]) -> bool:
    """Brute force: every ``x_i - x_j < c`` / ``<= c`` holds at ``p`` (clocks >= 0)."""
    return all(v >= 0 for v in p) and all(
        (p[i] - p[j] < c) if strict else (p[i] - p[j] <= c) for i, j, c, strict in cons)


def build(cons: list[Atom]) -> np.ndarray | None:
    z = universe()
    for i, j, c, strict in cons:
        z[i, j] = min(z[i, j], bound(c, strict))
    return close(z)


def test_bound_encoding_orders_bounds():
    assert bound(3, True) < bound(3, False) < bound(4, True)
    assert decode(bound(-2, True)) == (-2, True)
    assert decode(INF) is None


@settings(max_examples=60, deadline=None)
@given(atoms)
def test_close_is_membership_and_emptiness_and_idempotent(cons):
    z = build(cons)
    inside = [p for p in POINTS if sat(cons, p)]
    if z is None:
        assert inside == []
        return
    assert inside, "closure says non-empty but no grid point satisfies the constraints"
    assert all(contains(z, p) == sat(cons, p) for p in POINTS)
    again = close(z)
    assert again is not None
    assert (again == z).all()


@settings(max_examples=60, deadline=None)
@given(atoms, st.tuples(st.integers(0, N), st.integers(0, N), st.integers(-4, 4),
                        st.booleans()).filter(lambda t: t[0] != t[1]))
def test_constrain_incremental_equals_full_closure(cons, extra):
    z = build(cons)
    if z is None:
        return
    i, j, c, strict = extra
    inc = constrain(z, i, j, bound(c, strict))
    full = build([*cons, extra])
    assert (inc is None) == (full is None)
    if inc is not None:
        assert (inc == full).all()


@settings(max_examples=40, deadline=None)
@given(atoms)
def test_up_is_some_earlier_point_plus_a_delay(cons):
    z = build(cons)
    if z is None:
        return
    u = up(z)
    delays = [Fraction(k, 8) for k in range(73)]
    for p in POINTS[::7]:
        earlier = any(min(p[1:]) >= d and sat(cons, tuple(v - d if k else v
                                                             for k, v in enumerate(p)))
                      for d in delays)
        assert contains(u, p) == earlier, p


@settings(max_examples=40, deadline=None)
@given(atoms, st.sampled_from([[1], [2], [1, 2]]))
def test_reset_is_image_of_setting_clocks_to_zero(cons, clocks):
    z = build(cons)
    if z is None:
        return
    r = reset(z, clocks)
    values = [Fraction(k, 8) for k in range(73)]
    # preimages of points below 4 need values below 4 + 4 only, which the grid covers
    for p in [p for p in POINTS if max(p) <= 4]:
        if any(p[x] != 0 for x in clocks):
            assert not contains(r, p)
            continue
        pre = any(sat(cons, tuple(choice[clocks.index(k)] if k in clocks else v
                                  for k, v in enumerate(p)))
                  for choice in itertools.product(values[::2] if len(clocks) == 2 else values,
                                                  repeat=len(clocks)))
        assert contains(r, p) == pre, p


@settings(max_examples=60, deadline=None)
@given(atoms, atoms)
def test_inclusion_and_intersection_against_points(a_cons, b_cons):
    a, b = build(a_cons), build(b_cons)
    if a is None or b is None:
        return
    in_a = {p for p in POINTS if sat(a_cons, p)}
    in_b = {p for p in POINTS if sat(b_cons, p)}
    assert includes(a, b) == (in_b <= in_a)
    both = intersect(a, b)
    assert (both is None) == (not in_a & in_b)
    if both is not None:
        assert all(contains(both, p) == (p in in_a and p in in_b) for p in POINTS[::3])


@settings(max_examples=60, deadline=None)
@given(atoms, st.tuples(st.integers(0, 4), st.integers(0, 4)))
def test_extrapolation_grows_zone_is_idempotent_and_exact_below_the_constants(cons, m):
    z = build(cons)
    if z is None:
        return
    mm = (0, *m)
    e = extrapolate(z, mm)
    assert includes(e, z)
    assert (extrapolate(e, mm) == e).all()
    # points with every clock at most its constant are region-distinct from points above,
    # so extrapolation adds none of them unless the zone had one region-equivalent
    assert (extrapolate(z, (0, 100, 100)) == z).all()


@settings(max_examples=80, deadline=None)
@given(atoms, st.tuples(*[st.integers(-1, 4)] * 4))
def test_lu_extrapolation_is_coarser_than_extra_m_and_exact_above_the_constants(cons, lu):
    # Extra_M(Z) with M = max(L, U) lies inside Extra+_LU(Z) (Behrmann et al. 2006,
    # section 4): the LU abstraction only ever adds to what Extra_M adds
    z = build(cons)
    if z is None:
        return
    low, high = (0, lu[0], lu[1]), (0, lu[2], lu[3])
    e = extrapolate_lu(z, low, high)
    m = (0, *(max(a, b, 0) for a, b in zip(low[1:], high[1:], strict=True)))
    assert includes(e, extrapolate(z, m))
    assert includes(e, z)
    assert (extrapolate_lu(z, (0, 100, 100), (0, 100, 100)) == z).all()


def test_lu_extrapolation_keeps_a_clock_read_from_below_by_its_upper_bounds():
    # r compared from below only (a sup's clock): how early it may be is forgotten, how late
    # it may be is kept, and so is the other clock's zone
    z = constrain(constrain(up(zero(2)), 1, 0, bound(4, False)), 0, 1, bound(-3, True))
    assert to_string(z, ["x", "r"]) == "x>3 && x<=4 && r>3 && r<=4 && x-r==0"
    e = extrapolate_lu(z, (0, 9, 9), (0, 9, -1))
    assert to_string(e, ["x", "r"]) == "x>3 && x<=4 && r<=4 && x-r>=0"
    # a clock never compared at all keeps nothing but its non-negativity
    assert to_string(extrapolate_lu(z, (0, 9, -1), (0, 9, -1)), ["x", "r"]) == "x>3 && x<=4"


def test_extrapolation_drops_a_bound_above_the_constant():
    z = constrain(constrain(up(zero(1)), 1, 0, bound(7, False)), 0, 1, bound(-6, True))
    assert to_string(z, ["x"]) == "x>6 && x<=7"
    assert to_string(extrapolate(z, (0, 3)), ["x"]) == "x>3"
    assert to_string(extrapolate(z, (0, 7)), ["x"]) == "x>6 && x<=7"


@pytest.mark.parametrize(("cons", "text"), [
    ([], "true"),
    ([(1, 0, 3, False), (0, 1, -3, False)], "x==3"),
    ([(1, 2, 2, True)], "x-y<2"),
    ([(2, 1, -1, False)], "x>=1 && x-y>=1"),
])
def test_to_string(cons, text):
    assert to_string(build(cons), ["x", "y"]) == text
    assert to_string(None, ["x", "y"]) == "false"


@settings(max_examples=40, deadline=None)
@given(atoms, st.sampled_from([1, 2]))
def test_free_forgets_one_clock(cons, x):
    z = build(cons)
    if z is None:
        return
    f = free(z, x)
    values = [Fraction(k, 8) for k in range(73)]
    for p in [p for p in POINTS if max(p) <= 4]:
        pre = any(sat(cons, tuple(v if k == x else c for k, c in enumerate(p))) for v in values)
        assert contains(f, p) == pre, p


@settings(max_examples=40, deadline=None)
@given(atoms)
def test_down_is_some_later_point_minus_a_delay(cons):
    z = build(cons)
    if z is None:
        return
    dz = down(z)
    delays = [Fraction(k, 8) for k in range(73)]
    for p in [p for p in POINTS if max(p) <= 4]:
        later = any(sat(cons, tuple(v + d if k else v for k, v in enumerate(p)))
                    for d in delays)
        assert contains(dz, p) == later, p


@settings(max_examples=60, deadline=None)
@given(atoms, atoms)
def test_subtract_is_disjoint_pieces_covering_the_difference(a_cons, b_cons):
    a, b = build(a_cons), build(b_cons)
    if a is None or b is None:
        return
    pieces = subtract(a, b)
    for p in POINTS[::2]:
        inside = [q for q in pieces if contains(q, p)]
        assert len(inside) <= 1
        assert bool(inside) == (sat(a_cons, p) and not sat(b_cons, p)), p


@settings(max_examples=60, deadline=None)
@given(atoms, st.tuples(*[st.integers(-1, 4)] * 2), st.sampled_from([(-1, 4), (4, -1), (-1, -1)]))
# y reaches 2 < y < x - 1 from y = 1/2 at x = 13/4 only by raises between quarters
@example([(0, 2, -2, True), (2, 1, -1, True)], (0, 0), (4, -1))
def test_lu_extrapolation_short_cut_is_the_closure(cons, low, high):
    # where only lower bounds of clocks never compared from above are dropped, the result
    # is written down without Floyd-Warshall: it must be canonical, and be the set of
    # points that reach the zone by raising those clocks alone
    from des_robot.analysis.timed import dbm
    z = build(cons)
    if z is None:
        return
    e = extrapolate_lu(z, (0, *low), (0, *high))
    assert (close(e) == e).all()
    assert includes(e, z)
    never = (False, high[0] < 0, high[1] < 0)
    freed = dbm._lower_freed(z, np.array(never))
    assert (close(freed) == freed).all()
    # the zone's bounds are whole and the points on quarters, so an interval of raises that
    # reaches the zone is bounded by quarters: it holds an eighth whenever it is not empty
    raises = [Fraction(k, 8) for k in range(81)] + [Fraction(40)]
    both = never[1] and never[2]
    for p in POINTS[::97 if both else 23]:
        ok = any(contains(z, (Fraction(0), p[1] + a, p[2] + b))
                 for a in (raises if never[1] else [0]) for b in (raises if never[2] else [0]))
        assert contains(freed, p) == ok, (p, to_string(z, ["x", "y"]))
