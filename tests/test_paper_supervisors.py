"""des_robot.paper.supervisors: the report's supervisory-control section."""

from __future__ import annotations

from des_robot.paper.supervisors import supervisor_entries


def test_supervisor_section_shows_each_supervisor_and_the_runs(tmp_path) -> None:
    entries = supervisor_entries(tmp_path, seeds=range(2))
    titles = [e.title for e in entries]
    assert titles == ["Supervisor: no-back-after-bump", "Supervisor: at-most-two-turns",
                      "Supervised runs: the restless client on 2 seeds"]
    spin = entries[1]
    assert "| IDLE|IDLE/2 | TURN-RIGHT, TURN-LEFT |" in spin.markdown
    assert "FAIL" not in spin.text
    runs = entries[2]
    assert "supervised, 0 of 2." in runs.text
    assert runs.markdown.count("| yes |") == 2
