"""The crowding study on one seed (issue 23): ten robots to a lab, experiment 1's clients.

Without a supervisor, seed 5 has robots that creep into the wall (collision avoidance's STOP,
then the navigator's GO-FRWD, a few cm each time). With hold-stop (no GO-FRWD while the front
reads close) and collision avoidance answering at rest (``at_rest="FORWARD"``) no robot touches
the world, and the robots are not frozen to get there: they travel as far as without it.
docs/fleet.md has the study over seeds 0-9 (``benchmarks/fleet_crowding.py``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from des_robot.core.loader import load_file
from des_robot.experiments.scenario import load_scenario
from des_robot.studies.crowding import crowd, with_at_rest

ROOT = Path(__file__).resolve().parent.parent
UNTIL = 330.0  # seed 5's two creeps into the wall happen at 302.6 s and 324.7 s


@pytest.mark.slow
def test_hold_stop_with_at_rest_ends_the_creep_into_the_wall_without_freezing_the_robots():
    sc = load_scenario(ROOT / "sim" / "fleet.py", {"robots": 10, "per_lab": 10, "seed": 5})
    free = crowd(sc, UNTIL)
    assert free["robot_world"] >= 1  # the creep: the case the supervisor is for
    assert free["disabled"] == 0
    hold = load_file(ROOT / "sim" / "hold_stop.py").HOLD_STOP
    held = crowd(with_at_rest(sc, "FORWARD"), UNTIL, supervisors=[hold])
    assert held["robot_world"] == 0
    assert held["disabled"] > 0  # the supervisor did refuse forward commands
    assert held["distance"] >= 0.9 * free["distance"]
    assert held["stuck"] <= free["stuck"]
