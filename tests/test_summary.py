"""The run summary's travel figures (``des_robot.trace.summary``), on hand-made records."""

from __future__ import annotations

import math

import pytest
import shapely

from des_robot.geometry import World
from des_robot.trace.summary import cells_visited, centre_offsets, path_points, stuck_episodes


def motion(t, x, y, heading=0.0, v=0.0, w=0.0):
    return {"t": t, "kind": "motion", "x": x, "y": y, "heading": heading, "v": v, "w": w}


def test_cells_visited_counts_the_squares_the_centre_crosses():
    # 2 m east at 0.5 m/s from (0.25, 0.25): cells x = 0..4 of row 0; then a turn in place
    records = [motion(0.0, 0.25, 0.25, v=0.5), motion(4.0, 2.25, 0.25, w=1.0),
               {"t": 5.0, "kind": "end"}]
    assert cells_visited(records) == 5
    assert cells_visited(records, cell=1.0) == 3
    pts = path_points(records, step=0.5)
    assert pts[0][:2] == (0.25, 0.25)
    assert pts[4][:2] == pytest.approx((2.25, 0.25))
    assert len(path_points(records, step=0.5, straight_only=True)) == 5


def test_backward_motion_goes_the_other_way():
    records = [motion(0.0, 5.0, 5.0, heading=math.pi / 2, v=-0.5), {"t": 2.0, "kind": "end"}]
    assert path_points(records)[-1][:2] == pytest.approx((5.0, 4.0))


def test_centre_offsets_measure_the_distance_from_the_middle_of_a_passage():
    corridor = World("corridor", shapely.box(0.0, 0.0, 10.0, 2.0))
    middle = [motion(0.0, 1.0, 1.0, v=0.5), {"t": 4.0, "kind": "end"}]
    assert max(centre_offsets(corridor, middle)) == pytest.approx(0.0, abs=1e-9)
    off = [motion(0.0, 1.0, 0.6, v=0.5), {"t": 4.0, "kind": "end"}]
    assert centre_offsets(corridor, off) == pytest.approx([0.4] * len(centre_offsets(
        corridor, off)))
    # open floor (both sides beyond reach) gives no offset at all
    hall = World("hall", shapely.box(0.0, 0.0, 10.0, 10.0))
    assert centre_offsets(hall, [motion(0.0, 2.0, 5.0, v=0.5), {"t": 4.0, "kind": "end"}]) \
        == []


def test_stuck_episodes_pair_stuck_and_unstuck_records():
    records = [{"t": 0.0, "kind": "start"},
               {"t": 180.0, "kind": "stuck", "since": 60.0},
               {"t": 250.0, "kind": "unstuck", "since": 60.0},
               {"t": 500.0, "kind": "stuck", "since": 380.0},
               {"t": 600.0, "kind": "end"}]
    assert stuck_episodes(records) == [(60.0, 250.0), (380.0, 600.0)]
    assert stuck_episodes(records[:2] + records[-1:]) == [(60.0, 600.0)]
