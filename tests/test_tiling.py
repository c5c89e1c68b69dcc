"""Tiled worlds, and the large-world paths of the sonar and of contact they exercise."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from des_robot.experiments.fleet import LAB_DOORS
from des_robot.geometry import Motion, Pose, SonarRing, first_contact, load_world
from des_robot.geometry.sonar import ring as ring_module
from des_robot.geometry.tiling import tile_origin, tiled

LAB = Path(__file__).resolve().parent.parent / "sim" / "worlds" / "lab.json"


@pytest.fixture(scope="module")
def labs():
    lab = load_world(LAB)
    world, cols = tiled(lab, 9, **LAB_DOORS)
    return lab, world, cols


def test_tiles_keep_the_lab_and_join_by_doorways(labs):
    lab, world, cols = labs
    assert cols == 3
    assert len(world.obstacles) == 9 * len(lab.obstacles) + 2 * 2 * 3 * 2 + 4
    # every tile's start is free, and the doorway between tiles 0 and 1 is open
    for k in range(9):
        p = world.pose(f"start@{k % 3},{k // 3}")
        assert world.contains_free(shapely.Point(p.x, p.y))
    dx, _ = tile_origin(lab, 1, cols)
    door = shapely.box(dx - 0.3, 4.7, dx + 0.1, 5.5)
    assert world.contains_free(door)
    assert not world.contains_free(shapely.box(dx - 0.3, 2.0, dx + 0.1, 2.5))


def test_the_near_first_sonar_reads_what_the_reference_reads(labs, monkeypatch):
    _, world, _ = labs
    monkeypatch.setattr(ring_module, "_NEAR_FIRST", 100)  # this world takes that path
    assert len(world.segments) > ring_module._NEAR_FIRST
    ring = SonarRing()
    rng = np.random.default_rng(5)
    x0, y0, x1, y1 = world.bounds
    checked = 0
    while checked < 25:
        p = Pose(float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)),
                 float(rng.uniform(-math.pi, math.pi)))
        if not world.contains_free(shapely.Point(p.x, p.y).buffer(0.45)):
            continue
        out = np.full(ring.n, -1.0)
        ring.read_into(world, [(p, tuple(range(ring.n)))], out)
        np.testing.assert_allclose(out, ring.ranges_reference(world, p), atol=1e-9)
        checked += 1


def test_contact_in_a_large_world_is_the_contact_of_the_whole_world(labs, monkeypatch):
    _, world, _ = labs
    from des_robot.geometry import contact

    assert len(world.segments) > contact._LOCAL_ABOVE

    start = world.pose("start@1,1")
    cases = []
    for heading in np.linspace(-math.pi, math.pi, 13):
        for motion in (Motion.translate(0.3), Motion.translate(-0.3), Motion.rotate(0.8)):
            cases.append((Pose(start.x + 3.0, start.y - 1.0, float(heading)), motion))
    local = [first_contact(world, p, m, 30.0) for p, m in cases]
    monkeypatch.setattr(contact, "_LOCAL_ABOVE", 10**9)  # every segment of the world
    whole = [first_contact(world, p, m, 30.0) for p, m in cases]
    assert sum(t is not None for t in whole) >= 20
    for a, b in zip(local, whole, strict=True):
        assert (a is None) == (b is None)
        if a is not None:
            assert a == pytest.approx(b, abs=2e-6)
