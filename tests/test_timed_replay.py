"""The proved worst case reached by the simulator: the witness schedule replayed in SimPy.

Item 4b of the timed-verification issue, second half, for the centralized scheme: the zone
checker's ``sup{obs.done}: r`` on the network of a study's own figures (made whole) comes
with a witness; :func:`des_robot.studies.timing.replay.replay_worst_case` runs the study's
simulation on the witness's instants (the controller's first pass, the onset) with a plank
that only the transducer of the witness's group sees, and measures the reaction with the
study's own metric. Each run is a schedule of the network, so no run may exceed the sup,
and the longest must come within 1 ms of it. The robots differ: the LABMATE's even ring of
24 or 8 in four groups, no start delay, and the warehouse AGV's uneven front fan of 8 in two
groups, 0.1 s start delay, its own command and state names.
"""

from __future__ import annotations

from fractions import Fraction

import pytest

from des_robot.paper.inputs import input_file
from des_robot.studies.timing.replay import replay_worst_case

CASES = [
    ("timing.py", 24, "serial"),
    ("agv_timing.py", None, "serial"),
    pytest.param("timing.py", 24, "parallel", marks=pytest.mark.slow),
    pytest.param("timing.py", 8, "serial", marks=pytest.mark.slow),
    pytest.param("agv_timing.py", None, "parallel", marks=pytest.mark.slow),
]


@pytest.mark.parametrize(("scenario", "sensors", "io"), CASES)
def test_the_witness_replayed_in_the_simulator_reaches_the_sup(scenario, sensors, io):
    r = replay_worst_case(str(input_file("sim", scenario)), sensors=sensors, io=io)
    assert r.sup > 0
    latencies = [run["latency"] for run in r.runs]
    assert any(lat is not None for lat in latencies), r.runs
    for run in r.runs:  # every run placed its onset where the witness has it
        assert run["onset"] is not None
        assert abs(run["onset"] - (r.onset + 1e-4)) < 2e-5, run
    # no run above the proof; the longest within 1 ms of it
    sup_s = float(r.sup) / 1000
    assert all(lat <= sup_s + 1e-9 for lat in latencies if lat is not None), (r.sup, r.runs)
    assert r.latency >= sup_s - 1e-3, (r.sup, r.runs)


def test_a_ring_whose_cones_overlap_is_refused_naming_why():
    with pytest.raises(ValueError, match="the ring's cones overlap"):
        replay_worst_case(str(input_file("sim", "timing.py")), sensors=48, io="parallel")


def test_the_replay_fixes_the_firing_time_to_whole_milliseconds():
    r = replay_worst_case(str(input_file("sim", "timing.py")), sensors=8, io="parallel",
                          shifts=(0.0,))
    assert r.t_m == pytest.approx(0.063)
    assert isinstance(r.sup, Fraction)
