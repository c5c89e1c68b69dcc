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

zones = pytest.importorskip("des_robot.analysis.timed.zones")

# far above any finite supremum these small networks have (constants <= 4, few locations),
# so "past the bound" on the digital side means unbounded on the zone side
SUP_BOUND = 60


@settings(max_examples=200, deadline=None)
@given(cases())
def test_zone_and_digital_agree(case: Case) -> None:
    query = parse_query(case.net, case.text)
    dense = zones.check(case.net, query)
    integer = digital.check(case.net, query, sup_bound=SUP_BOUND)
    assert dense.holds == integer.holds, (case.text, str(dense), str(integer))
    if case.kind == "sup":
        assert dense.value == integer.value, (case.text, str(dense), str(integer))
