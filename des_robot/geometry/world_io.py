"""Reading worlds from JSON files: the file format, validation of every entry, the search path.

A world file is JSON::

    {
      "name": "lab",
      "units": "m",
      "boundary": [[0, 0], [10, 0], [10, 8], [0, 8]],
      "obstacles": [
        {"name": "table-1", "kind": "table", "polygon": [[1, 1], [2.5, 1], [2.5, 1.75], [1, 1.75]]}
      ],
      "poses": {"start": [1.0, 4.0, 0.0], "goal": [9.0, 4.0]}
    }

An optional ``movers`` list declares moving obstacles (:mod:`des_robot.geometry.movers`)::

      "movers": [
        {"name": "cart", "kind": "cart", "box": [0.8, 0.5],
         "path": [[1, 7], [6, 7], [6, 2]], "speed": [0.4, 0.3],
         "start": 5.0, "stop": 60.0, "loop": false, "on_contact": "stop"}
      ]

Its outline is exactly one of ``polygon`` (convex, around the mover's reference point, which
it must contain), ``circle`` (a radius: a 16-sided regular polygon) or ``box`` (``[length,
width]`` centred on the point); ``path`` gives the point's waypoints (at least two);
``speed`` is one speed (units per second) for every leg or a list of one per leg (with
``loop``, one more for the leg back to the first waypoint); ``start`` (s, default 0) is
when it leaves its first waypoint, ``stop`` (s, optional) when it stops for good;
``on_contact`` is ``"stop"`` (default) or ``"continue"``.

``boundary`` is the polygon inside which the robot must stay (the outer walls); ``obstacles`` are
named polygons (``kind`` is an optional free label such as ``"table"``); ``poses`` are optional
named poses ``[x, y]`` or ``[x, y, heading_deg]`` (heading in degrees, 0 = +x, counter-clockwise;
a missing heading is 0). ``units`` (optional, default ``"m"``) is one of ``"m"``, ``"cm"``,
``"mm"``, ``"in"``, ``"ft"``; lengths are converted to metres on loading. ``name`` defaults to the
file's stem, and an optional ``"description"`` string is allowed. Unknown keys are errors (they
are usually typos). Every problem in a file is collected into one
:class:`~des_robot.errors.InvalidWorld` (a ``ValueError``) naming the JSON path of each
offending value, e.g. ``obstacles[3].polygon[2]: must be an [x, y] pair of numbers``, or the
item, e.g. ``obstacle 'table-3' is invalid: Self-intersection[2.5 1]``. Numbers must be
finite and at most :data:`MAX_NUMBER` in size, the document at most :data:`MAX_DEPTH` deep,
and the file UTF-8. The format's JSON Schema is ``world.schema.json`` in this folder
(:func:`schema`), described in ``docs/worlds.md``.

A bare name is looked up as ``NAME.json``, first in the scenario's folder and its
``worlds/``, then in the current folder (and its ``worlds/`` and ``sim/worlds/``), then among
the worlds shipped with the package (:func:`shipped_worlds`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from importlib.resources import files
from pathlib import Path
from typing import Any

from shapely import Polygon

from des_robot.core.loader import regular_file
from des_robot.core.robot import Body
from des_robot.errors import DeclarationError, one_of
from des_robot.geometry.kinematics import Pose
from des_robot.geometry.movers import CONTACT_RULES, Mover
from des_robot.geometry.world import InvalidWorld, Obstacle, World, _check_geometry

__all__ = [
    "MAX_DEPTH",
    "MAX_NUMBER",
    "UNITS",
    "find_worlds",
    "known_worlds",
    "load_world",
    "schema",
    "shipped_worlds",
    "world_dirs",
    "world_from_dict",
]

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}
"""Length units a world file may use, with their size in metres."""

MAX_NUMBER = 1e6
"""The largest coordinate a world file may give, in its own units (a million)."""

MAX_DEPTH = 32
"""The deepest nesting of arrays and objects a world file may have (it needs four)."""

_TOP_KEYS = {"name", "units", "boundary", "obstacles", "poses", "description", "movers"}
_OBSTACLE_KEYS = {"name", "kind", "polygon"}
_MOVER_KEYS = {"name", "kind", "polygon", "circle", "box", "path", "speed", "start", "stop",
               "loop", "on_contact"}
_SHAPES = ("polygon", "circle", "box")


def _number(value: Any) -> bool:
    return (isinstance(value, int | float) and not isinstance(value, bool)
            and math.isfinite(value) and abs(value) <= MAX_NUMBER)


def _what_number(value: Any) -> str:
    """Why a value is not a usable number (for messages)."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        if isinstance(value, float) and not math.isfinite(value):
            return f"{value!r} is not finite"
        return f"{_short(value)} exceeds {MAX_NUMBER:g} in size"
    return f"got {_short(value)}"


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _points(value: Any, what: str, scale: float, problems: list[str]) -> list[tuple[float, float]]:
    if not isinstance(value, list):
        problems.append(f"{what}: must be a list of [x, y] points, got {type(value).__name__}")
        return []
    bad = False
    for i, p in enumerate(value):
        if not (isinstance(p, list) and len(p) == 2):
            problems.append(f"{what}[{i}]: must be an [x, y] pair of numbers, got {_short(p)}")
            bad = True
            continue
        for j, v in enumerate(p):
            if not _number(v):
                problems.append(f"{what}[{i}][{j}]: must be a finite number, "
                                f"{_what_number(v)}")
                bad = True
    if bad:
        return []
    pts = [(p[0] * scale, p[1] * scale) for p in value]
    if len(pts) > 1 and pts[0] == pts[-1]:
        pts.pop()
    if len(pts) < 3:
        problems.append(f"{what}: has {len(pts)} points; a polygon needs at least 3")
        return []
    return pts


def world_from_dict(data: Any, *, name: str | None = None, source: str = "") -> World:
    """Build a :class:`World` from the JSON structure described in the module docstring.

    Parameters
    ----------
    data : dict
        The decoded JSON document.
    name : str, optional
        Name to use when ``data`` has no ``"name"``.
    source : str, optional
        Where the data came from (a path), used as the subject of error messages.

    Returns
    -------
    World

    Raises
    ------
    InvalidWorld
        Listing every problem found, each with its JSON path.

    Examples
    --------
    >>> w = world_from_dict({"name": "box", "units": "cm",
    ...                      "boundary": [[0, 0], [400, 0], [400, 300], [0, 300]]})
    >>> w.bounds
    (0.0, 0.0, 4.0, 3.0)
    >>> world_from_dict({"name": "bad", "boundary": [[0, 0], [1, 1]]})
    Traceback (most recent call last):
    ...
    des_robot.errors.InvalidWorld: invalid world in 'bad': boundary: has 2 points; \
a polygon needs at least 3
    """
    if not isinstance(data, dict):
        raise InvalidWorld(["the top level must be a JSON object"], subject=source or name or "")
    problems: list[str] = []
    wname = data.get("name", name)
    if not isinstance(wname, str) or not wname:
        problems.append(f"name: must be a non-empty string, got {_short(wname)}")
        wname = name or "?"
    subject = source or wname
    if extra := sorted(set(data) - _TOP_KEYS):
        problems.append(f"unknown keys {extra}; allowed: {sorted(_TOP_KEYS)}")
    if "description" in data and not isinstance(data["description"], str):
        problems.append("description: must be a string")
    units = data.get("units", "m")
    if not isinstance(units, str) or units not in UNITS:
        problems.append(one_of("units", units, sorted(UNITS)))
        units = "m"
    scale = UNITS[units]
    boundary = _points(data.get("boundary"), "boundary", scale, problems)
    obstacles = _parse_obstacles(data.get("obstacles", []), scale, problems)
    poses = _parse_poses(data.get("poses", {}), scale, problems)
    movers = _parse_movers(data.get("movers", []), scale, problems)
    if boundary:
        problems += _check_geometry(Polygon(boundary), obstacles, poses, movers)
    if problems:
        raise InvalidWorld(problems, subject=subject)
    return World(wname, Polygon(boundary), obstacles, poses, movers)


def _parse_obstacles(value: Any, scale: float, problems: list[str]) -> list[Obstacle]:
    if not isinstance(value, list):
        problems.append(f"obstacles: must be a list, got {type(value).__name__}")
        return []
    result = []
    for i, item in enumerate(value):
        where = f"obstacles[{i}]"
        if not isinstance(item, dict) or not isinstance(item.get("name"), str):
            problems.append(f"{where}: must be an object with a string 'name'")
            continue
        if extra := sorted(set(item) - _OBSTACLE_KEYS):
            problems.append(f"{where} ({item['name']!r}): unknown keys {extra}; allowed: "
                            f"{sorted(_OBSTACLE_KEYS)}")
        kind = item.get("kind", "")
        if not isinstance(kind, str):
            problems.append(f"{where}.kind: must be a string, got {_short(kind)}")
            kind = ""
        pts = _points(item.get("polygon"), f"{where}.polygon", scale, problems)
        if pts:
            result.append(Obstacle(item["name"], Polygon(pts), kind))
    return result


def _parse_movers(value: Any, scale: float, problems: list[str]) -> list[Mover]:
    if not isinstance(value, list):
        problems.append(f"movers: must be a list, got {type(value).__name__}")
        return []
    result = []
    for i, item in enumerate(value):
        where = f"movers[{i}]"
        if not isinstance(item, dict) or not isinstance(item.get("name"), str):
            problems.append(f"{where}: must be an object with a string 'name'")
            continue
        before = len(problems)
        name = item["name"]
        where = f"{where} ({name!r})"
        if extra := sorted(set(item) - _MOVER_KEYS):
            problems.append(f"{where}: unknown keys {extra}; allowed: {sorted(_MOVER_KEYS)}")
        kind = item.get("kind", "")
        if not isinstance(kind, str):
            problems.append(f"{where}.kind: must be a string, got {_short(kind)}")
        body = _mover_body(item, where, scale, problems)
        path = _waypoints(item.get("path"), f"{where}.path", scale, problems)
        speeds = _speeds(item.get("speed"), f"{where}.speed", scale,
                         len(path) - 1 + (1 if item.get("loop") is True else 0), problems)
        start = item.get("start", 0.0)
        if not _number(start) or start < 0:
            problems.append(f"{where}.start: must be a number of seconds >= 0, "
                            f"got {_short(start)}")
        stop = item.get("stop")
        if stop is not None and not _number(stop):
            problems.append(f"{where}.stop: must be a number of seconds, got {_short(stop)}")
        loop = item.get("loop", False)
        if not isinstance(loop, bool):
            problems.append(f"{where}.loop: must be true or false, got {_short(loop)}")
        rule = item.get("on_contact", "stop")
        if rule not in CONTACT_RULES:
            problems.append(one_of(f"{where}.on_contact", rule, list(CONTACT_RULES)))
        if len(problems) > before or body is None:
            continue
        try:
            result.append(Mover(name, body, tuple(path), tuple(speeds), start=float(start),
                                stop=None if stop is None else float(stop), loop=loop,
                                on_contact=rule, kind=kind))
        except InvalidWorld as exc:
            problems += [f"movers[{i}]: {p}" for p in exc.problems]
    return result


def _mover_body(item: dict[str, Any], where: str, scale: float,
                problems: list[str]) -> Body | None:
    """The mover's outline from exactly one of ``polygon``, ``circle`` and ``box``."""
    given = [k for k in _SHAPES if k in item]
    if len(given) != 1:
        problems.append(f"{where}: give exactly one outline of {list(_SHAPES)}, got "
                        f"{given or 'none'}")
        return None
    shape, value = given[0], item[given[0]]
    try:
        if shape == "circle":
            if not _number(value) or value <= 0:
                problems.append(f"{where}.circle: must be a radius > 0, got {_short(value)}")
                return None
            return Body.regular(value * scale, 16)
        if shape == "box":
            if not (isinstance(value, list) and len(value) == 2
                    and all(_number(v) and v > 0 for v in value)):
                problems.append(f"{where}.box: must be [length, width] > 0, "
                                f"got {_short(value)}")
                return None
            return Body.rectangle(value[0] * scale, value[1] * scale)
        pts = _points(value, f"{where}.polygon", scale, problems)
        return Body(tuple(pts)) if pts else None
    except DeclarationError as exc:
        problems += [f"{where}.{shape}: {p}" for p in exc.problems]
        return None


def _waypoints(value: Any, what: str, scale: float,
               problems: list[str]) -> list[tuple[float, float]]:
    if not isinstance(value, list) or len(value) < 2:
        problems.append(f"{what}: must be a list of at least 2 [x, y] waypoints, "
                        f"got {_short(value)}")
        return []
    pts = []
    for i, p in enumerate(value):
        if isinstance(p, list) and len(p) == 2 and all(map(_number, p)):
            pts.append((p[0] * scale, p[1] * scale))
        else:
            problems.append(f"{what}[{i}]: must be an [x, y] pair of finite numbers, "
                            f"got {_short(p)}")
    return pts if len(pts) == len(value) else []


def _speeds(value: Any, what: str, scale: float, legs: int,
            problems: list[str]) -> list[float]:
    values = value if isinstance(value, list) else [value] * max(legs, 1)
    if isinstance(value, list) and legs > 0 and len(value) != legs:
        problems.append(f"{what}: {len(value)} speeds for {legs} legs (one per leg, or one "
                        f"number for all)")
        return []
    bad = [v for v in values if not (_number(v) and v > 0)]
    if bad:
        problems.append(f"{what}: must be > 0 (units per second), got {_short(bad[0])}")
        return []
    return [v * scale for v in values]


def _parse_poses(value: Any, scale: float, problems: list[str]) -> dict[str, Pose]:
    if not isinstance(value, dict):
        problems.append(f"poses: must be an object, got {type(value).__name__}")
        return {}
    result = {}
    for key, p in value.items():
        if isinstance(p, list) and len(p) in (2, 3) and all(map(_number, p)):
            heading = math.radians(p[2]) if len(p) == 3 else 0.0
            result[key] = Pose(p[0] * scale, p[1] * scale, heading)
        else:
            problems.append(f"poses.{key}: must be [x, y] or [x, y, heading_deg] of finite "
                            f"numbers, got {_short(p)}")
    return result


def schema() -> dict[str, Any]:
    """The JSON Schema of the world format (``world.schema.json`` beside this module)."""
    text = (Path(__file__).parent / "world.schema.json").read_text(encoding="utf-8")
    result: dict[str, Any] = json.loads(text)
    return result


def shipped_worlds() -> Path:
    """The folder of the worlds shipped with des-robot.

    An installed package carries them as package data (``des_robot/geometry/worlds/``, put
    there by the wheel build from the repository's ``sim/worlds``); a checkout or an
    editable install reads ``sim/worlds`` itself.
    """
    packaged = Path(str(files("des_robot.geometry"))) / "worlds"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[2] / "sim" / "worlds"


def world_dirs(search_path: str | Path | Sequence[str | Path] | None = None, *,
               scenario: str | Path | None = None) -> list[tuple[Path, str]]:
    """The folders searched for a bare world name, in order, each with where it comes from.

    The scenario's folder and its ``worlds/`` (with ``scenario``); then ``search_path``, or
    by default the current folder, its ``worlds/`` and its ``sim/worlds/``; then the
    package's :func:`shipped_worlds`. A folder appears once, at its first place.
    """
    dirs: list[tuple[Path, str]] = []
    if scenario is not None:
        base = Path(scenario).resolve().parent
        dirs += [(base, "scenario folder"), (base / "worlds", "scenario folder")]
    if search_path is None:
        cwd = Path.cwd()
        dirs += [(cwd, "current folder"), (cwd / "worlds", "current folder"),
                 (cwd / "sim" / "worlds", "current folder")]
    elif isinstance(search_path, str | Path):
        dirs.append((Path(search_path), "search path"))
    else:
        dirs += [(Path(p), "search path") for p in search_path]
    dirs.append((shipped_worlds(), "package"))
    seen: set[Path] = set()
    out = []
    for d, origin in dirs:
        key = d.resolve()
        if key not in seen:
            seen.add(key)
            out.append((d, origin))
    return out


def find_worlds(search_path: str | Path | Sequence[str | Path] | None = None, *,
                scenario: str | Path | None = None) -> list[tuple[str, Path, str]]:
    """Every world name found, with the file a bare name loads and where it comes from.

    A name found in two folders loads from the first (see :func:`world_dirs`); the later
    ones are not listed. Sorted by name.
    """
    found: dict[str, tuple[Path, str]] = {}
    for d, origin in world_dirs(search_path, scenario=scenario):
        if d.is_dir():
            for p in sorted(d.glob("*.json")):
                if p.stem not in found and not p.name.endswith(".schema.json"):
                    found[p.stem] = (p, origin)
    return [(name, path, origin) for name, (path, origin) in sorted(found.items())]


def known_worlds(
    search_path: str | Path | Sequence[str | Path] | None = None,
    *,
    scenario: str | Path | None = None,
) -> list[str]:
    """Return the sorted names of the worlds (``NAME.json`` files) found in the search path."""
    return [name for name, _, _ in find_worlds(search_path, scenario=scenario)]


def load_world(
    name_or_path: str | Path,
    search_path: str | Path | Sequence[str | Path] | None = None,
    *,
    scenario: str | Path | None = None,
) -> World:
    """Load a world from a ``.json`` path or by bare name (see :func:`world_dirs`).

    Parameters
    ----------
    name_or_path : str or Path
        A path to a ``.json`` file, or a bare name looked up as ``NAME.json``.
    search_path : path or sequence of paths, optional
        Folders to search for a bare name instead of the current folder's; the shipped
        worlds are searched after them.
    scenario : path, optional
        A scenario file; its folder and the ``worlds/`` folder next to it come first.

    Returns
    -------
    World

    Raises
    ------
    ValueError
        If the file does not exist or the name is unknown (listing the known names).
    InvalidWorld
        If the file is not UTF-8, not valid JSON, too deep, or not a valid world, listing
        every problem.

    Examples
    --------
    >>> load_world("lab").name
    'lab'
    """
    text = str(name_or_path)
    if text.endswith(".json") or "/" in text or "\\" in text:
        path = Path(name_or_path)
        if not path.exists():
            raise ValueError(f"world file {text!r} does not exist")
        regular_file(path, "world file", error=ValueError)  # a FIFO would block the read
    else:
        dirs = world_dirs(search_path, scenario=scenario)
        found = [d / f"{text}.json" for d, _ in dirs if (d / f"{text}.json").is_file()]
        if not found:
            raise ValueError(f"unknown world {text!r}; known worlds: "
                             f"{known_worlds(search_path, scenario=scenario)} "
                             f"(searched {[str(d) for d, _ in dirs]})")
        path = found[0]
    return world_from_dict(_read_json(path), name=path.stem, source=str(path))


def _read_json(path: Path) -> Any:
    """The decoded document of a world file, refusing what the loader cannot take safely."""
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InvalidWorld([f"not UTF-8 text: byte 0x{raw[exc.start]:02x} at offset "
                            f"{exc.start}"], subject=str(path)) from None
    depth = _depth(text)
    if depth > MAX_DEPTH:
        raise InvalidWorld([f"nested {depth} deep; a world file may nest at most "
                            f"{MAX_DEPTH} deep"], subject=str(path))

    def constant(name: str) -> float:
        raise ValueError(f"{name} is not a number a world may hold (finite numbers only)")

    def integer(digits: str) -> int:
        if len(digits.lstrip("-")) > 15:
            raise ValueError(f"the integer {digits[:20]}... has {len(digits.lstrip('-'))} "
                             f"digits; coordinates are at most {MAX_NUMBER:g}")
        return int(digits)

    def real(digits: str) -> float:
        value = float(digits)
        if not math.isfinite(value):
            raise ValueError(f"{digits[:20]} is too large to be a finite number")
        return value

    try:
        return json.loads(text, parse_constant=constant, parse_int=integer, parse_float=real)
    except json.JSONDecodeError as exc:
        raise InvalidWorld([f"not valid JSON: {exc}"], subject=str(path)) from None
    except ValueError as exc:
        raise InvalidWorld([f"not valid: {exc}"], subject=str(path)) from None


def _depth(text: str) -> int:
    """The deepest nesting of ``[`` and ``{`` in a JSON text (outside strings)."""
    depth = deepest = 0
    in_string = escaped = False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth -= 1
    return deepest
