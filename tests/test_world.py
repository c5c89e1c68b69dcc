"""Worlds: loading and validating JSON files, the shipped worlds, spatial queries."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely import Polygon

from des_robot.geometry import (
    LABMATE,
    InvalidWorld,
    Obstacle,
    World,
    footprint,
    known_worlds,
    load_world,
    random_free_poses,
    world_from_dict,
)
from des_robot.geometry.world_io import MAX_NUMBER, find_worlds

WORLDS = Path(__file__).resolve().parent.parent / "sim" / "worlds"
SQUARE = [[0, 0], [10, 0], [10, 8], [0, 8]]


def box(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def write(tmp_path, name, data):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


# --- the shipped worlds ------------------------------------------------------------------------


@pytest.fixture(scope="module", params=["lab", "hallway"])
def shipped(request):
    return load_world(request.param, WORLDS)


def test_lab_is_a_realistic_room():
    lab = load_world("lab", WORLDS)
    assert lab.bounds == (0.0, 0.0, 10.0, 8.0)
    kinds = [o.kind for o in lab.obstacles]
    assert kinds.count("table") >= 4
    assert kinds.count("chair") >= 4
    for o in lab.obstacles:
        xmin, ymin, xmax, ymax = o.polygon.bounds
        if o.kind == "table":
            assert sorted([xmax - xmin, ymax - ymin]) == pytest.approx([0.75, 1.5])
        if o.kind == "chair":
            assert (xmax - xmin, ymax - ymin) == pytest.approx((0.45, 0.45))


def test_lab_has_obstacles_between_start_and_goal():
    lab = load_world("lab", WORLDS)
    start, goal = lab.pose("start"), lab.pose("goal")
    line = shapely.LineString([(start.x, start.y), (goal.x, goal.y)])
    assert any(line.intersects(o.polygon) for o in lab.obstacles)


def test_hallway_is_a_long_narrow_corridor():
    hall = load_world("hallway", WORLDS)
    # Area / (mean width 2.4 m) gives the centre-line length, recesses aside.
    assert 20 <= hall.boundary.area / 2.4 <= 32
    assert not hall.boundary.equals(shapely.box(*hall.bounds))  # L-shaped, not a rectangle
    assert len(hall.boundary.exterior.coords) > 20  # door recesses
    assert {"bin", "cart"} <= {o.name for o in hall.obstacles}


def test_shipped_poses_are_free_for_the_robot(shipped):
    assert {"start", "goal"} <= set(shipped.poses)
    for pose in shipped.poses.values():
        assert not shipped.collides(footprint(pose))


@pytest.mark.parametrize("half_aisle", [LABMATE.radius, 0.6])
def test_shipped_worlds_connect_start_to_goal(shipped, half_aisle):
    # Eroding free space by the robot's swept radius (it can turn anywhere on the way) or by
    # half of a 1.2 m aisle must keep start and goal in one connected piece.
    eroded = shipped.free.buffer(-half_aisle)
    start, goal = shipped.pose("start"), shipped.pose("goal")
    pieces = getattr(eroded, "geoms", [eroded])
    piece = next(p for p in pieces if p.contains(shapely.Point(start.x, start.y)))
    assert piece.contains(shapely.Point(goal.x, goal.y))


def test_known_worlds_lists_the_shipped_files():
    assert {"lab", "hallway"} <= set(known_worlds(WORLDS))


# --- construction and the segment array ---------------------------------------------------------


def test_segments_cover_every_ring_and_are_read_only():
    table = Obstacle("table", shapely.box(2, 2, 3.5, 2.75), "table")
    w = World("room", shapely.box(0, 0, 6, 5), [table])
    assert w.segments.shape == (8, 4)
    assert w.segment_owner.tolist() == [-1] * 4 + [0] * 4
    rebuilt = shapely.union_all(w.segment_lines)
    assert rebuilt.equals(shapely.union_all([w.boundary.boundary, table.polygon.boundary]))
    with pytest.raises(ValueError, match="read-only"):
        w.segments[0, 0] = 1.0


def test_holes_in_the_boundary_become_segments():
    outer, hole = shapely.box(0, 0, 10, 10), shapely.box(4, 4, 6, 6)
    hall = Polygon(outer.exterior.coords, [hole.exterior.coords])
    w = World("pillar", hall)
    assert len(w.segments) == 8
    assert w.collides(shapely.box(4.5, 4.5, 5, 5))


def test_constructor_rejects_wrong_types():
    with pytest.raises(TypeError, match="boundary must be a shapely Polygon, got LineString"):
        World("w", shapely.LineString([(0, 0), (1, 1)]))
    with pytest.raises(TypeError, match="obstacles must be Obstacle objects, got tuple"):
        World("w", shapely.box(0, 0, 1, 1), [("t", shapely.box(0, 0, 1, 1))])


def test_unknown_obstacle_and_pose_names_list_the_known_ones():
    lab = load_world("lab", WORLDS)
    assert lab.obstacle("table-1").kind == "table"
    with pytest.raises(ValueError, match=r"no obstacle 'sofa'; known: \['bookshelf'"):
        lab.obstacle("sofa")
    with pytest.raises(ValueError, match=r"no pose 'home'; known: \['goal', 'start'\]"):
        lab.pose("home")


# --- spatial queries ----------------------------------------------------------------------------


def test_collides_cases():
    table = Obstacle("table", shapely.box(2, 2, 3, 3))
    w = World("room", shapely.box(0, 0, 6, 5), [table])
    assert not w.collides(shapely.box(0.5, 0.5, 1.5, 1.5))
    assert w.collides(shapely.box(1.5, 1.5, 2.5, 2.5))  # overlaps the table
    assert w.collides(shapely.box(1.0, 1.5, 2.5, 2.0))  # touches the table
    assert w.collides(shapely.box(0.0, 1.0, 1.0, 2.0))  # touches the wall
    assert w.collides(shapely.box(5.5, 1.0, 6.5, 2.0))  # leaves the boundary
    assert w.collides(shapely.box(2.2, 2.2, 2.8, 2.8))  # entirely inside the table
    assert w.collides(shapely.box(7.0, 1.0, 8.0, 2.0))  # entirely outside


def test_contains_free_is_vectorised():
    w = World("room", shapely.box(0, 0, 4, 3), [Obstacle("t", shapely.box(1, 1, 2, 2))])
    pts = shapely.points([[0.5, 0.5], [1.5, 1.5], [1.0, 1.5], [5.0, 1.0]])
    assert w.contains_free(pts).tolist() == [True, False, False, False]


def test_clearance_matches_brute_force(shipped):
    rng = np.random.default_rng(3)
    for pose in random_free_poses(shipped, 30, rng):
        fp = footprint(pose)
        expect = shapely.distance(fp, shipped.walls)
        assert shipped.clearance(fp) == pytest.approx(expect, abs=1e-12)
    inside = shapely.box(*shipped.obstacles[0].polygon.buffer(-0.05).bounds)
    assert shipped.clearance(inside) == 0.0


def test_segments_near_matches_brute_force(shipped):
    rng = np.random.default_rng(4)
    xmin, ymin, xmax, ymax = shipped.bounds
    for _ in range(40):
        x, y = rng.uniform((xmin, ymin), (xmax, ymax))
        r = rng.uniform(0.1, 3.0)
        disc = shapely.Point(x, y).buffer(r)
        expect = np.flatnonzero(shapely.intersects(shipped.segment_lines, disc))
        assert shipped.segments_near(disc).tolist() == expect.tolist()
        near = np.flatnonzero(shapely.distance(shipped.segment_lines, shapely.Point(x, y)) <= r)
        assert shipped.segments_near(shapely.Point(x, y), distance=r).tolist() == near.tolist()
        bbox = (x - r, y - r, x + r, y + r)
        found = set(shipped.segments_near(bbox).tolist())
        meets = np.flatnonzero(shapely.intersects(shipped.segment_lines, shapely.box(*bbox)))
        assert set(meets.tolist()) <= found


# --- the file format and its validation ---------------------------------------------------------


def test_units_are_converted_and_headings_read_in_degrees():
    w = world_from_dict({"name": "inch", "units": "in",
                         "boundary": [[0, 0], [100, 0], [100, 50], [0, 50]],
                         "poses": {"start": [10, 10, 90], "goal": [90, 40]}})
    assert w.bounds == pytest.approx((0, 0, 2.54, 1.27))
    start = w.pose("start")
    assert (start.x, start.y, start.heading) == pytest.approx((0.254, 0.254, math.pi / 2))
    assert w.pose("goal").heading == 0.0


def test_round_trip_through_to_dict(shipped):
    again = world_from_dict(json.loads(json.dumps(shipped.to_dict())))
    assert np.array_equal(again.segments, shipped.segments)
    assert [o.name for o in again.obstacles] == [o.name for o in shipped.obstacles]
    assert again.poses["start"].x == pytest.approx(shipped.poses["start"].x)
    assert again.poses["start"].heading == pytest.approx(shipped.poses["start"].heading)


def test_self_intersecting_obstacle_names_the_reason():
    data = {"name": "lab", "boundary": SQUARE,
            "obstacles": [{"name": "table-3", "polygon": [[2, 0.5], [3, 1.5], [3, 0.5], [2, 1.5]]}]}
    message = r"obstacle 'table-3' is invalid: Self-intersection\[2.5 1\]"
    with pytest.raises(InvalidWorld, match=message):
        world_from_dict(data)


def test_every_problem_is_collected_into_one_error():
    data = {
        "name": "bad", "units": "m", "colour": "red",
        "boundary": SQUARE,
        "obstacles": [
            {"name": "bowtie", "polygon": [[2, 0.5], [3, 1.5], [3, 0.5], [2, 1.5]]},
            {"name": "far", "polygon": box(20, 20, 21, 21)},
            {"name": "edge", "polygon": box(9.5, 1, 10.5, 2)},
            {"name": "line", "polygon": [[1, 1], [2, 2]]},
            {"name": "words", "polygon": [[1, "a"], [2, 2], [3, 1]]},
            {"name": "twin", "polygon": box(5, 5, 6, 6)},
            {"name": "twin", "polygon": box(7, 5, 8, 6), "color": "blue"},
            {"polygon": box(1, 6, 2, 7)},
        ],
        "poses": {"start": [5.5, 5.5, 0], "goal": "there"},
    }
    with pytest.raises(InvalidWorld) as info:
        world_from_dict(data)
    text = str(info.value)
    expected = [
        "unknown keys ['colour']",
        "obstacle 'bowtie' is invalid: Self-intersection[2.5 1]",
        "obstacle 'far' lies outside the boundary",
        "obstacle 'edge' extends outside the boundary",
        "obstacles[3].polygon: has 2 points; a polygon needs at least 3",
        "obstacles[4].polygon[0][1]: must be a finite number, got 'a'",
        "obstacle name 'twin' is used 2 times",
        "obstacles[6] ('twin'): unknown keys ['color']",
        "obstacles[7]: must be an object with a string 'name'",
        "poses.goal: must be [x, y] or [x, y, heading_deg] of finite numbers, got 'there'",
        "pose 'start' at (5.5, 5.5) is not in free space",
    ]
    for item in expected:
        assert item in text
    assert len(info.value.problems) == len(expected)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"boundary": [[0, 0], [1, 0]]}, "boundary: has 2 points; a polygon needs at least 3"),
        ({"boundary": "square"}, "boundary: must be a list of [x, y] points, got str"),
        ({"boundary": [[0, 0], [1, 0], [1, True]]},
         "boundary[2][1]: must be a finite number, got True"),
        ({"boundary": SQUARE, "units": "yd"},
         "units 'yd' must be one of ['cm', 'ft', 'in', 'm', 'mm']"),
        ({"boundary": SQUARE, "obstacles": {}}, "obstacles: must be a list, got dict"),
        ({"boundary": SQUARE, "poses": []}, "poses: must be an object, got list"),
        ({"boundary": [[0, 0], [2, 2], [2, 0], [0, 2]]}, "boundary is invalid: Self-intersection"),
        ({"name": 3, "boundary": SQUARE}, "name: must be a non-empty string, got 3"),
        ({"boundary": [[0, 0], [1, 0], [1, float("nan")]]},
         "boundary[2][1]: must be a finite number, nan is not finite"),
    ],
)
def test_single_problems(data, message):
    with pytest.raises(InvalidWorld, match=re.escape(message)):
        world_from_dict({"name": "w", **data} if "name" not in data else data)


def test_top_level_must_be_an_object():
    with pytest.raises(InvalidWorld, match="the top level must be a JSON object"):
        world_from_dict([1, 2, 3], name="w")


# --- finding files ------------------------------------------------------------------------------


def test_load_by_path_and_by_name(tmp_path):
    path = write(tmp_path, "room", {"boundary": SQUARE})
    assert load_world(path).name == "room"  # name defaults to the file stem
    assert load_world(str(path)).bounds == (0, 0, 10, 8)
    assert load_world("room", tmp_path).name == "room"
    assert load_world("room", [tmp_path / "nowhere", tmp_path]).name == "room"


def test_default_search_path_is_sim_worlds_under_cwd(tmp_path, monkeypatch):
    (tmp_path / "sim" / "worlds").mkdir(parents=True)
    write(tmp_path / "sim" / "worlds", "cellar", {"boundary": SQUARE})
    monkeypatch.chdir(tmp_path)
    assert load_world("cellar").name == "cellar"


def test_worlds_folder_next_to_a_scenario_is_searched(tmp_path):
    (tmp_path / "exp" / "worlds").mkdir(parents=True)
    write(tmp_path / "exp" / "worlds", "attic", {"boundary": SQUARE})
    scenario = tmp_path / "exp" / "scenario1.py"
    assert load_world("attic", tmp_path / "empty", scenario=scenario).name == "attic"


def test_unknown_name_lists_known_worlds(tmp_path):
    write(tmp_path, "alpha", {"boundary": SQUARE})
    write(tmp_path, "beta", {"boundary": SQUARE})
    # the shipped worlds are searched after the given folder, and listed too
    known = (r"unknown world 'gamma'; known worlds: "
             r"\['alpha', 'beta', 'deadlock', 'doorway', 'hallway'")
    with pytest.raises(ValueError, match=known):
        load_world("gamma", tmp_path)


def test_missing_file_and_bad_json(tmp_path):
    with pytest.raises(ValueError, match=r"world file .*nope\.json' does not exist"):
        load_world(tmp_path / "nope.json")
    bad = tmp_path / "broken.json"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(InvalidWorld, match=r"broken\.json': not valid JSON: Expecting property"):
        load_world(bad)


def test_errors_from_a_file_name_the_file(tmp_path):
    far = {"name": "x", "polygon": box(20, 20, 21, 21)}
    path = write(tmp_path, "w", {"boundary": SQUARE, "obstacles": [far]})
    message = r"invalid world in '.*w\.json': obstacle 'x' lies outside"
    with pytest.raises(InvalidWorld, match=message):
        load_world(path)


# --- what a world file may not hold: huge or non-finite numbers, deep nesting, bad bytes ------


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"boundary": [[0, 0], [1' + "0" * 400 + ', 0], [10, 8], [0, 8]]}', "has 401 digits"),
        ('{"boundary": [[0, 0], [NaN, 0], [10, 8], [0, 8]]}', "NaN is not a number"),
        ('{"boundary": [[0, 0], [Infinity, 0], [10, 8], [0, 8]]}', "Infinity is not a number"),
        ('{"boundary": [[0, 0], [1e400, 0], [10, 8], [0, 8]]}', "1e400 is too large"),
        ('{"boundary": [[0, 0], [1e7, 0], [1e7, 8], [0, 8]]}',
         r"boundary\[1\]\[0\]: must be a finite number, 10000000.0 exceeds 1e\+06"),
        ('{"boundary": ' + "[" * 50000 + "]" * 50000 + "}", "nested 50001 deep"),
    ],
)
def test_unsafe_numbers_and_nesting_are_refused(tmp_path, text, message):
    path = tmp_path / "w.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InvalidWorld, match=message) as info:
        load_world(path)
    assert str(path) in info.value.one_line()


def test_bytes_that_are_not_utf8_name_the_file(tmp_path):
    path = tmp_path / "latin.json"
    path.write_bytes(b'{"name": "caf\xe9", "boundary": [[0, 0], [1, 0], [1, 1]]}')
    with pytest.raises(InvalidWorld, match=r"latin\.json.*not UTF-8 text: byte 0xe9 at offset 13"):
        load_world(path)


def test_errors_name_the_json_path(tmp_path):
    obstacles = [{"name": f"o{i}", "polygon": box(1 + i, 1, 1.5 + i, 1.5)} for i in range(3)]
    obstacles.append({"name": "o3", "polygon": [[6, 6], [7, 6], [7, "seven"]]})
    with pytest.raises(InvalidWorld, match=r"obstacles\[3\]\.polygon\[2\]\[1\]: must be a finite"):
        world_from_dict({"boundary": SQUARE, "obstacles": obstacles})


def test_shipped_worlds_load_by_name_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert {"lab", "hallway", "doorway"} <= set(known_worlds())
    assert load_world("lab").name == "lab"
    found = {name: origin for name, _, origin in find_worlds()}
    assert found["lab"] == "package"


def test_search_order_scenario_then_cwd_then_package(tmp_path, monkeypatch):
    (tmp_path / "exp").mkdir()
    (tmp_path / "here").mkdir()
    write(tmp_path / "exp", "lab", {"boundary": box(0, 0, 3, 3)})
    write(tmp_path / "here", "lab", {"boundary": box(0, 0, 4, 4)})
    monkeypatch.chdir(tmp_path / "here")
    assert load_world("lab", scenario=tmp_path / "exp" / "s.py").bounds == (0, 0, 3, 3)
    assert load_world("lab").bounds == (0, 0, 4, 4)
    (tmp_path / "here" / "lab.json").unlink()
    assert load_world("lab").bounds == (0.0, 0.0, 10.0, 8.0)  # the shipped lab


def test_schema_matches_the_loader_and_the_shipped_worlds():
    from des_robot.geometry.world_io import _OBSTACLE_KEYS, _TOP_KEYS, UNITS, schema

    s = schema()
    assert set(s["properties"]) == _TOP_KEYS
    assert set(s["properties"]["obstacles"]["items"]["properties"]) == _OBSTACLE_KEYS
    assert set(s["properties"]["units"]["enum"]) == set(UNITS)
    assert s["$defs"]["number"]["maximum"] == MAX_NUMBER
    for path in WORLDS.glob("*.json"):  # every shipped world uses only what the schema names
        data = json.loads(path.read_text(encoding="utf-8"))
        assert set(data) <= set(s["properties"])
        for ob in data.get("obstacles", []):
            assert set(ob) <= set(s["properties"]["obstacles"]["items"]["properties"])
