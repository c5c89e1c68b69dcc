"""The emergency-exit experiment (sim/emergency.py): on ten seeds a cart runs into the
LABMATE's back, the bumper's STOP bypasses the server, FAULT follows and RESET brings it back."""

from __future__ import annotations

from pathlib import Path

import pytest

from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario
from des_robot.paper.emergency import EMERGENCY_SEEDS, bump_and_reset, emergency_entries

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "sim" / "emergency.py"


def _records(seed: int) -> list[dict]:
    prep = prepare(load_scenario(SCENARIO, seed=seed), seed=seed)
    prep.sim.run(30.0)
    return prep.sim.trace.records


@pytest.mark.parametrize("seed", range(10))
def test_the_bumper_fires_bypasses_the_server_and_is_reset(seed):
    recs = _records(seed)
    hits = [r for r in recs if r["kind"] == "collision"]
    assert len(hits) == 1, hits  # the cart, nothing else
    hit = hits[0]
    assert (hit["other"], hit["side"], hit["bumper"]) == ("cart", "back", "back")
    t = hit["t"]
    # the emergency exit: the robot's own STOP, at the contact's instant
    emergency = [r for r in recs if r["kind"] == "emergency"]
    assert [(r["t"], r["source"], r["command"]) for r in emergency] == [
        (t, "back-bumper", "STOP")]
    # no selection window chose a STOP, at the bump or ever in the run
    assert not [r for r in recs if r["kind"] == "select" and r["command"] == "STOP"]
    states = [r for r in recs if r["kind"] == "state"]
    bump = next(r for r in states if r["t"] == t)
    assert (bump["to"], bump["cause"]) == ("FAULT", "BUMP")
    reset = next(r for r in states if r["t"] > t)
    assert (reset["from"], reset["to"], reset["cause"]) == ("FAULT", "IDLE", "RESET")
    assert reset["t"] - t >= 2.0  # the recovery client waits its two seconds
    # the RESET was selected in a window (a client's command), sent by the recovery client
    assert any(r["kind"] == "select" and r["command"] == "RESET" and r["client"] == "recovery"
               for r in recs)
    assert any(r["kind"] == "motion" and r["t"] > reset["t"] and r["v"] > 0 for r in recs)
    # the cart stopped where it touched
    stop = [r for r in recs if r["kind"] == "mover"][-1]
    assert (stop["t"], stop["v"], stop["other"]) == (t, 0.0, "robot")
    outcome = bump_and_reset(recs)  # the report's reading of the same trace agrees
    assert outcome is not None
    assert not outcome["selected"]
    assert outcome["moved"]
    assert (outcome["t"], outcome["fault"], outcome["by"]) == (t, "FAULT", "RESET")


def test_bump_and_reset_sees_a_run_without_a_bump():
    assert bump_and_reset([{"t": 0.0, "kind": "start"}]) is None


@pytest.mark.slow
def test_the_report_entry_counts_the_ten_seeds(tmp_path):
    entries = emergency_entries(tmp_path, 0)
    assert len(entries) == 1
    assert not entries[0].missing
    e = entries[0]
    assert f"in {len(EMERGENCY_SEEDS)} of {len(EMERGENCY_SEEDS)} runs" in e.text
    assert "EMERGENCY STOP from back-bumper" in e.markdown
    assert (tmp_path / "emergency" / "trajectory.png").is_file()
    assert (tmp_path / "emergency" / "view.html").is_file()
