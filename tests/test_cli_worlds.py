"""``des-robot worlds``: what a bare world name finds, and where, from any folder."""

from __future__ import annotations

import json
from pathlib import Path

from helpers import assert_one_line_error

from des_robot.cli import main

ROOT = Path(__file__).resolve().parent.parent


def test_lists_the_shipped_worlds_from_any_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["worlds"]) == 0
    out = capsys.readouterr().out
    for name in ("lab", "hallway", "doorway"):
        assert any(line.split()[:2] == [name, "package"] for line in out.splitlines()), out
    assert f"searched, in order: {tmp_path}" in out


def test_a_world_beside_the_scenario_comes_first(tmp_path, capsys):
    (tmp_path / "worlds").mkdir()
    (tmp_path / "worlds" / "lab.json").write_text(
        json.dumps({"boundary": [[0, 0], [3, 0], [3, 3], [0, 3]]}), encoding="utf-8")
    (tmp_path / "s.py").write_text("", encoding="utf-8")
    assert main(["worlds", "--scenario", str(tmp_path / "s.py")]) == 0
    line = next(row for row in capsys.readouterr().out.splitlines() if row.startswith("lab "))
    assert "scenario folder" in line
    assert "3 x 3 m" in line


def test_a_missing_scenario_is_one_line(tmp_path, capsys):
    assert main(["worlds", "--scenario", str(tmp_path / "nope.py")]) == 2
    assert_one_line_error(capsys.readouterr().err, r"nope\.py: no such scenario file")
