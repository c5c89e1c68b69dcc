"""The report's fleet section is made from a real fleet run, figures from its summary."""

from __future__ import annotations

import json

from des_robot.paper.fleet import FLEET_ROBOTS, fleet_entries


def test_the_fleet_section_reports_the_run_it_made(tmp_path):
    steps: list[str] = []
    [entry] = fleet_entries(tmp_path, 0, steps.append)
    summary = json.loads((tmp_path / "fleet" / "summary.json").read_text())
    assert summary["robots"] == FLEET_ROBOTS
    assert f"{summary['robot_robot']} robot-robot contacts" in entry.text
    assert f"{summary['robot_world']} robot-world contacts" in entry.text
    assert entry.markdown.count("\n| r0") == FLEET_ROBOTS
    assert (tmp_path / entry.images[0]).is_file()
    assert steps
