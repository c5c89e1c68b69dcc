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


def test_idle_robots_are_those_that_drove_less_than_the_threshold(tmp_path):
    from des_robot.paper.fleet import idle_robots

    records = [
        {"t": 0.0, "kind": "motion", "robot": "a", "v": 0.3},      # drives all along
        {"t": 0.0, "kind": "motion", "robot": "b", "v": 0.3},
        {"t": 10.0, "kind": "motion", "robot": "b", "v": 0.0},     # stops at 10 s
        {"t": 10.0, "kind": "state", "robot": "b", "to": "FAULT"},
        {"t": 0.0, "kind": "motion", "robot": "c", "v": 0.3},
        {"t": 19.8, "kind": "motion", "robot": "c", "v": 0.0},     # 0.06 m after 19.6 s
        {"t": 5.0, "kind": "end"},
    ]
    path = tmp_path / "trace.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    assert idle_robots(path, since=19.6, until=30.0) == {"b": "FAULT", "c": "?"}
    assert idle_robots(path, since=0.0, until=30.0) == {}
