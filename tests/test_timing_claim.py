"""The paper's timing claim: the verdicts a sweep's summary states, from synthetic summaries."""

from __future__ import annotations

from des_robot.studies.timing.claim import CLAIM, claim_lines, compare, verdict


def _entry(scheme: str, n: int, k: int, response: float, reaction: float,
           half: float = 0.01) -> dict:
    stat = {"mean": None, "ci95": None}
    return {"params": {"scheme": scheme, "sensors": n, "processors": k},
            "response_time": {"mean": {"mean": response, "ci95": half}, "max": stat},
            "reaction_latency": {"mean": {"mean": reaction, "ci95": half}, "max": stat}}


AXES = {"scheme": ["centralized", "distributed"], "sensors": [8, 48], "processors": [1, 4]}
ENTRIES = [
    # one processor: the central response grows more, the reactions are level
    _entry("centralized", 8, 1, 0.14, 0.56), _entry("centralized", 48, 1, 0.36, 0.75),
    _entry("distributed", 8, 1, 0.10, 0.55), _entry("distributed", 48, 1, 0.21, 0.74),
    # four processors: the distributed scheme reacts faster
    _entry("centralized", 8, 4, 0.14, 0.56), _entry("centralized", 48, 4, 0.36, 0.75),
    _entry("distributed", 8, 4, 0.10, 0.52), _entry("distributed", 48, 4, 0.10, 0.53),
]


def test_verdicts_need_the_intervals_apart():
    assert verdict((0.75, 0.01), (0.70, 0.01)) == "lower"
    assert verdict((0.70, 0.01), (0.75, 0.01)) == "higher"
    assert verdict((0.75, 0.03), (0.70, 0.03)) == "overlap"  # 0.72 < 0.73: they touch
    assert verdict((0.75, 0.0), (0.75, 0.0)) == "overlap"


def test_each_part_of_the_claim_is_judged_on_its_own_hardware():
    one, four = claim_lines(ENTRIES, AXES)
    assert one.startswith("equal hardware (one processor each): (a) holds")
    assert "(b) does not hold" in one
    assert "(the intervals overlap)" in one
    assert four.startswith("4 processors, which only the distributed scheme can use: (a) holds")
    assert "(b) holds" in four
    assert "0.530 ± 0.010 s (distributed lower, the intervals apart)" in four
    assert "95 % intervals apart" in CLAIM


def test_a_response_time_that_does_not_grow_faster_fails_part_a():
    flat = [_entry("centralized", 8, 1, 0.20, 0.6), _entry("centralized", 48, 1, 0.22, 0.6),
            _entry("distributed", 8, 1, 0.10, 0.6), _entry("distributed", 48, 1, 0.15, 0.6)]
    (line,) = claim_lines(flat, {**AXES, "processors": [1]})
    assert "(a) does not hold" in line


def test_no_verdict_without_both_schemes_or_several_sensor_counts():
    assert claim_lines(ENTRIES, {**AXES, "scheme": ["distributed"]}) == []
    assert claim_lines(ENTRIES, {**AXES, "sensors": [48]}) == []
    assert compare(ENTRIES, "reaction_latency", "mean", 24, processors=1) == "not measured"
    assert compare(ENTRIES, "reaction_latency", "mean", 48, processors=4).startswith(
        "centralized 0.750 ± 0.010 s, distributed 0.530 ± 0.010 s")
