"""The paper's deadlock (issue 23): boxed in on all four sides, the robot stays stopped.

``sim/deadlock.py`` on ten seeds. With the sensor-event supervisor (``hold-deadlock``) every
run has a ``deadlock`` record (all four logical sensors entered close) and, from then on, the
robot's centre stays within 1 cm of where it was until the crate ahead (a mover) is pushed out
of the way at 30 s, and then it travels on; without it, the navigator's GO-FRWD creeps the
robot into the crate ahead in every run (the ablation).
"""

from __future__ import annotations

import pytest

from des_robot.core.loader import load_file
from des_robot.paper.deadlock import deadlock_run, displacement
from des_robot.paper.inputs import input_file

SEEDS = range(10)


@pytest.mark.parametrize("seed", SEEDS)
def test_supervised_robot_stays_within_a_centimetre(seed):
    r = deadlock_run(seed, supervised=True)
    assert r["deadlocks"] >= 1, "all sides never read close together"
    assert r["held"] is not None
    assert r["held"] < 0.01
    assert r["contacts"] == 0
    assert r["disabled"] > 0  # the navigator kept asking, and was refused
    assert r["travelled"] > 0.5  # the external help: the front cleared and it went on


@pytest.mark.parametrize("seed", SEEDS)
def test_without_the_supervisor_the_robot_creeps_into_the_crate(seed):
    r = deadlock_run(seed, supervised=False)
    assert r["deadlocks"] >= 1  # collision avoidance saw the deadlock, and STOPped
    assert r["crept"] > 0.2  # 3-4 cm a period, until the front touches the crate
    assert r["contacts"] >= 1
    assert r["end_state"] == "FAULT"  # the front bumper fired


def test_the_obstacle_that_moves_is_a_mover_that_waits():
    from des_robot.geometry import load_world
    from des_robot.paper.deadlock import help_time

    module = load_file(input_file("sim", "deadlock.py"))
    world = load_world(input_file("sim", "worlds", "deadlock.json"))
    [helper] = [m for m in world.movers if m.name == module.HELPER]
    assert helper.start == help_time() == 30.0
    # it boxes the robot in until then, and has left the front when it stops
    assert helper.footprint_at(0.0).equals(helper.footprint_at(29.9))
    assert helper.footprint_at(60.0).bounds[1] > 3.0 + 0.38


def test_displacement_reads_where_the_robot_was_at_a_time():
    recs = [{"t": 0.0, "kind": "motion", "x": 0.0, "y": 0.0, "v": 0.5},
            {"t": 2.0, "kind": "motion", "x": 1.0, "y": 0.0, "v": 0.0},
            {"t": 5.0, "kind": "end", "x": 1.0, "y": 0.0}]
    assert displacement(recs, since=1.0) == (0.5, (0.5, 0.0))
    assert displacement(recs, since=3.0) == (0.0, (1.0, 0.0))


@pytest.mark.slow
def test_the_report_entry(tmp_path):
    from des_robot.paper.deadlock import deadlock_entries

    [entry] = deadlock_entries(tmp_path, 0, lambda _s: None, seeds=range(2))
    assert (tmp_path / "deadlock" / "trajectory.png").exists()
    assert (tmp_path / "deadlock-unsupervised" / "trajectory.png").exists()
    assert "| 1 | hold-deadlock | 0.0 | 0 |" in entry.markdown
    assert "hold-deadlock" in entry.text
