"""The second robot, models/scout.py: checked, rendered and simulated like the LABMATE, and its
scenario sim/scout.py free of collisions over ten seeds in every shipped world."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from des_robot.cli import main
from des_robot.core.loader import load_model
from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario
from des_robot.geometry.robot import body_for, ring_for

ROOT = Path(__file__).resolve().parent.parent
SCOUT = ROOT / "models" / "scout.py"
SCENARIO = ROOT / "sim" / "scout.py"


def test_scout_checks_and_renders(tmp_path, capsys):
    assert main(["check", str(SCOUT)]) == 0
    out = capsys.readouterr().out
    assert "every change of motion passes REST" in out
    assert main(["render", str(SCOUT), "--out", str(tmp_path), "--format", "dot,md"]) == 0
    assert (tmp_path / "scout.dot").is_file()
    assert "SPIN-LEFT 90" in (tmp_path / "avoid.md").read_text(encoding="utf-8")


def test_scout_is_not_the_labmate():
    m = load_model(SCOUT)
    ring = ring_for(m)
    assert ring.n == 16
    assert ring.axes is not None
    # two fans of eight, none of them looking straight sideways
    assert min(abs(abs(a) - math.pi / 2) for a in ring.angles) == pytest.approx(
        math.radians(20))
    assert body_for(m).radius == pytest.approx(0.2)
    assert m.automaton.initial == "REST"
    assert m.robot.drive.kind == "differential"
    assert m.robot.bindings["DRIVE"] == "forward"


@pytest.mark.parametrize(
    ("world", "until"),
    [("lab", 150.0), ("hallway", 150.0), ("doorway", 150.0),
     # the scenario's own 600 s, a few seconds per run
     pytest.param("lab", 600.0, marks=pytest.mark.slow),
     pytest.param("hallway", 600.0, marks=pytest.mark.slow),
     pytest.param("doorway", 600.0, marks=pytest.mark.slow)],
)
def test_scout_wanders_without_collisions_over_ten_seeds(world, until):
    sc = load_scenario(SCENARIO)
    moved = []
    for seed in range(10):
        prep = prepare(sc, world=world, seed=seed)
        prep.sim.run(until)
        records = prep.sim.trace.records
        assert not [r for r in records if r["kind"] == "collision"], (world, seed)
        moved.append(sum(1 for r in records if r["kind"] == "motion"))
        # the reaction table is used: the robot turns away from obstacles
        assert any(r["kind"] == "motion" and r.get("client") == "collision-avoidance"
                   for r in records), (world, seed)
    assert min(moved) > 20


def test_the_summary_measures_the_scouts_own_body(tmp_path):
    from des_robot.experiments.run import run_scenario
    from des_robot.trace.summary import min_clearance

    result = run_scenario(SCENARIO, tmp_path, seed=0, until=60.0)
    prep = prepare(load_scenario(SCENARIO))
    lines = (tmp_path / "trace.jsonl").read_text(encoding="utf-8").splitlines()
    records = [json.loads(line) for line in lines]
    own = min_clearance(prep.world, records, body_for(prep.model))
    assert result.summary["min_clearance"] == pytest.approx(own, abs=1e-6)
    # the 0.76 m LABMATE square along the same path would come much closer
    assert min_clearance(prep.world, records) < own - 0.1
