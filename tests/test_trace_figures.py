"""Figures saved by ``des_robot.trace.figures``: the same figure gives the same SVG bytes."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# a line clipped by a triangle: a clip path that is not a rectangle, whose id matplotlib
# before 3.9 drew from the clip object's id() (so it changed from process to process)
CLIPPED = """
import sys
from matplotlib.patches import Polygon
from des_robot.trace.figures import new_figure, save_figure

fig = new_figure(3, 3)
ax = fig.add_subplot()
line, = ax.plot([0, 1, 2], [0, 2, 1])
clip = Polygon([(0, 0), (2, 0), (1, 2)], closed=True, transform=ax.transData, fill=False)
ax.add_patch(clip)
line.set_clip_path(clip)
ax.set_title("clipped")
save_figure(fig, [sys.argv[1], sys.argv[2]])
"""


def _in_fresh_process(code: list[str], hash_seed: str) -> None:
    env = {**os.environ, "PYTHONHASHSEED": hash_seed}
    subprocess.run([sys.executable, *code], check=True, env=env, cwd=ROOT,
                   capture_output=True, timeout=300)


def test_a_figure_with_a_clip_path_gives_the_same_svg_in_two_processes(tmp_path):
    for tag, seed in (("a", "1"), ("b", "2")):
        _in_fresh_process(["-c", CLIPPED, str(tmp_path / f"{tag}.svg"),
                           str(tmp_path / f"{tag}.png")], seed)
    a, b = (tmp_path / "a.svg").read_bytes(), (tmp_path / "b.svg").read_bytes()
    assert b"<clipPath" in a
    assert a == b
    assert b"<dc:date>" not in a


def test_identical_runs_give_identical_trajectory_svgs(tmp_path):
    for tag, seed in (("a", "1"), ("b", "2")):
        _in_fresh_process(["-m", "des_robot.cli.main", "run", "sim/experiment2.py", "--seed",
                           "4", "--until", "60", "--out", str(tmp_path / tag)], seed)
    for name in ("trace.jsonl", "trajectory.svg"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
