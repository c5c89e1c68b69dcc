"""The paper's Figures 3-10 drawn from the code's geometry, and the scene-model entry."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from des_robot.analysis.tolerance import SonarParams, approach, half_width, rotate, sideways
from des_robot.core.loader import load_model
from des_robot.paper.geometry_figures import DX, DY, PHI, SCENE_RUNS, Y, geometry_entries

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def entries(tmp_path_factory):
    out = tmp_path_factory.mktemp("geometry")
    return out, geometry_entries(out, load_model(ROOT / "models" / "labmate.py"))


def test_figures_3_to_10_each_with_its_section_and_an_image(entries):
    out, es = entries
    numbers = [int(m.group(1)) for e in es if (m := re.match(r"Figure (\d+):", e.title))]
    assert numbers == list(range(3, 11))
    for e in es:
        assert e.section.startswith("Section")
        (image,) = e.images
        assert (out / image).stat().st_size > 5000, image
        assert e.text.endswith(".")


def test_the_captions_carry_the_formulas_own_numbers(entries):
    _, es = entries
    text = {e.title.split(":")[0]: e.text for e in es}
    p = SonarParams()
    assert f"{2 * half_width(p, Y):.3f} m" in text["Figure 4"]
    assert f"{approach(p, Y, DY).width:.3f} m" in text["Figure 5"]
    s = sideways(p, Y, DX)
    assert f"2z - dx = {s.overlap:.3f} m" in text["Figure 7"]
    assert f"= {s.probability:.3f}" in text["Figure 8"]
    assert "uniform over the union" in text["Figure 8"]  # the scene assumption beside it
    r = rotate(p, Y, PHI)
    assert f"d_o = {r.d_o:.3f} m" in text["Figure 10"]
    assert f"{math.degrees(PHI):g} deg" in text["Figure 10"]
    # Figure 3 is drawn from the model: its clients and queries are named in the caption's figure
    assert "emergency exit" in text["Figure 3"]


def test_the_scene_entry_tabulates_every_scene_model(entries):
    _, es = entries
    scene = es[-1]
    assert scene.title.startswith("The sideways probability under other scene models")
    rows = [line for line in scene.markdown.splitlines() if line.startswith("| ")][1:]
    assert len(rows) == len(SCENE_RUNS)
    formula = sideways(SonarParams(), Y, DX).probability
    freq = {}
    for row, (_, label, _) in zip(rows, SCENE_RUNS, strict=True):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[0] == label
        assert cells[-1] == f"{formula:.3f}"
        freq[label] = float(cells[3].split(" ± ")[0])
    # the formula's own scene reproduces it; the others do not
    assert freq["union (the formula's assumption)"] == pytest.approx(formula, abs=0.015)
    assert freq["point scatterers, 1 per m^2"] > 0.95
    assert abs(freq["plane at up to 5 deg"] - 0.5) < 0.03
    assert re.search(r"ranges from 0\.\d\d to 1\.00", scene.text)


# Figures 5-10 drawn twice (issue 23, item 7): for the analysis's defaults and for the
# model's robot, each caption saying whose parameters it uses

def test_each_of_figures_5_to_10_is_drawn_for_both_and_says_which(entries):
    out, es = entries
    model = load_model(ROOT / "models" / "labmate.py")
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
    _, es = entries
    model = load_model(ROOT / "models" / "labmate.py")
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
