"""Experiment 4: locating a doorway's edge; its placements, its sweep, table and plot."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from des_robot.experiments.run import run_scenario
from des_robot.geometry import footprint, load_world
from des_robot.runtime.system import ring_for
from des_robot.studies.requests.doorway import CONFIGS, jambs, placement, placements, sweep
from des_robot.studies.requests.tradeoff import table, table_markdown

ROOT = Path(__file__).resolve().parent.parent
DOORWAY = ROOT / "sim" / "worlds" / "doorway.json"


@pytest.fixture(scope="module")
def world():
    return load_world(DOORWAY)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("e4")
    result = run_scenario(ROOT / "sim" / "experiment4.py", out)
    return result, out


def test_jambs_are_the_doorways_corners(world):
    assert jambs(world) == {"west": (3.5, 4.0), "east": (4.5, 4.0)}


def test_placements_look_squarely_at_the_wall_beside_the_corner(world, labmate):
    ring = ring_for(labmate)
    p = placement(world, ring, "west", 2.0, 0.2)
    axis = p.start.heading + ring.angles[0]
    assert math.degrees(axis) == pytest.approx(90.0)
    apex = (p.start.x + 0.38 * math.cos(axis), p.start.y + 0.38 * math.sin(axis))
    assert apex == pytest.approx((3.7, 2.0))
    assert p.offset == pytest.approx(-0.2)  # the corner is left of the axis
    # the transducer really sees the corner first
    scan = ring.scan(world, p.start)
    assert scan.points[0] == pytest.approx([3.5, 4.0])
    for q in placements(world, ring, 10, np.random.default_rng(0)):
        assert world.contains_free(footprint(q.start))
        assert ring.scan(world, q.start).points[0] == pytest.approx(q.corner)


def test_placement_errors_name_the_problem(world, labmate):
    ring = ring_for(labmate)
    with pytest.raises(ValueError, match=r"jamb 'north' must be one of \['east', 'west'\]"):
        placement(world, ring, "north", 2.0, 0.2)
    with pytest.raises(ValueError, match=r"offset 0.5 m must be in \(0, 0.3888\) m"):
        placement(world, ring, "west", 2.0, 0.5)
    with pytest.raises(ValueError, match="puts the robot inside an obstacle or outside world"):
        placement(world, ring, "west", 3.8, 0.2)


def test_a_small_sweep_gives_one_table_line_per_tolerance_and_strategy(world, labmate):
    ring = ring_for(labmate)
    places = placements(world, ring, 3, np.random.default_rng(1))
    rows = sweep(labmate, world, ring, places, [0.5, 0.2], CONFIGS[:3], standoff=0.7)
    assert len(rows) == 2 * 3 * 3
    entries = table(rows)
    assert [(e["tolerance"], e["config"]) for e in entries] == [
        (0.5, "approach"), (0.5, "sideways"), (0.5, "rotate"),
        (0.2, "approach"), (0.2, "sideways"), (0.2, "rotate")]
    refused = entries[3]
    assert refused["answered"] == 0
    assert "standoff limit" in refused["refusal"]
    md = table_markdown(entries, title="t")
    assert md.count("\n| 0.5 |") == 3
    assert "below the standoff limit" in md


def test_experiment4_writes_its_table_and_plot(run):
    result, out = run
    for name in ("trace.jsonl", "summary.json", "trajectory.png", "requests.json",
                 "requests.md", "experiment4.md", "experiment4.json", "tradeoff.png"):
        assert (out / name).stat().st_size > 0, name
    assert result.summary["collisions"] == 0
    assert result.summary["goal_reached"]
    assert (out / "tradeoff.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads((out / "experiment4.json").read_text(encoding="utf-8"))
    tols, names = data["tolerances"], [c.name for c in CONFIGS]
    assert [(e["tolerance"], e["config"]) for e in data["table"]] == [
        (t, n) for t in tols for n in names]
    md = (out / "experiment4.md").read_text(encoding="utf-8")
    assert md.startswith("# Experiment 4: locating a doorway's edge")


def test_experiment4_claims_are_sound_and_the_corner_is_the_target(run):
    _, out = run
    rows = json.loads((out / "experiment4.json").read_text(encoding="utf-8"))["runs"]
    answered = [r for r in rows if r["status"] == "answered"]
    assert len(answered) > 0.8 * len(rows)
    assert all(r["first_is_corner"] for r in answered)
    # certain claims (edge strips, single arcs) always hold the corner
    assert all(r["within"] for r in answered if r["outcome"] != "same")
    # every failure is the planner refusing, never a lost or crashed request
    assert {r["status"] for r in rows} <= {"answered", "refused"}
    # the worst-case bound with the robot's overheads holds (the planner's time alone need
    # not: its sideways turns 180 degrees where the merged turns need 165)
    assert all(r["time"] <= r["expected_time"] for r in answered)
    # rotating is the fast and accurate way to locate the edge here
    entries = json.loads((out / "experiment4.json").read_text(encoding="utf-8"))["table"]
    rot = [e for e in entries if e["config"] == "rotate"]
    app = [e for e in entries if e["config"] == "approach" and e["answered"]]
    assert all(e["time"] < 1.0 for e in rot)
    assert all(e["time"] > 3.0 for e in app)
    assert sum(e["met"] for e in rot) > sum(e["met"] for e in app)


def test_experiment4_main_run_meets_its_requests(run):
    _, out = run
    data = json.loads((out / "requests.json").read_text(encoding="utf-8"))
    assert data["summary"]["requests"] == 3
    assert data["summary"]["met"] == 3
    deadline = [r for r in data["requests"] if r["deadline"] is not None]
    assert deadline
    assert all(r["time"] <= r["deadline"] for r in deadline)
