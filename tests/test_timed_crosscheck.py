"""The zone checker against the digital-clock checker on random closed networks.

Two methods that share nothing but the model and the query parser: symbolic zones over dense
time, and explicit integer states (exact on closed networks, Henzinger, Manna and Pnueli,
ICALP 1992). On every generated network and query they must agree on ``holds`` and, for
``sup``, on the value. Skipped until the zone checker exists.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from des_robot.analysis.timed import digital
from des_robot.analysis.timed.query import parse_query
from tests.timed_family import Case, cases
from tests.timed_replay import holds_at, replay

zones = pytest.importorskip("des_robot.analysis.timed.zones")


@settings(max_examples=200, deadline=None)
@given(cases())
def test_zone_and_digital_agree(case: Case) -> None:
    query = parse_query(case.net, case.text)
    dense = zones.check(case.net, query)
    integer = digital.check(case.net, query)
    assert dense.holds == integer.holds, (case.text, str(dense), str(integer))
    if case.kind == "sup":
        assert dense.value == integer.value, (case.text, str(dense), str(integer))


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
