"""Figures 5-10 drawn twice (issue 23, item 7): for the analysis's default parameters and
for the model's robot, each caption saying whose parameters it uses."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from des_robot.analysis.tolerance import SonarParams, rotate, sideways
from des_robot.core.loader import load_model
from des_robot.paper.geometry_figures import DX, PHI, Y, geometry_entries

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def entries(tmp_path_factory):
    out = tmp_path_factory.mktemp("geometry-robot")
    model = load_model(ROOT / "models" / "labmate.py")
    return out, model, geometry_entries(out, model)


def test_each_of_figures_5_to_10_is_drawn_for_both_and_says_which(entries):
    out, model, es = entries
    for n in range(5, 11):
        ours = [e for e in es if e.title.startswith(f"Figure {n}:")]
        robot = [e for e in es if e.title.startswith(f"Figure {n} for the simulated robot:")]
        assert len(ours) == len(robot) == 1, n
        assert ours[0].text.startswith("The analysis's default parameters")
        assert "r = 0.30 m" in ours[0].text
        assert robot[0].text.startswith(f"The simulated robot ({model.robot.name}: r = 0.38 m")
        assert "w_r = 45 deg/s" in robot[0].text
        assert ours[0].images != robot[0].images
        assert (out / robot[0].images[0]).stat().st_size > 5000


def test_the_robots_captions_carry_the_robots_numbers(entries):
    _, model, es = entries
    text = {e.title.split(":")[0]: e.text for e in es}
    p = SonarParams.for_robot(model.robot)
    assert p.r == pytest.approx(0.38)
    assert p.w_r == pytest.approx(math.radians(45.0))
    robot_time = sideways(p, Y, DX).move_time
    assert f"take {robot_time:.2f} s" in text["Figure 7 for the simulated robot"]
    assert "take 4.72 s" in text["Figure 7 for the simulated robot"]  # the figure
    assert "take 7.00 s" in text["Figure 7"]  # the defaults' 0.5 rad/s
    assert f"d_o = {rotate(p, Y, PHI).d_o:.3f} m" in text["Figure 10 for the simulated robot"]
    assert rotate(p, Y, PHI).d_o != rotate(SonarParams(), Y, PHI).d_o
