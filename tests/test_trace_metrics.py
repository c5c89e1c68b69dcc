"""The one distribution summary: its statistics, methods and refusals."""

from __future__ import annotations

import pytest

from des_robot.trace.distribution import SAMPLE_STATS, distribution
from des_robot.trace.metrics import broadcast_intervals, scan_to_broadcast


def test_keys_follow_the_statistics_asked_for():
    out = distribution([0.3, 0.1, 0.2], ("max", "n", "p50"), unit=1.0, digits=9)
    assert list(out) == ["max", "n", "p50"]
    assert out == {"max": 0.3, "n": 3, "p50": 0.2}


def test_rank_and_linear_percentiles_differ_as_documented():
    values = [1.0, 2.0, 3.0, 4.0]
    rank = distribution(values, ("p95",), unit=1.0)
    linear = distribution(values, ("p95",), percentile="linear", unit=1.0)
    assert rank == {"p95": 4.0}  # a value of the sample
    assert linear == {"p95": 3.85}  # between the two nearest
    assert distribution(values, SAMPLE_STATS, percentile="linear", unit=1.0)["mean"] == 2.5


def test_nearest_rank_is_the_value_at_the_rank():
    values = [float(i) for i in range(10, 0, -1)]
    assert distribution(values, ("p90", "p91", "median"), unit=1.0) == {
        "p90": 9.0, "p91": 10.0, "median": 5.5}


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"stats": ("n", "mode")}, r"statistic 'mode' must be one of \['n', 'mean', 'median', "
                               r"'max'\] or 'pNN'"),
    ({"stats": ("p101",)}, "statistic 'p101' must be one of"),
    ({"percentile": "nearest"}, r"percentile 'nearest' must be one of \['rank', 'linear'\]"),
])
def test_a_bad_statistic_or_method_is_refused_even_for_no_values(kwargs, message):
    with pytest.raises(ValueError, match=message):
        distribution([], **kwargs)


def test_the_two_live_measures_read_different_instants():
    recs = [{"t": 0.0, "kind": "scan"},
            {"t": 0.05, "kind": "command", "client": "ca", "command": "STOP", "arg": None},
            {"t": 0.1, "kind": "broadcast", "sender": "ca", "command": "STOP", "arg": None},
            {"t": 0.2, "kind": "broadcast", "sender": "robot", "command": "DONE", "arg": None},
            {"t": 0.4, "kind": "broadcast", "sender": "nav", "command": "GO", "arg": None}]
    assert scan_to_broadcast(recs, "ca") == [0.1]
    assert broadcast_intervals(recs) == [0.3]
