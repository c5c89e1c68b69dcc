"""The zone checker against the digital-clock checker on random closed networks.

Two methods that share nothing but the model and the query parser: symbolic zones over dense
time, and explicit integer states (exact on closed networks, Henzinger, Manna and Pnueli,
ICALP 1992). On every generated network and query they must agree on ``holds`` and, for
``sup``, on the value, except where integer time is known to see less: a deadlock or a
time-lock that dense time reaches only at fractional times (des_robot.analysis.timed.digital
explains why). There the digital answer must still be sound (what it finds is real) and the
zone checker's witness must pass through a fractional time. Skipped until the zone checker
exists.
"""

from __future__ import annotations

from fractions import Fraction

import pytest
from hypothesis import given, settings

from des_robot.analysis.timed import digital
from des_robot.analysis.timed.query import Answer, parse_query
from tests.timed_family import Case, cases
from tests.timed_replay import holds_at, replay

zones = pytest.importorskip("des_robot.analysis.timed.zones")


@settings(max_examples=200, deadline=None)
@given(cases())
def test_zone_and_digital_agree(case: Case) -> None:
    query = parse_query(case.net, case.text)
    dense = zones.check(case.net, query)
    integer = digital.check(case.net, query)
    why = (case.text, str(dense), str(integer))
    locking = case.kind == "response" or any(t.deadlock for t in query.predicate.terms)
    if not locking:
        assert dense.holds == integer.holds, why
        if case.kind == "sup":
            assert dense.value == integer.value, why
        return
    if case.kind == "sup":
        # over fewer states: no larger, and present only where dense time has some
        assert _rank(integer) <= _rank(dense), why
        return
    # an integer state the digital search found is a dense state too
    found_by_digital = integer.holds if case.kind == "reach" else not integer.holds
    if found_by_digital:
        assert dense.holds == integer.holds, why
    elif dense.holds != integer.holds:
        assert dense.witness is not None, why
        assert any(s.time.denominator != 1 for s in dense.witness), why


def _rank(ans: object) -> tuple[int, Fraction]:
    """A sup answer on one scale: nothing satisfies p < a value < unbounded."""
    assert isinstance(ans, Answer)
    if not ans.holds:
        return (0, Fraction(0))
    return (2, Fraction(0)) if ans.value is None else (1, ans.value)


@settings(max_examples=100, deadline=None)
@given(cases(kinds=("reach", "invariant")))
def test_zone_witnesses_replay(case: Case) -> None:
    # the zone checker's schedules (rational times) pass the same replay as the digital
    # one's, and end where the answer says (a delay at the end is a row with no edges)
    query = parse_query(case.net, case.text)
    dense = zones.check(case.net, query)
    if dense.witness is None or any(t.deadlock for t in query.predicate.terms):
        return
    locs, vals, clocks = replay(case.net, dense)
    assert holds_at(case.net, query.predicate, locs, vals, clocks) == (case.kind == "reach")


@settings(max_examples=150, deadline=None)
@given(cases(kinds=("reach", "invariant", "sup")))
def test_lu_and_m_extrapolation_agree(case: Case) -> None:
    # Extra+_LU (the default where exact) against Extra_M: the same answers and values; a
    # query that asks for deadlock runs under Extra_M either way (the state counts are not
    # compared: a coarser zone found earlier may prune differently, and either may be larger)
    query = parse_query(case.net, case.text)
    lu = zones.check(case.net, query)
    m = zones.check(case.net, query, extrapolation="m")
    why = (case.text, str(lu), str(m))
    assert (lu.holds, lu.value, lu.attained) == (m.holds, m.value, m.attained), why
