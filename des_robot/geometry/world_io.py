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

``boundary`` is the polygon inside which the robot must stay (the outer walls); ``obstacles`` are
named polygons (``kind`` is an optional free label such as ``"table"``); ``poses`` are optional
named poses ``[x, y]`` or ``[x, y, heading_deg]`` (heading in degrees, 0 = +x, counter-clockwise;
a missing heading is 0). ``units`` (optional, default ``"m"``) is one of ``"m"``, ``"cm"``,
``"mm"``, ``"in"``, ``"ft"``; lengths are converted to metres on loading. ``name`` defaults to the
file's stem, and an optional ``"description"`` string is allowed. Unknown keys are errors (they
are usually typos). Every problem in a file is collected into one
:class:`~des_robot.errors.InvalidWorld` (a ``ValueError``) naming each offending item,
e.g. ``obstacle 'table-3' is invalid: Self-intersection[2.5 1]``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from shapely import Polygon

from des_robot.geometry.kinematics import Pose
from des_robot.geometry.world import InvalidWorld, Obstacle, World, _check_geometry

__all__ = ["UNITS", "known_worlds", "load_world", "world_from_dict"]

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}
"""Length units a world file may use, with their size in metres."""

_TOP_KEYS = {"name", "units", "boundary", "obstacles", "poses", "description"}
_OBSTACLE_KEYS = {"name", "kind", "polygon"}


def _number(value: Any) -> bool:
    return (isinstance(value, int | float) and not isinstance(value, bool)
            and math.isfinite(value))


def _points(value: Any, what: str, scale: float, problems: list[str]) -> list[tuple[float, float]]:
    if not isinstance(value, list):
        problems.append(f"{what} must be a list of [x, y] points, got {type(value).__name__}")
        return []
    bad = [i for i, p in enumerate(value)
           if not (isinstance(p, list) and len(p) == 2 and all(map(_number, p)))]
    if bad:
        problems.append(f"{what} has points that are not [x, y] number pairs: "
                        f"{[value[i] for i in bad[:3]]} (at index {bad[:3]})")
        return []
    pts = [(p[0] * scale, p[1] * scale) for p in value]
    if len(pts) > 1 and pts[0] == pts[-1]:
        pts.pop()
    if len(pts) < 3:
        problems.append(f"{what} has {len(pts)} points; a polygon needs at least 3")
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
        Listing every problem found.

    Examples
    --------
    >>> w = world_from_dict({"name": "box", "units": "cm",
    ...                      "boundary": [[0, 0], [400, 0], [400, 300], [0, 300]]})
    >>> w.bounds
    (0.0, 0.0, 4.0, 3.0)
    >>> world_from_dict({"name": "bad", "boundary": [[0, 0], [1, 1]]})
    Traceback (most recent call last):
    ...
    des_robot.errors.InvalidWorld: invalid world in 'bad': boundary has 2 points; \
a polygon needs at least 3
    """
    if not isinstance(data, dict):
        raise InvalidWorld(["the top level must be a JSON object"], subject=source or name or "")
    problems: list[str] = []
    wname = data.get("name", name)
    if not isinstance(wname, str) or not wname:
        problems.append(f"name must be a non-empty string, got {wname!r}")
        wname = name or "?"
    subject = source or wname
    if extra := sorted(set(data) - _TOP_KEYS):
        problems.append(f"unknown keys {extra}; allowed: {sorted(_TOP_KEYS)}")
    units = data.get("units", "m")
    if units not in UNITS:
        problems.append(f"units must be one of {sorted(UNITS)}, got {units!r}")
        units = "m"
    scale = UNITS[units]
    boundary = _points(data.get("boundary"), "boundary", scale, problems)
    obstacles = _parse_obstacles(data.get("obstacles", []), scale, problems)
    poses = _parse_poses(data.get("poses", {}), scale, problems)
    if boundary:
        problems += _check_geometry(Polygon(boundary), obstacles, poses)
    if problems:
        raise InvalidWorld(problems, subject=subject)
    return World(wname, Polygon(boundary), obstacles, poses)


def _parse_obstacles(value: Any, scale: float, problems: list[str]) -> list[Obstacle]:
    if not isinstance(value, list):
        problems.append(f"obstacles must be a list, got {type(value).__name__}")
        return []
    result = []
    for i, item in enumerate(value):
        if not isinstance(item, dict) or not isinstance(item.get("name"), str):
            problems.append(f"obstacle {i} must be an object with a string 'name'")
            continue
        label = f"obstacle {item['name']!r}"
        if extra := sorted(set(item) - _OBSTACLE_KEYS):
            problems.append(f"{label} has unknown keys {extra}; allowed: {sorted(_OBSTACLE_KEYS)}")
        kind = item.get("kind", "")
        if not isinstance(kind, str):
            problems.append(f"{label}: kind must be a string, got {kind!r}")
            kind = ""
        pts = _points(item.get("polygon"), label, scale, problems)
        if pts:
            result.append(Obstacle(item["name"], Polygon(pts), kind))
    return result


def _parse_poses(value: Any, scale: float, problems: list[str]) -> dict[str, Pose]:
    if not isinstance(value, dict):
        problems.append(f"poses must be an object, got {type(value).__name__}")
        return {}
    result = {}
    for key, p in value.items():
        if isinstance(p, list) and len(p) in (2, 3) and all(map(_number, p)):
            heading = math.radians(p[2]) if len(p) == 3 else 0.0
            result[key] = Pose(p[0] * scale, p[1] * scale, heading)
        else:
            problems.append(f"pose {key!r} must be [x, y] or [x, y, heading_deg], got {p!r}")
    return result


def _search_dirs(search_path: Any, scenario: str | Path | None) -> list[Path]:
    if search_path is None:
        dirs = [Path.cwd() / "sim" / "worlds"]
    elif isinstance(search_path, str | Path):
        dirs = [Path(search_path)]
    else:
        dirs = [Path(p) for p in search_path]
    if scenario is not None:
        dirs.append(Path(scenario).parent / "worlds")
    return dirs


def known_worlds(
    search_path: str | Path | Sequence[str | Path] | None = None,
    *,
    scenario: str | Path | None = None,
) -> list[str]:
    """Return the sorted names of the worlds (``NAME.json`` files) found in the search path."""
    return sorted({p.stem for d in _search_dirs(search_path, scenario) if d.is_dir()
                   for p in d.glob("*.json")})


def load_world(
    name_or_path: str | Path,
    search_path: str | Path | Sequence[str | Path] | None = None,
    *,
    scenario: str | Path | None = None,
) -> World:
    """Load a world from a ``.json`` path or by bare name from the search path.

    Parameters
    ----------
    name_or_path : str or Path
        A path to a ``.json`` file, or a bare name looked up as ``NAME.json``.
    search_path : path or sequence of paths, optional
        Folders to search for a bare name (default: ``sim/worlds`` under the current directory).
    scenario : path, optional
        A scenario file; the ``worlds/`` folder next to it is searched after ``search_path``.

    Returns
    -------
    World

    Raises
    ------
    ValueError
        If the file does not exist or the name is unknown (listing the known names).
    InvalidWorld
        If the file is not valid JSON or not a valid world, listing every problem.

    Examples
    --------
    >>> load_world("lab", "sim/worlds").name
    'lab'
    """
    text = str(name_or_path)
    if text.endswith(".json") or "/" in text or "\\" in text:
        path = Path(name_or_path)
        if not path.is_file():
            raise ValueError(f"world file {text!r} does not exist")
    else:
        dirs = _search_dirs(search_path, scenario)
        found = [d / f"{text}.json" for d in dirs if (d / f"{text}.json").is_file()]
        if not found:
            raise ValueError(f"unknown world {text!r}; known worlds: "
                             f"{known_worlds(search_path, scenario=scenario)} "
                             f"(searched {[str(d) for d in dirs]})")
        path = found[0]
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InvalidWorld([f"not valid JSON: {exc}"], subject=str(path)) from None
    return world_from_dict(data, name=path.stem, source=str(path))
