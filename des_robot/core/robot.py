"""The robot itself, declared in the model file: body, drive, sonar ring, bumpers, bindings.

Every figure is SI (metres, seconds, radians). Each declaration checks itself where it is
written and raises one :class:`~des_robot.errors.DeclarationError` that names every bad field;
a field that is not one of the declaration's own (a misspelling, usually) is an error too.
The core is pure Python: the body is a plain tuple of ``(x, y)`` points, and the geometry and
runtime layers turn these declarations into their own objects.

Examples
--------
>>> robot = Robot(
...     "cube",
...     body=Body.rectangle(0.4, 0.3),
...     drive=Drive("differential", speed=0.2, turn_rate=1.0, stop_time=0.1, track=0.25),
...     sonar=SonarRing(n=8, mount_radius=0.2),
...     bindings={"GO": "forward", "HALT": "stop"},
... )
>>> robot.sonar.axes[2]
1.5707963267948966
>>> SonarRing(n=8, mount_radus=0.2)
Traceback (most recent call last):
...
des_robot.errors.DeclarationError: invalid declaration in 'SonarRing': unknown field \
'mount_radus' (did you mean 'mount_radius'?)
>>> SonarRing(count=8)
Traceback (most recent call last):
...
des_robot.errors.DeclarationError: invalid declaration in 'SonarRing': unknown field \
'count' (did you mean 'n'?)
"""

from __future__ import annotations

import difflib
import functools
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, TypeVar

from des_robot.errors import DeclarationError, one_of

__all__ = [
    "ACTIONS",
    "BUMPER_SIDES",
    "DRIVE_KINDS",
    "Body",
    "Bumpers",
    "Drive",
    "Feed",
    "Robot",
    "SonarRing",
]

ACTIONS: dict[str, tuple[str, int]] = {
    "forward": ("go", +1),
    "backward": ("go", -1),
    "turn-left": ("turn", +1),
    "turn-right": ("turn", -1),
    "stop": ("stop", 0),
    "reset": ("reset", 0),
    "read-sonar": ("sonar", 0),
    "get-position": ("position", 0),
}
"""The drive actions a command can be bound to, with the low-level (action, direction)."""

DRIVE_KINDS = ("synchro", "differential")
"""Drives the simulator knows: both translate along the heading or turn in place."""

_T = TypeVar("_T")

BUMPER_SIDES = ("front", "back", "left", "right")
"""The sides of a body (:meth:`Body.side_of`), each of which may carry a bumper."""

_CORNER = 1e-6
"""A point this close (as a share of the half extents) to the corners' diagonal is a corner,
which counts as front or back."""


def _crossing(fa: float, fb: float) -> float | None:
    """Where on ``[0, 1]`` a linear function from ``fa`` to ``fb`` is zero, strictly inside."""
    if (fa > 0) == (fb > 0) or fa == fb:
        return None
    t = fa / (fa - fb)
    return t if 0.0 < t < 1.0 else None


def _lerp(a: tuple[float, float], b: tuple[float, float], t: float) -> tuple[float, float]:
    return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)


_RENAMED: dict[str, dict[str, str]] = {
    "SonarRing": {"count": "n", "cone_half_angle": "theta", "range_min": "y_min",
                  "range_max": "y_max"},
}
"""Former field names of a declaration -> today's, suggested when a model uses the old one."""


def _declaration(cls: type[_T]) -> type[_T]:
    """Make unknown keyword fields a :class:`DeclarationError` that suggests the right name."""
    init = cls.__init__
    names = [f.name for f in fields(cls) if f.init]  # type: ignore[arg-type]
    renamed = _RENAMED.get(cls.__name__, {})

    @functools.wraps(init)
    def checked(self: Any, *args: Any, **kwargs: Any) -> None:
        unknown = [k for k in kwargs if k not in names]
        if unknown:
            problems = []
            for k in unknown:
                near = [renamed[k]] if k in renamed else difflib.get_close_matches(k, names, n=1)
                hint = f" (did you mean {near[0]!r}?)" if near else f"; fields: {names!r}"
                problems.append(f"unknown field {k!r}{hint}")
            raise DeclarationError(problems, subject=cls.__name__)
        init(self, *args, **kwargs)

    cls.__init__ = checked  # type: ignore[method-assign]
    return cls


_ON_BODY = 1e-3
"""How far (m) a declared transducer pose may stand outside the body (rounding of a face)."""


def _outside(polygon: Sequence[tuple[float, float]], x: float, y: float) -> float:
    """How far ``(x, y)`` is outside the convex counter-clockwise ``polygon`` (0 if inside).

    The largest signed distance to an edge's line: 0 on or inside, and a lower bound of the
    distance to the polygon outside it.
    """
    worst = 0.0
    n = len(polygon)
    for i in range(n):
        (ax, ay), (bx, by) = polygon[i], polygon[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        worst = max(worst, ((x - ax) * ey - (y - ay) * ex) / math.hypot(ex, ey))
    return worst


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and \
        math.isfinite(value)


def _need(problems: list[str], owner: str, name: str, value: Any,
          test: Callable[[float], bool], rule: str) -> None:
    """Append a problem unless ``value`` is a finite number passing ``test``."""
    if not _number(value):
        problems.append(f"{owner}.{name} must be a finite number, got {value!r}")
    elif not test(value):
        problems.append(f"{owner}.{name} must be {rule}, got {value!r}")


@_declaration
@dataclass(frozen=True)
class Body:
    """The robot's outline in its own frame: x forward, y to the left, metres.

    A convex polygon, counter-clockwise, with the robot's centre (the point it turns about)
    strictly inside. The simulator sweeps it for contact and the plots draw it.

    Parameters
    ----------
    polygon : sequence of (x, y)
        At least three points.

    Examples
    --------
    >>> Body.rectangle(0.762, 0.762).polygon[0]
    (0.381, -0.381)
    >>> round(Body.regular(0.2, 8).radius, 6)
    0.2
    """

    polygon: tuple[tuple[float, float], ...]
    """The corners, counter-clockwise (m)."""

    def __post_init__(self) -> None:
        pts = self.polygon
        problems: list[str] = []
        if isinstance(pts, str | bytes) or not isinstance(pts, Sequence) or len(pts) < 3:
            raise DeclarationError([f"Body.polygon must be a sequence of at least 3 (x, y) "
                                    f"points, got {pts!r}"], subject="Body")
        bad = [i for i, p in enumerate(pts) if not (isinstance(p, Sequence) and len(p) == 2
                                                   and all(map(_number, p)))]
        if bad:
            raise DeclarationError([f"Body.polygon[{i}] must be an (x, y) pair of finite "
                                    f"numbers, got {pts[i]!r}" for i in bad], subject="Body")
        clean = tuple((float(x), float(y)) for x, y in pts)
        object.__setattr__(self, "polygon", clean)
        n = len(clean)
        turns = []
        for i in range(n):
            (ax, ay), (bx, by), (cx, cy) = clean[i], clean[(i + 1) % n], clean[(i + 2) % n]
            turns.append((bx - ax) * (cy - by) - (by - ay) * (cx - bx))
        if any(t <= 0 for t in turns):
            problems.append("Body.polygon must be convex and counter-clockwise (no three "
                            "points in a line)")
        else:
            for i in range(n):
                (ax, ay), (bx, by) = clean[i], clean[(i + 1) % n]
                if (bx - ax) * (0 - ay) - (by - ay) * (0 - ax) <= 0:
                    problems.append("Body.polygon must contain the robot's centre (0, 0) "
                                    "strictly inside")
                    break
        if problems:
            raise DeclarationError(problems, subject="Body")

    @classmethod
    def rectangle(cls, length: float, width: float) -> Body:
        """A ``length`` (along the heading) by ``width`` rectangle centred on the robot.

        Parameters
        ----------
        length : float
            Extent along the heading (m), > 0.
        width : float
            Extent across the heading (m), > 0.

        Returns
        -------
        Body
            The rectangle, its first corner at the front right.

        Raises
        ------
        DeclarationError
            If ``length`` or ``width`` is not a positive number.

        Examples
        --------
        >>> Body.rectangle(0.8, 0.5).polygon
        ((0.4, -0.25), (0.4, 0.25), (-0.4, 0.25), (-0.4, -0.25))
        """
        problems: list[str] = []
        for name, v in (("length", length), ("width", width)):
            _need(problems, "Body.rectangle", name, v, lambda x: x > 0, "> 0")
        if problems:
            raise DeclarationError(problems, subject="Body")
        a, b = length / 2, width / 2
        return cls(((a, -b), (a, b), (-a, b), (-a, -b)))

    @classmethod
    def regular(cls, radius: float, sides: int = 16) -> Body:
        """A regular polygon of ``sides`` corners on a circle of ``radius``, one straight ahead.

        A round robot is this with enough sides; the corners lie on the circle, so the
        polygon is inside it by at most ``radius * (1 - cos(pi / sides))``.

        Parameters
        ----------
        radius : float
            Radius of the circle the corners lie on (m), > 0.
        sides : int, default 16
            Number of corners, >= 3.

        Returns
        -------
        Body
            The polygon, its first corner at ``(radius, 0)``.

        Raises
        ------
        DeclarationError
            If ``radius`` is not positive or ``sides`` is not a whole number >= 3.

        Examples
        --------
        >>> Body.regular(0.2, 4).polygon[0]
        (0.2, 0.0)
        >>> len(Body.regular(0.2).polygon)
        16
        """
        problems: list[str] = []
        _need(problems, "Body.regular", "radius", radius, lambda x: x > 0, "> 0")
        if isinstance(sides, bool) or not isinstance(sides, int) or sides < 3:
            problems.append(f"Body.regular.sides must be a whole number >= 3, got {sides!r}")
        if problems:
            raise DeclarationError(problems, subject="Body")
        return cls(tuple((radius * math.cos(2 * math.pi * k / sides),
                          radius * math.sin(2 * math.pi * k / sides)) for k in range(sides)))

    @property
    def radius(self) -> float:
        """Distance from the centre to the farthest corner (m), what a turn in place sweeps."""
        return max(math.hypot(x, y) for x, y in self.polygon)

    def side_of(self, x: float, y: float) -> str:
        """The side (``front``, ``back``, ``left``, ``right``) a point of the body's frame is on.

        The one rule for where the body is touched (the simulator's contacts, walls and other
        robots alike) and for what a side's bumper covers (the robot drawing): the point is
        measured from the middle of the bounding box, each coordinate as a share of the half
        extent; beyond the corners' diagonal along the heading it is on the front or the
        back, otherwise on the left or the right. A corner counts as front or back.

        Parameters
        ----------
        x, y : float
            The point, in the robot's frame (m).

        Returns
        -------
        str
            One of ``"front"``, ``"back"``, ``"left"``, ``"right"``.

        Examples
        --------
        >>> b = Body.rectangle(0.8, 0.5)
        >>> b.side_of(0.4, 0.1), b.side_of(-0.4, 0.25), b.side_of(0.1, -0.25)
        ('front', 'back', 'right')
        """
        u, v = self._shares(x, y)
        if abs(u) >= abs(v) - _CORNER:
            return "front" if u >= 0 else "back"
        return "left" if v > 0 else "right"

    def _shares(self, x: float, y: float) -> tuple[float, float]:
        xs = [p[0] for p in self.polygon]
        ys = [p[1] for p in self.polygon]
        cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2
        return (x - cx) / (self.length / 2), (y - cy) / (self.width / 2)

    def face(self, side: str) -> tuple[tuple[float, float], ...]:
        """The stretch of the outline on ``side`` (by :meth:`side_of`), as a polyline.

        Each edge is cut where it crosses a corners' diagonal, so the stretch is exactly the
        outline a touch on ``side`` can be at; counter-clockwise, empty if none.

        Parameters
        ----------
        side : {"front", "back", "left", "right"}
            The side, as :meth:`side_of` names it.

        Returns
        -------
        tuple of (x, y)
            The polyline's points (m), counter-clockwise.

        Raises
        ------
        ValueError
            If ``side`` is not one of the four sides.

        Examples
        --------
        >>> Body.rectangle(0.8, 0.5).face("front")
        ((0.4, -0.25), (0.4, 0.25))
        >>> Body.rectangle(0.8, 0.5).face("left")
        ((0.4, 0.25), (-0.4, 0.25))
        """
        if side not in BUMPER_SIDES:
            raise ValueError(one_of("side", side, BUMPER_SIDES))
        pts = self.polygon
        pieces: list[tuple[tuple[float, float], tuple[float, float], str]] = []
        for i in range(len(pts)):
            a, b = pts[i], pts[(i + 1) % len(pts)]
            (ua, va), (ub, vb) = self._shares(*a), self._shares(*b)
            cuts = sorted(t for t in (_crossing(ua - va, ub - vb), _crossing(ua + va, ub + vb))
                          if t is not None)
            at = [0.0, *cuts, 1.0]
            for t0, t1 in itertools.pairwise(at):
                if t1 - t0 <= 1e-12:
                    continue
                p0 = _lerp(a, b, t0)
                p1 = _lerp(a, b, t1)
                mid = _lerp(a, b, (t0 + t1) / 2)
                pieces.append((p0, p1, self.side_of(*mid)))
        mine = [k[2] == side for k in pieces]
        if not any(mine):
            return ()
        n = len(pieces)
        start = next((i for i in range(n) if mine[i] and not mine[i - 1]), 0)
        out = [pieces[start][0]]
        for k in range(n):
            i = (start + k) % n
            if not mine[i]:
                break
            out.append(pieces[i][1])
        return tuple((round(x, 12) + 0.0, round(y, 12) + 0.0) for x, y in out)

    @property
    def length(self) -> float:
        """Extent along the heading (m)."""
        xs = [x for x, _ in self.polygon]
        return max(xs) - min(xs)

    @property
    def width(self) -> float:
        """Extent across the heading (m)."""
        ys = [y for _, y in self.polygon]
        return max(ys) - min(ys)


@_declaration
@dataclass(frozen=True)
class Drive:
    """How the robot moves: it translates along its heading or turns in place, never both.

    Parameters
    ----------
    kind : {"synchro", "differential"}
        The LABMATE's synchro drive steers all wheels together; a differential drive turns
        by driving its two wheels apart, so its turn rate is bounded by ``2 speed / track``.
    speed : float
        Linear speed (m/s), > 0.
    turn_rate : float
        Angular speed of a turn in place (rad/s), > 0.
    stop_time : float
        Seconds to come to rest before a change of direction, >= 0.
    start_time : float
        Dead time before a new motion starts moving (s), >= 0.
    track : float, optional
        Distance between the wheels (m), > 0; required for a differential drive.
    speeds : mapping level -> float, optional
        Named linear speeds (m/s, > 0) besides ``speed``, e.g. ``{"slow": 0.15}``: a command
        bound to ``"forward@slow"`` (see :class:`Robot`) moves at that speed.
    turn_rates : mapping level -> float, optional
        Named turn rates (rad/s, > 0) besides ``turn_rate``, for ``"turn-left@slow"``.
    stop_before_change : bool
        Whether the drive must come to rest, taking ``stop_time``, before any change of
        motion (of direction, or from translating to turning), whatever the automaton's
        shape. ``False`` (the default): ``stop_time`` is taken only where the automaton
        routes a change of motion through its rest state, as the LABMATE's does.

    Notes
    -----
    Speeds are reached at once: accelerations are not modelled, the dead times
    ``stop_time`` and ``start_time`` stand for them.

    Examples
    --------
    >>> d = Drive("differential", speed=0.5, turn_rate=1.0, track=0.4,
    ...           speeds={"slow": 0.15}, turn_rates={"slow": 0.4})
    >>> d.speeds["slow"], d.turn_rates["slow"], d.stop_before_change
    (0.15, 0.4, False)
    >>> Drive("synchro", speed=0.5, turn_rate=1.0, speeds={"slow": -1})
    Traceback (most recent call last):
    ...
    des_robot.errors.DeclarationError: invalid declaration in 'Drive': Drive.speeds['slow'] \
must be > 0 m/s, got -1
    """

    kind: str
    """``"synchro"`` or ``"differential"``."""
    speed: float
    """Linear speed (m/s)."""
    turn_rate: float
    """Angular speed when turning in place (rad/s)."""
    stop_time: float = 0.0
    """Seconds to come to rest before a change of direction."""
    start_time: float = 0.0
    """Seconds before a new motion starts moving."""
    track: float | None = None
    """Wheel separation of a differential drive (m)."""
    speeds: Mapping[str, float] = field(default_factory=dict)
    """Named linear speeds (m/s), e.g. ``{"slow": 0.15}``."""
    turn_rates: Mapping[str, float] = field(default_factory=dict)
    """Named turn rates (rad/s), e.g. ``{"slow": 0.4}``."""
    stop_before_change: bool = False
    """Whether the drive comes to rest (``stop_time``) before any change of motion."""

    def __post_init__(self) -> None:
        problems: list[str] = []
        for name, unit in (("speeds", "m/s"), ("turn_rates", "rad/s")):
            levels = getattr(self, name)
            if not isinstance(levels, Mapping):
                problems.append(f"Drive.{name} must map level names to {unit}, got "
                                f"{levels!r}")
                object.__setattr__(self, name, {})
                continue
            object.__setattr__(self, name, dict(levels))
            for level, v in levels.items():
                if not isinstance(level, str) or not level or "@" in level:
                    problems.append(f"Drive.{name}: a level name must be a non-empty string "
                                    f"without '@', got {level!r}")
                else:
                    _need(problems, "Drive", f"{name}[{level!r}]", v, lambda x: x > 0,
                          f"> 0 {unit}")
        if not isinstance(self.stop_before_change, bool):
            problems.append(f"Drive.stop_before_change must be True or False, got "
                            f"{self.stop_before_change!r}")
        if self.kind not in DRIVE_KINDS:
            problems.append(one_of("Drive.kind", self.kind, DRIVE_KINDS))
        _need(problems, "Drive", "speed", self.speed, lambda x: x > 0, "> 0 m/s")
        _need(problems, "Drive", "turn_rate", self.turn_rate, lambda x: x > 0, "> 0 rad/s")
        _need(problems, "Drive", "stop_time", self.stop_time, lambda x: x >= 0, ">= 0 s")
        _need(problems, "Drive", "start_time", self.start_time, lambda x: x >= 0, ">= 0 s")
        if self.track is not None:
            _need(problems, "Drive", "track", self.track, lambda x: x > 0, "> 0 m")
        if self.kind == "differential" and not problems:
            if self.track is None:
                problems.append("Drive.track (the wheel separation, m) is required for a "
                                "differential drive")
            else:
                wheels = max([self.speed, *(v for v in self.speeds.values() if _number(v))])
                bound = 2 * wheels / self.track
                rates = {"turn_rate": self.turn_rate, **{
                    f"turn_rates[{k!r}]": v for k, v in self.turn_rates.items() if _number(v)}}
                for name, w in rates.items():
                    if w > bound + 1e-12:
                        problems.append(f"Drive.{name} {w!r} rad/s exceeds what the wheels "
                                        f"allow, 2 speed / track = {bound:.4g} rad/s")
        if problems:
            raise DeclarationError(problems, subject="Drive")

    @property
    def fastest(self) -> tuple[float, float]:
        """The fastest linear (m/s) and angular (rad/s) speed of any level, full speed included.

        What bounds how far the robot can move in a given time (a fleet's contact watch).

        Examples
        --------
        >>> Drive("synchro", speed=0.5, turn_rate=1.0, speeds={"fast": 0.8}).fastest
        (0.8, 1.0)
        """
        return (max([self.speed, *self.speeds.values()]),
                max([self.turn_rate, *self.turn_rates.values()]))

    def rate(self, kind: str, level: str | None = None) -> float:
        """The speed of a motion: ``kind`` ``"go"`` (m/s) or ``"turn"`` (rad/s), at ``level``.

        Parameters
        ----------
        kind : {"go", "turn"}
            A translation or a turn in place.
        level : str, optional
            A level the drive declares in ``speeds`` (for ``"go"``) or ``turn_rates`` (for
            ``"turn"``); ``None`` (the default) is the full ``speed`` or ``turn_rate``.

        Returns
        -------
        float
            The speed, m/s for ``"go"`` and rad/s for ``"turn"``.

        Raises
        ------
        ValueError
            If ``level`` is not one the drive declares for ``kind``.

        Examples
        --------
        >>> Drive("synchro", speed=0.5, turn_rate=1.0, speeds={"slow": 0.1}).rate("go", "slow")
        0.1
        """
        top, levels = ((self.speed, self.speeds) if kind == "go"
                       else (self.turn_rate, self.turn_rates))
        if level is None:
            return top
        if level not in levels:
            field_name = "speeds" if kind == "go" else "turn_rates"
            raise ValueError(one_of(f"speed level (Drive.{field_name})", level, levels))
        return levels[level]


@_declaration
@dataclass(frozen=True)
class SonarRing:
    """The range sensors: ``n`` transducers, each at its own pose, or on a circle pointing out.

    Transducer ``i`` sits at ``poses[i] = (x, y, heading)`` in the robot's frame (m, m, rad:
    x forward, y to the left, the heading counter-clockwise from the robot's): its cone's
    apex is the point and its axis the heading, so a fan can sit on a rectangle's front face.
    Without ``poses``, the shorthands put every transducer on the circle of
    ``mount_radius`` pointing radially outward at ``angles[i]`` from the heading: either the
    ``angles`` given, or ``first_angle + i * spacing`` (``spacing`` defaults to an even ring,
    ``2 pi / n``). Each returns the distance to the nearest obstacle in its cone of
    half-angle ``theta``, clipped to ``[y_min, y_max]``. The ring fires in
    ``firing_groups`` interleaved groups one after another (group ``g`` holds transducers
    ``g, g + firing_groups, ...``), each listening ``2 y_max / speed_of_sound``.

    The figures have the paper's names (``n``, ``theta``, ``y_min``, ``y_max``), as the
    simulator's ring (:class:`des_robot.geometry.SonarRing`) and the tolerance analysis have
    them; the former names (``count``, ``cone_half_angle``, ``range_min``, ``range_max``)
    are refused with the new one suggested.

    Parameters
    ----------
    n : int, optional
        Number of transducers, >= 1; by default the number of ``poses`` (required without).
    poses : sequence of (x, y, heading), optional
        Every transducer's pose in the robot's frame; excludes ``angles``, ``first_angle``,
        ``spacing`` and ``mount_radius``.
    first_angle : float
        Axis of transducer 0 from the heading (rad).
    spacing : float, optional
        Angle between successive transducers (rad).
    angles : sequence of float, optional
        Every transducer's axis (rad); excludes ``first_angle`` and ``spacing``.
    mount_radius : float
        Distance of the transducers from the robot's centre (m), >= 0.
    theta : float
        Half-angle of the beam (rad), in (0, 90) degrees.
    y_min, y_max : float
        Shortest and longest measurable distances (m), ``0 <= y_min < y_max``.
    firing_groups : int
        Groups fired one after another; must divide ``n``.
    speed_of_sound : float
        m/s, > 0.

    Examples
    --------
    >>> fan = SonarRing(poses=[(0.4, 0.1, 0.35), (0.4, 0.0, 0.0), (0.4, -0.1, -0.35)])
    >>> fan.n, fan.axes, fan.even
    (3, (0.35, 0.0, -0.35), False)
    >>> SonarRing(poses=[(0.4, 0.0, 0.0)], mount_radius=0.2)
    Traceback (most recent call last):
    ...
    des_robot.errors.DeclarationError: invalid declaration in 'SonarRing': SonarRing: give \
either poses or mount_radius, not both (poses place every transducer)
    """

    n: int = None  # type: ignore[assignment]  # the number of poses, when not given
    """Number of transducers."""
    poses: tuple[tuple[float, float, float], ...] | None = None
    """Every transducer's ``(x, y, heading)`` in the robot's frame, or ``None`` (a shorthand)."""
    first_angle: float = 0.0
    """Axis of transducer 0 from the heading (rad)."""
    spacing: float | None = None
    """Angle between successive transducers (rad); ``None`` for an even ring."""
    angles: tuple[float, ...] | None = None
    """Every transducer's axis (rad), when not evenly spaced."""
    mount_radius: float = 0.0
    """Distance of the transducers from the centre (m)."""
    theta: float = math.radians(11.0)
    """Beam half-angle (rad)."""
    y_min: float = 0.15
    """Shortest measurable distance (m)."""
    y_max: float = 10.7
    """Longest measurable distance (m)."""
    firing_groups: int = 1
    """Groups fired one after another."""
    speed_of_sound: float = 343.0
    """Speed of sound (m/s)."""

    def __post_init__(self) -> None:
        problems: list[str] = []
        if self.poses is not None:
            self._check_poses(problems)
        n = self.n
        if n is None and self.poses is None:
            problems.append("SonarRing.n (the number of transducers) is required unless poses "
                            "are given")
            n = 0
        elif isinstance(n, bool) or not isinstance(n, int) or n < 1:
            problems.append(f"SonarRing.n must be a whole number >= 1, got {n!r}")
            n = 0
        if self.poses is not None:
            pass  # checked above; the shorthands' fields are excluded there
        elif self.angles is not None:
            if self.spacing is not None or self.first_angle != 0.0:
                problems.append("SonarRing: give either angles or first_angle/spacing, not "
                                "both")
            a = self.angles
            if isinstance(a, str | bytes) or not isinstance(a, Sequence) or \
                    not all(map(_number, a)):
                problems.append(f"SonarRing.angles must be a sequence of finite numbers, got "
                                f"{a!r}")
            else:
                object.__setattr__(self, "angles", tuple(float(x) for x in a))
                if n and len(a) != n:
                    problems.append(f"SonarRing.angles has {len(a)} angles for n={n}")
        else:
            _need(problems, "SonarRing", "first_angle", self.first_angle, lambda x: True, "")
            if self.spacing is not None:
                _need(problems, "SonarRing", "spacing", self.spacing, lambda x: x > 0,
                      "> 0 rad")
        _need(problems, "SonarRing", "mount_radius", self.mount_radius, lambda x: x >= 0,
              ">= 0 m")
        _need(problems, "SonarRing", "theta", self.theta,
              lambda x: 0 < x < math.pi / 2, "in (0, pi/2) rad")
        _need(problems, "SonarRing", "y_min", self.y_min, lambda x: x >= 0, ">= 0 m")
        _need(problems, "SonarRing", "y_max", self.y_max, lambda x: x > 0, "> 0 m")
        if _number(self.y_min) and _number(self.y_max) and self.y_min >= self.y_max:
            problems.append(f"SonarRing.y_min must be < y_max, got "
                            f"{self.y_min!r} >= {self.y_max!r}")
        g = self.firing_groups
        if isinstance(g, bool) or not isinstance(g, int) or g < 1:
            problems.append(f"SonarRing.firing_groups must be a whole number >= 1, got {g!r}")
        elif n and n % g:
            problems.append(f"SonarRing.firing_groups {g} does not divide n={n}")
        _need(problems, "SonarRing", "speed_of_sound", self.speed_of_sound, lambda x: x > 0,
              "> 0 m/s")
        if problems:
            raise DeclarationError(problems, subject="SonarRing")

    def _check_poses(self, problems: list[str]) -> None:
        """Check ``poses`` (and what it excludes); set ``n`` from it when not given."""
        for name, given in (("angles", self.angles is not None),
                            ("first_angle", self.first_angle != 0.0),
                            ("spacing", self.spacing is not None),
                            ("mount_radius", self.mount_radius != 0.0)):
            if given:
                problems.append(f"SonarRing: give either poses or {name}, not both (poses "
                                f"place every transducer)")
        p = self.poses
        if isinstance(p, str | bytes) or not isinstance(p, Sequence) or not p:
            problems.append(f"SonarRing.poses must be a non-empty sequence of (x, y, heading) "
                            f"triples (m, m, rad), got {p!r}")
            object.__setattr__(self, "poses", None)
            return
        bad = [i for i, q in enumerate(p) if isinstance(q, str | bytes) or not (
            isinstance(q, Sequence) and len(q) == 3 and all(map(_number, q)))]
        for i in bad:
            problems.append(f"SonarRing.poses[{i}] must be an (x, y, heading) triple of finite "
                            f"numbers (m, m, rad), got {p[i]!r}")
        if bad:
            object.__setattr__(self, "poses", None)
            if self.n is None:
                object.__setattr__(self, "n", len(p))
            return
        object.__setattr__(self, "poses", tuple((float(x), float(y), float(h))
                                                for x, y, h in p))
        if self.n is None:
            object.__setattr__(self, "n", len(p))
        elif _number(self.n) and self.n != len(p):
            problems.append(f"SonarRing.poses has {len(p)} poses for n={self.n!r}")

    @property
    def even(self) -> bool:
        """Whether the transducers are evenly spaced round the whole circle."""
        return self.angles is None and self.spacing is None and self.poses is None

    @property
    def radial(self) -> bool:
        """Whether every transducer sits on the mount circle pointing outward (no ``poses``)."""
        return self.poses is None

    @property
    def reach(self) -> float:
        """The farthest transducer's distance from the robot's centre (m).

        ``mount_radius`` for a radial ring; with ``poses``, the farthest mount point's. A
        cone's apex is never farther than this from the centre, so ``reach + y_max`` bounds
        what the ring can see.

        Examples
        --------
        >>> SonarRing(poses=[(0.3, 0.4, 0.0), (0.1, 0.0, 0.0)]).reach
        0.5
        """
        if self.poses is None:
            return self.mount_radius
        return max(math.hypot(x, y) for x, y, _ in self.poses)

    @property
    def axes(self) -> tuple[float, ...]:
        """Every transducer's axis from the heading (rad): its heading."""
        if self.poses is not None:
            return tuple(h for _, _, h in self.poses)
        if self.angles is not None:
            return self.angles
        step = 2 * math.pi / self.n if self.spacing is None else self.spacing
        return tuple(self.first_angle + step * i for i in range(self.n))

    @property
    def mounts(self) -> tuple[tuple[float, float, float], ...]:
        """Every transducer's ``(x, y, heading)`` in the robot's frame (m, m, rad).

        The declared ``poses``; for a shorthand ring, each sits on the mount circle on its
        own axis, pointing radially outward.

        Examples
        --------
        >>> [tuple(round(v, 3) for v in m) for m in SonarRing(n=4, mount_radius=0.2).mounts][:2]
        [(0.2, 0.0, 0.0), (0.0, 0.2, 1.571)]
        """
        if self.poses is not None:
            return self.poses
        r = self.mount_radius
        return tuple((r * math.cos(a), r * math.sin(a), a) for a in self.axes)


@_declaration
@dataclass(frozen=True)
class Bumpers:
    """Contact switches: touching an obstacle there stops the robot and steps the ``event``.

    Where the body touches is found in its own frame (the outline's point nearest what it
    touches): its side, by the body's extents (a corner counts as front or back), and its
    bearing from the heading. A bumper covers a whole side, or an arc of bearings.

    Parameters
    ----------
    sides : sequence of {"front", "back", "left", "right"}
        The sides with a bumper along their whole length.
    arcs : mapping name -> (start, end), optional
        Bumpers on arcs of bearings: each runs counter-clockwise from ``start`` to ``end``
        (radians in the body frame, 0 straight ahead, within [-2 pi, 2 pi]; ``end`` may be
        below ``start``, the arc then passing behind, and ``(-pi, pi)`` is all round). A name
        may not be a side's.
    event : str
        The uncontrollable event of the automaton a bumper hit steps (``BUMP``).

    Raises
    ------
    DeclarationError
        Listing every problem: an unknown or repeated side, an arc that is not a pair of
        bearings within [-2 pi, 2 pi] or is empty, an arc named like a side, no event.

    Notes
    -----
    A touch where no bumper is stops the robot too; what it steps, if anything, is the
    robot's ``touch_event`` (:class:`Robot`).

    Examples
    --------
    >>> b = Bumpers(sides=("front",), arcs={"rear-left": (math.pi / 2, math.pi)})
    >>> b.hit("front", 0.2), b.hit("left", 2.0), b.hit("right", -1.0)
    ('front', 'rear-left', None)
    """

    sides: tuple[str, ...] = ("front", "back")
    """Sides with a bumper."""
    arcs: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    """Arc bumpers: name -> (start, end) bearings (rad, counter-clockwise)."""
    event: str = "BUMP"
    """Event stepped on a hit."""

    def __post_init__(self) -> None:
        problems: list[str] = []
        sides = self.sides
        allowed = BUMPER_SIDES
        if isinstance(sides, str) or not isinstance(sides, Sequence):
            problems.append(f"Bumpers.sides must be a sequence of sides among "
                            f"{list(allowed)!r}, got {sides!r}")
        else:
            object.__setattr__(self, "sides", tuple(sides))
            bad = [s for s in sides if s not in allowed]
            if bad:
                problems.append(f"Bumpers.sides must be among {list(allowed)!r}, got {bad!r}")
            twice = sorted({s for s in sides if sides.count(s) > 1})
            if twice:
                problems.append(f"Bumpers.sides names {twice!r} more than once")
        arcs = self.arcs
        if not isinstance(arcs, Mapping):
            problems.append(f"Bumpers.arcs must map arc names to (start, end) bearings in "
                            f"radians, got {arcs!r}")
        else:
            clean: dict[str, tuple[float, float]] = {}
            for name, arc in arcs.items():
                where = f"Bumpers.arcs[{name!r}]"
                if not isinstance(name, str) or not name:
                    problems.append(f"Bumpers.arcs: an arc's name must be a non-empty string, "
                                    f"got {name!r}")
                    continue
                if name in allowed:
                    problems.append(f"{where}: {name!r} is a side's name; name the arc "
                                    f"otherwise, or list the side in Bumpers.sides")
                if isinstance(arc, str) or not isinstance(arc, Sequence) or len(arc) != 2 \
                        or not all(map(_number, arc)):
                    problems.append(f"{where} must be a (start, end) pair of finite bearings "
                                    f"in radians, got {arc!r}")
                    continue
                start, end = float(arc[0]), float(arc[1])
                if not all(-2 * math.pi <= x <= 2 * math.pi for x in (start, end)):
                    problems.append(f"{where}: bearings must be within [-2 pi, 2 pi] radians, "
                                    f"got {arc!r} (degrees? use math.radians)")
                elif start == end:
                    problems.append(f"{where}: start and end are the same bearing "
                                    f"{start!r}: an empty arc")
                clean[name] = (start, end)
            object.__setattr__(self, "arcs", clean)
        if not isinstance(self.event, str) or not self.event:
            problems.append(f"Bumpers.event must be an event name, got {self.event!r}")
        if problems:
            raise DeclarationError(problems, subject="Bumpers")

    def hit(self, side: str, bearing: float) -> str | None:
        """The bumper a touch at ``side`` and ``bearing`` (rad) presses, or ``None``.

        The first arc (in declaration order) that holds the bearing, else the side if it
        has a bumper, else ``None`` (the body touched where it has no bumper).

        Parameters
        ----------
        side : {"front", "back", "left", "right"}
            The side touched, as :meth:`Body.side_of` finds it.
        bearing : float
            The touch's bearing from the heading (rad, counter-clockwise).

        Returns
        -------
        str or None
            The name of the side or arc pressed.

        Examples
        --------
        >>> Bumpers(sides=("front",)).hit("front", 0.0), Bumpers(sides=()).hit("front", 0.0)
        ('front', None)
        """
        turn = 2 * math.pi
        for name, (start, end) in self.arcs.items():
            span = (end - start) % turn or turn  # start == end mod 2 pi: all round
            if (bearing - start) % turn <= span + 1e-12:
                return name
        return side if side in self.sides else None


@_declaration
@dataclass(frozen=True)
class Feed:
    """What feeds one input of a table: a logical sensor read through an interpretation.

    Parameters
    ----------
    sensor : str
        A logical sensor of the model.
    interpretation : str, optional
        A band set of the model (T); by default the one named after the sensor, else the
        model's default.

    Examples
    --------
    >>> Feed("LS-FRWD", interpretation="distance")
    Feed(sensor='LS-FRWD', interpretation='distance')
    """

    sensor: str
    """Logical sensor name."""
    interpretation: str | None = None
    """Interpretation (band set) name."""


@_declaration
@dataclass(frozen=True)
class Robot:
    """The whole robot: body, drive, range sensors, bumpers and what each command does.

    Parameters
    ----------
    name : str
        The robot's name.
    body : Body
        The outline.
    drive : Drive
        How it moves.
    sonar : SonarRing, optional
        The range sensors (sonars or infrared rangers: the same cone model).
    bumpers : Bumpers
        Contact switches.
    bindings : mapping command -> action
        Each command's drive action, one of :data:`ACTIONS` (``"forward"``, ``"turn-left"``,
        ...); a command with no binding changes the automaton's state only. A motion may
        name one of the drive's speed levels after an ``@``: ``"forward@slow"`` moves at
        ``Drive.speeds["slow"]``, ``"turn-left@slow"`` at ``Drive.turn_rates["slow"]``
        (kept apart in :attr:`levels`; :attr:`bindings` then holds the action alone).
    done_event : str, optional
        The uncontrollable event stepped when a bounded motion finishes (``DONE``).
    touch_event : str, optional
        The uncontrollable event stepped when the body touches something where it has no
        bumper (the robot stops all the same). Without one (the default) such a touch
        steps nothing: the automaton stays in its motion state, the robot at rest.

    Raises
    ------
    DeclarationError
        Listing every problem: a missing body or drive, a part of the wrong type, a binding
        to no action or to an undeclared speed level, a transducer outside the body.

    Examples
    --------
    >>> r = Robot("cart", body=Body.rectangle(0.6, 0.4),
    ...           drive=Drive("differential", speed=0.5, turn_rate=1.0, track=0.35),
    ...           sonar=SonarRing(n=8, mount_radius=0.25),
    ...           bindings={"AHEAD": "forward", "LEFT": "turn-left", "HALT": "stop"})
    >>> r.command_for("turn-left"), r.bumpers.sides
    ('LEFT', ('front', 'back'))
    >>> Robot("cart", drive=Drive("synchro", speed=0.5, turn_rate=1.0),
    ...       bindings={"AHEAD": "forwards"})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    des_robot.errors.DeclarationError: 2 invalid declaration in 'cart':
      - Robot.body is missing (a Body: the outline the simulator sweeps and the plots draw)
      - Robot.bindings['AHEAD']: action 'forwards' must be one of ['forward', ...]
    """

    name: str
    body: Body | None = None
    drive: Drive | None = None
    sonar: SonarRing | None = None
    bumpers: Bumpers = field(default_factory=Bumpers)
    bindings: Mapping[str, str] = field(default_factory=dict)
    done_event: str | None = "DONE"
    touch_event: str | None = None
    levels: Mapping[str, str] = field(init=False, default_factory=dict)
    """Command -> the speed level its binding names (``"CREEP": "slow"``), if any."""

    def __post_init__(self) -> None:
        problems: list[str] = []
        if not isinstance(self.name, str) or not self.name:
            problems.append(f"Robot.name must be a non-empty string, got {self.name!r}")
        if self.touch_event is not None and (not isinstance(self.touch_event, str)
                                             or not self.touch_event):
            problems.append(f"Robot.touch_event must be an event name or None, got "
                            f"{self.touch_event!r}")
        if self.body is None:
            problems.append("Robot.body is missing (a Body: the outline the simulator sweeps "
                            "and the plots draw)")
        elif not isinstance(self.body, Body):
            problems.append(f"Robot.body must be a Body, got {self.body!r}")
        if self.drive is None:
            problems.append("Robot.drive is missing (a Drive: speeds and stop time)")
        elif not isinstance(self.drive, Drive):
            problems.append(f"Robot.drive must be a Drive, got {self.drive!r}")
        if self.sonar is not None and not isinstance(self.sonar, SonarRing):
            problems.append(f"Robot.sonar must be a SonarRing, got {self.sonar!r}")
        elif self.sonar is not None and self.sonar.poses is not None and \
                isinstance(self.body, Body):
            for i, (x, y, _) in enumerate(self.sonar.poses):
                out = _outside(self.body.polygon, x, y)
                if out > _ON_BODY:
                    problems.append(f"Robot.sonar.poses[{i}] ({x:g}, {y:g}) is {out:.3g} m "
                                    f"outside the body; a transducer sits on or inside it")
        if not isinstance(self.bumpers, Bumpers):
            problems.append(f"Robot.bumpers must be Bumpers, got {self.bumpers!r}")
        if not isinstance(self.bindings, Mapping):
            problems.append(f"Robot.bindings must map command names to actions, got "
                            f"{self.bindings!r}")
        else:
            bindings, levels = {}, {}
            for cmd, binding in self.bindings.items():
                action, level = (binding.split("@", 1) if isinstance(binding, str)
                                 and "@" in binding else (binding, None))
                bindings[cmd] = action
                if action not in ACTIONS:
                    problems.append(one_of(f"Robot.bindings[{cmd!r}]: action", action, ACTIONS))
                elif level is not None:
                    kind = ACTIONS[action][0]
                    if kind not in ("go", "turn"):
                        problems.append(f"Robot.bindings[{cmd!r}]: {binding!r}: only a motion "
                                        f"(forward, backward, turn-left, turn-right) takes a "
                                        f"speed level")
                    elif isinstance(self.drive, Drive):
                        try:
                            self.drive.rate(kind, level)
                        except ValueError as exc:
                            problems.append(f"Robot.bindings[{cmd!r}]: {exc}")
                    levels[cmd] = level
            object.__setattr__(self, "bindings", bindings)
            object.__setattr__(self, "levels", levels)
        if problems:
            raise DeclarationError(problems, subject=str(self.name))

    def actions(self) -> dict[str, tuple[str, int]]:
        """Command name -> the controller's (action, direction)."""
        return {cmd: ACTIONS[a] for cmd, a in self.bindings.items()}

    def rates(self) -> dict[str, float]:
        """Command -> the speed it moves at (m/s or rad/s), for the commands bound at a level.

        A motion command not in it moves at the drive's full ``speed`` or ``turn_rate``.

        Examples
        --------
        >>> r = Robot("r", body=Body.rectangle(0.4, 0.3),
        ...           drive=Drive("synchro", speed=0.5, turn_rate=1.0, speeds={"slow": 0.15}),
        ...           bindings={"GO": "forward", "CREEP": "forward@slow"})
        >>> r.bindings["CREEP"], r.levels, r.rates()
        ('forward', {'CREEP': 'slow'}, {'CREEP': 0.15})
        >>> Robot("r", body=Body.rectangle(0.4, 0.3),
        ...       drive=Drive("synchro", speed=0.5, turn_rate=1.0, speeds={"slow": 0.15}),
        ...       bindings={"CREEP": "forward@slw"})
        Traceback (most recent call last):
        ...
        des_robot.errors.DeclarationError: invalid declaration in 'r': Robot.bindings['CREEP']: \
speed level (Drive.speeds) 'slw' must be one of ['slow']
        """
        drive = self.drive
        if drive is None:  # pragma: no cover - a Robot without a drive is refused
            return {}
        return {cmd: drive.rate(ACTIONS[self.bindings[cmd]][0], level)
                for cmd, level in self.levels.items()}

    def describe(self) -> list[tuple[str, str]]:
        """The robot in a few ``(part, text)`` lines, as ``des-robot check`` prints it.

        Examples
        --------
        >>> r = Robot("cube", body=Body.rectangle(0.4, 0.3),
        ...           drive=Drive("synchro", speed=0.5, turn_rate=1.0, stop_time=0.2,
        ...                       speeds={"slow": 0.1}, stop_before_change=True),
        ...           sonar=SonarRing(poses=[(0.2, 0.1, 0.3), (0.2, -0.1, -0.3)]),
        ...           bindings={"CREEP": "forward@slow"})
        >>> for part, text in r.describe():
        ...     print(f"{part:8} {text}")
        body     0.4 x 0.3 m, 4 corners
        drive    synchro, 0.5 m/s, 1 rad/s; stop 0.2 s before any change of motion (the \
drive's declaration); start 0 s
        levels   speeds slow 0.1 m/s
        sonar    2 transducers at their own poses (x m, y m, heading deg): (0.2, 0.1, 17.2), \
(0.2, -0.1, -17.2); cone 11 deg, 0.15-10.7 m, 1 firing group(s)
        bumpers  front, back -> BUMP; a touch elsewhere steps nothing
        bindings CREEP forward@slow
        """
        out: list[tuple[str, str]] = []
        if self.body is not None:
            b = self.body
            out.append(("body", f"{b.length:.4g} x {b.width:.4g} m, {len(b.polygon)} corners"))
        d = self.drive
        if d is not None:
            stop = ("before any change of motion (the drive's declaration)"
                    if d.stop_before_change else
                    "where the automaton routes a change of motion through its rest state")
            track = "" if d.track is None else f", track {d.track:g} m"
            out.append(("drive", f"{d.kind}, {d.speed:g} m/s, {d.turn_rate:.4g} rad/s{track}; "
                                 f"stop {d.stop_time:g} s {stop}; start {d.start_time:g} s"))
            levels = [f"speeds {k} {v:g} m/s" for k, v in d.speeds.items()]
            levels += [f"turn_rates {k} {v:.4g} rad/s" for k, v in d.turn_rates.items()]
            if levels:
                out.append(("levels", ", ".join(levels)))
        s = self.sonar
        if s is not None:
            if s.poses is not None:
                where = "at their own poses (x m, y m, heading deg): " + ", ".join(
                    f"({x:.4g}, {y:.4g}, {math.degrees(h):.1f})" for x, y, h in s.poses)
            else:
                axes = ("evenly spaced from " + f"{math.degrees(s.first_angle):.4g} deg"
                        if s.even else "on axes (deg) " + ", ".join(
                            f"{math.degrees(a):.4g}" for a in s.axes))
                where = f"radial on a circle of {s.mount_radius:g} m, {axes}"
            out.append(("sonar", f"{s.n} transducers {where}; cone "
                                 f"{math.degrees(s.theta):.4g} deg, {s.y_min:g}-{s.y_max:g} m, "
                                 f"{s.firing_groups} firing group(s)"))
        bump = self.bumpers
        covered = [*bump.sides, *(f"{name} ({math.degrees(lo):.4g} to {math.degrees(hi):.4g} deg)"
                                for name, (lo, hi) in bump.arcs.items())]
        touch = (f"; a touch elsewhere steps {self.touch_event}" if self.touch_event else
                 "; a touch elsewhere steps nothing" if covered else "")
        out.append(("bumpers", f"{', '.join(covered) or 'none'} -> {bump.event}{touch}"))
        out.append(("bindings", ", ".join(f"{c} {self.binding(c)}" for c in self.bindings)
                    or "none"))
        return out

    def binding(self, command: str) -> str | None:
        """The binding of ``command`` as declared (``"forward@slow"``), or ``None``.

        Parameters
        ----------
        command : str
            A command name.

        Returns
        -------
        str or None
            The action, with ``@level`` when the command is bound at a speed level; ``None``
            for a command with no binding.
        """
        action = self.bindings.get(command)
        if action is None:
            return None
        level = self.levels.get(command)
        return action if level is None else f"{action}@{level}"

    def command_for(self, action: str) -> str | None:
        """The command this robot binds to drive ``action``, or ``None`` if none is bound.

        The inverse of :attr:`bindings`: code that must make the robot do something (stop
        on a bump, ask the position, turn towards a goal) asks the robot for the command's
        name instead of assuming the LABMATE's. Where several commands are bound to one
        action, the first declared at full speed is the one (else the first at a speed
        level).

        Parameters
        ----------
        action : str
            One of :data:`ACTIONS` (``"forward"``, ``"stop"``, ``"get-position"``, ...).

        Returns
        -------
        str or None
            The command's name.

        Raises
        ------
        ValueError
            If ``action`` is not one of :data:`ACTIONS`.

        Examples
        --------
        >>> r = Robot("r", body=Body.rectangle(0.4, 0.3),
        ...           drive=Drive("differential", speed=0.5, turn_rate=1.0, track=0.3),
        ...           bindings={"AHEAD": "forward", "HALT": "stop"})
        >>> r.command_for("stop"), r.command_for("backward")
        ('HALT', None)
        """
        if action not in ACTIONS:
            raise ValueError(one_of("action", action, ACTIONS))
        bound = [c for c, a in self.bindings.items() if a == action]
        return next((c for c in bound if c not in self.levels), bound[0] if bound else None)
