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
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, TypeVar

from des_robot.errors import DeclarationError, one_of

__all__ = [
    "ACTIONS",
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


_RENAMED: dict[str, dict[str, str]] = {
    "SonarRing": {"count": "n", "cone_half_angle": "theta", "range_min": "y_min",
                  "range_max": "y_max"},
}
"""Former field names of a declaration -> today's, suggested when a model uses the old one."""


def _declaration(cls: type[_T]) -> type[_T]:
    """Make unknown keyword fields a :class:`DeclarationError` that suggests the right name."""
    init = cls.__init__
    names = [f.name for f in fields(cls)]  # type: ignore[arg-type]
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
        """A ``length`` (along the heading) by ``width`` rectangle centred on the robot."""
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

    Speeds are reached at once: accelerations are not modelled, the dead times
    ``stop_time`` and ``start_time`` stand for them.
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

    def __post_init__(self) -> None:
        problems: list[str] = []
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
            elif self.turn_rate > 2 * self.speed / self.track + 1e-12:
                problems.append(f"Drive.turn_rate {self.turn_rate!r} rad/s exceeds what the "
                                f"wheels allow, 2 speed / track = "
                                f"{2 * self.speed / self.track:.4g} rad/s")
        if problems:
            raise DeclarationError(problems, subject="Drive")


@_declaration
@dataclass(frozen=True)
class SonarRing:
    """The range sensors: ``n`` transducers on a circle, each pointing radially outward.

    Transducer ``i`` points at ``angles[i]`` from the heading, counter-clockwise: either the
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
    n : int
        Number of transducers, >= 1.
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
    """

    n: int
    """Number of transducers."""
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
        n = self.n
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            problems.append(f"SonarRing.n must be a whole number >= 1, got {n!r}")
            n = 0
        if self.angles is not None:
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

    @property
    def even(self) -> bool:
        """Whether the transducers are evenly spaced round the whole circle."""
        return self.angles is None and self.spacing is None

    @property
    def axes(self) -> tuple[float, ...]:
        """Every transducer's axis from the heading (rad)."""
        if self.angles is not None:
            return self.angles
        step = 2 * math.pi / self.n if self.spacing is None else self.spacing
        return tuple(self.first_angle + step * i for i in range(self.n))

    @property
    def mounts(self) -> tuple[tuple[float, float, float], ...]:
        """Every transducer's ``(x, y, heading)`` in the robot's frame (m, m, rad).

        Each sits on the mount circle on its own axis, pointing radially outward.

        Examples
        --------
        >>> [tuple(round(v, 3) for v in m) for m in SonarRing(n=4, mount_radius=0.2).mounts][:2]
        [(0.2, 0.0, 0.0), (0.0, 0.2, 1.571)]
        """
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
        allowed = ("front", "back", "left", "right")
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
        ...); a command with no binding changes the automaton's state only.
    done_event : str, optional
        The uncontrollable event stepped when a bounded motion finishes (``DONE``).
    touch_event : str, optional
        The uncontrollable event stepped when the body touches something where it has no
        bumper (the robot stops all the same). Without one (the default) such a touch
        steps nothing: the automaton stays in its motion state, the robot at rest.
    """

    name: str
    body: Body | None = None
    drive: Drive | None = None
    sonar: SonarRing | None = None
    bumpers: Bumpers = field(default_factory=Bumpers)
    bindings: Mapping[str, str] = field(default_factory=dict)
    done_event: str | None = "DONE"
    touch_event: str | None = None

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
        if not isinstance(self.bumpers, Bumpers):
            problems.append(f"Robot.bumpers must be Bumpers, got {self.bumpers!r}")
        if not isinstance(self.bindings, Mapping):
            problems.append(f"Robot.bindings must map command names to actions, got "
                            f"{self.bindings!r}")
        else:
            object.__setattr__(self, "bindings", dict(self.bindings))
            for cmd, action in self.bindings.items():
                if action not in ACTIONS:
                    problems.append(one_of(f"Robot.bindings[{cmd!r}]: action", action, ACTIONS))
        if problems:
            raise DeclarationError(problems, subject=str(self.name))

    def actions(self) -> dict[str, tuple[str, int]]:
        """Command name -> the controller's (action, direction)."""
        return {cmd: ACTIONS[a] for cmd, a in self.bindings.items()}

    def command_for(self, action: str) -> str | None:
        """The command this robot binds to drive ``action``, or ``None`` if none is bound.

        The inverse of :attr:`bindings`: code that must make the robot do something (stop
        on a bump, ask the position, turn towards a goal) asks the robot for the command's
        name instead of assuming the LABMATE's. Where several commands are bound to one
        action, the first declared is the one.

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
        return next((c for c, a in self.bindings.items() if a == action), None)
