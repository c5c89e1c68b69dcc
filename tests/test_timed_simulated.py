"""The proved worst case against the simulator: no simulated reaction may exceed it.

Item 4b of the timed-verification issue, for the centralized scheme (the distributed
pipeline is past the checker's reach): the timing study's runs on the report's scenario,
and the zone checker's ``sup{obs.done}: r`` on the network built from the same runs'
figures (:func:`des_robot.paper.proved.proved_rows`).
"""

from __future__ import annotations

import pytest

from des_robot.paper.inputs import input_file
from des_robot.paper.proved import proved_rows
from des_robot.studies.timing.runner import RunSpec, run


@pytest.mark.parametrize("io", ["serial", "parallel"])
@pytest.mark.parametrize("sensors", [8, 24])
def test_no_simulated_reaction_exceeds_the_proved_worst_case(sensors: int, io: str) -> None:
    path = str(input_file("sim", "timing.py"))
    rows = [run(RunSpec(path, "centralized", sensors, 1, seed, 40.0, io=io))
            for seed in range(6)]
    answered = sum(r["reaction_latency"]["n"] for r in rows)
    assert answered >= 6, "the runs must answer onsets for the comparison to mean anything"
    (point,) = proved_rows(path, rows)
    assert point["sup"] is not None
    assert point["simulated"] is not None
    # every answered reaction of every run, in ms, against the proof (same figures)
    assert point["simulated"] * 1e3 <= point["sup"] + 1e-6, point
    # and the proof is no looser than the analytic bound of the same rounded figures
    assert point["sup"] <= point["bound"], point
