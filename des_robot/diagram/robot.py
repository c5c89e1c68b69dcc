"""The drawing of a declared robot as shapes in its own frame: footprint, cones, bumpers, groups.

:func:`robot_drawing` turns a model's :class:`~des_robot.core.robot.Robot` into a
:class:`RobotDrawing`: plain tuples of points in metres, x forward and y to the left, the
robot's centre at the origin. The writers (:func:`des_robot.diagram.svg.robot_svg` here,
a matplotlib painter in :mod:`des_robot.paper.robot_figure` for PNG and PDF) only place
these shapes; every figure of the drawing is computed here, once. For the LABMATE it is
the paper's Figures 11, 12 and 14: the square platform, the ring of 24 sonars and the four
logical sensors they are grouped into.

Cones are drawn to scale in angle but not in length: a sonar reaching 10.7 m would dwarf a
0.76 m robot, so each cone is drawn out to ``cone_length`` and the true range
``[y_min, y_max]`` is printed in the legend.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from des_robot.core.model import Model
from des_robot.errors import DeclarationError

__all__ = ["PALETTE", "Bumper", "Cone", "Group", "RobotDrawing", "legend",
           "metres", "outline_arc", "robot_drawing", "scale_length"]

Point = tuple[float, float]

PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
           "#17becf", "#bcbd22", "#7f7f7f")
"""Colours of the logical sensor groups, in the order the model declares them."""

UNGROUPED = "#9e9e9e"
"""Colour of a transducer no logical sensor reads."""

NICE = (0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)
"""Round lengths a scale bar may have (m)."""

ARC_STEP = math.radians(2.0)
"""Angular step of the points sampled along a bumper arc."""


@dataclass(frozen=True)
class Cone:
    """One transducer: its pose, its group and the cone it is drawn with."""

    index: int
    """Position in the ring (the index logical sensors name)."""
    pose: tuple[float, float, float]
    """``(x, y, heading)`` in the robot's frame (m, m, rad), from ``SonarRing.mounts``."""
    group: str | None
    """The first logical sensor that reads it, or ``None``."""
    colour: str
    """Its group's colour."""
    polygon: tuple[Point, ...]
    """The cone: the transducer, then points on its arc at ``cone_length``."""
    label_at: Point
    """Where its index is written, just beyond the cone's tip."""


@dataclass(frozen=True)
class Bumper:
    """One bumper, drawn along the body's outline."""

    name: str
    """``"front"``, ``"back"``, ``"left"``, ``"right"`` or the name of an arc."""
    points: tuple[Point, ...]
    """The polyline along the outline it covers."""


@dataclass(frozen=True)
class Group:
    """One logical sensor: the transducers it fuses and where its name is written."""

    name: str
    transducers: tuple[int, ...]
    fusion: str
    colour: str
    labels_at: tuple[Point, ...]
    """Where its name is written: beyond each run of neighbouring cones it holds (a group of
    both flanks is named on each flank)."""


@dataclass(frozen=True)
class RobotDrawing:
    """Everything a writer places: shapes in metres in the robot's frame."""

    name: str
    """The robot's name."""
    footprint: tuple[Point, ...]
    """``Body.polygon``, counter-clockwise."""
    heading: tuple[Point, Point]
    """The heading arrow, from the centre forward."""
    cones: tuple[Cone, ...]
    bumpers: tuple[Bumper, ...]
    bump_event: str
    """The event a bumper hit steps."""
    groups: tuple[Group, ...]
    theta: float
    """The cones' half-angle (rad)."""
    cone_length: float
    """How far the cones are drawn (m)."""
    y_min: float
    """The true shortest range (m)."""
    y_max: float
    """The true longest range (m)."""
    notes: tuple[str, ...]
    """Lines for the legend that are not in any shape (transducers a logical sensor names
    but the ring lacks, transducers in two groups)."""

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of every shape and label point (m)."""
        pts = [*self.footprint, *self.heading]
        for c in self.cones:
            pts += [*c.polygon, c.label_at]
        pts += [p for g in self.groups for p in g.labels_at]
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        return min(xs), min(ys), max(xs), max(ys)


def _ray_hit(polygon: Sequence[Point], bearing: float) -> Point:
    """Where the ray from the centre at ``bearing`` (rad) leaves the convex ``polygon``."""
    dx, dy = math.cos(bearing), math.sin(bearing)
    best: Point = (0.0, 0.0)
    n = len(polygon)
    for i in range(n):
        (ax, ay), (bx, by) = polygon[i], polygon[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        den = dx * ey - dy * ex
        if abs(den) < 1e-15:
            continue
        t = (ax * ey - ay * ex) / den
        s = (ax * dy - ay * dx) / den
        if t > 0 and -1e-12 <= s <= 1 + 1e-12:
            best = (t * dx, t * dy)
    return best


def outline_arc(polygon: Sequence[Point], start: float, end: float) -> tuple[Point, ...]:
    """The outline between two bearings (rad, counter-clockwise from ``start`` to ``end``).

    Points are sampled every :data:`ARC_STEP` and at every corner in between, so the arc
    follows the outline's corners exactly.

    Examples
    --------
    >>> square = ((1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0))
    >>> arc = [tuple(round(v, 6) for v in p) for p in outline_arc(square, 0.0, math.pi / 2)]
    >>> arc[0], (1.0, 1.0) in arc, arc[-1]
    ((1.0, 0.0), True, (0.0, 1.0))
    """
    span = (end - start) % (2 * math.pi) or 2 * math.pi
    steps = max(1, math.ceil(span / ARC_STEP))
    offsets = {k * span / steps for k in range(steps + 1)}
    for x, y in polygon:
        off = (math.atan2(y, x) - start) % (2 * math.pi)
        if off < span:
            offsets.add(off)
    return tuple(_ray_hit(polygon, start + off) for off in sorted(offsets))


def _cone(pose: tuple[float, float, float], theta: float, length: float) -> tuple[Point, ...]:
    x, y, h = pose
    k = max(2, math.ceil(2 * theta / math.radians(3.0)))
    arc = [(x + length * math.cos(h - theta + 2 * theta * i / k),
            y + length * math.sin(h - theta + 2 * theta * i / k)) for i in range(k + 1)]
    return ((x, y), *arc)


def _run_bearings(cones: Sequence[Cone], members: set[int], theta: float) -> list[float]:
    """The mean bearing of each run of ``members`` among the cones ordered round the robot.

    Two cones are neighbours when nothing lies between them and they are no further apart
    than ``2 theta`` or 1.5 times the ring's median spacing, so a fan's two ends are not.
    """
    order = sorted(cones, key=lambda c: c.pose[2] % (2 * math.pi))
    m = len(order)
    gaps = [(order[k].pose[2] - order[k - 1].pose[2]) % (2 * math.pi) for k in range(m)]
    limit = max(2 * theta, 1.5 * sorted(gaps)[m // 2]) + 1e-9
    joined = [order[k].index in members and order[k - 1].index in members
              and gaps[k] <= limit for k in range(m)]
    inside = [c.index in members for c in order]
    if not any(inside):
        return []
    if all(joined):
        return [0.0]
    start = next(k for k in range(m) if inside[k] and not joined[k])
    runs: list[list[float]] = []
    for k in range(m):
        j = (start + k) % m
        if inside[j]:
            if not joined[j]:
                runs.append([])
            runs[-1].append(order[j].pose[2])
    return [math.atan2(sum(map(math.sin, r)), sum(map(math.cos, r))) for r in runs]


def _nice_length(value: float) -> float:
    """``value`` rounded to a tenth of a metre (a hundredth below 0.1 m), for the legend."""
    step = 0.1 if value >= 0.1 else 0.01
    return max(step, round(value / step) * step)


def robot_drawing(model: Model, *, cone_length: float | None = None) -> RobotDrawing:
    """The shapes of ``model``'s robot, in metres in the robot's frame.

    Parameters
    ----------
    model : Model
        A model that declares a robot (``Model(robot=Robot(...))``).
    cone_length : float, optional
        How far to draw each cone (m); by default twice the body's radius rounded to a
        tenth of a metre, or the ring's ``y_max`` if that is shorter.

    Raises
    ------
    DeclarationError
        If the model declares no robot.
    ValueError
        If ``cone_length`` is not a positive number.

    Examples
    --------
    >>> from des_robot.core.loader import load_model
    >>> d = robot_drawing(load_model("models/labmate.py"))
    >>> len(d.cones), [g.name for g in d.groups], [b.name for b in d.bumpers]
    (24, ['LS-FRWD', 'LS-LEFT', 'LS-BKWD', 'LS-RIGHT'], ['front', 'back'])
    """
    robot = model.robot
    if robot is None or robot.body is None:
        raise DeclarationError(["the model declares no robot (robot=Robot(body=..., ...)), "
                                "so there is nothing to draw"], subject=model.name)
    polygon = robot.body.polygon
    ring = robot.sonar
    if cone_length is None:
        twice = _nice_length(2 * robot.body.radius)
        cone_length = twice if ring is None else min(ring.y_max, twice)
    if isinstance(cone_length, bool) or not isinstance(cone_length, int | float) or \
            not math.isfinite(cone_length) or cone_length <= 0:
        raise ValueError(f"cone_length must be a positive number of metres, got "
                         f"{cone_length!r}")
    length = float(cone_length)
    n = ring.n if ring is not None else 0
    colours = {name: PALETTE[i % len(PALETTE)] for i, name in enumerate(model.sensors)}
    owner: dict[int, str] = {}
    notes: list[str] = []
    for name, ls in model.sensors.items():
        missing = [i for i in ls.sensors if not 0 <= i < n]
        if missing:
            notes.append(f"{name} names transducers {missing} the ring does not have")
        for i in ls.sensors:
            if i in owner and 0 <= i < n:
                notes.append(f"transducer {i} is read by {owner[i]} and {name} "
                             f"(drawn in {owner[i]}'s colour)")
            owner.setdefault(i, name)
    cones = []
    if ring is not None:
        for i, pose in enumerate(ring.mounts):
            x, y, h = pose
            group = owner.get(i)
            tip = length * 1.08
            cones.append(Cone(i, pose, group, colours.get(group or "", UNGROUPED),
                              _cone(pose, ring.theta, length),
                              (x + tip * math.cos(h), y + tip * math.sin(h))))
    reach = max([math.hypot(*p) for c in cones for p in c.polygon]
                + [robot.body.radius]) * 1.2
    groups = []
    for name, ls in model.sensors.items():
        fusion = ls.fusion if isinstance(ls.fusion, str) else getattr(
            ls.fusion, "__name__", "custom")
        groups.append(Group(name, tuple(ls.sensors), fusion, colours[name],
                            tuple((reach * math.cos(a), reach * math.sin(a))
                                  for a in _run_bearings(cones, set(ls.sensors),
                                                         ring.theta if ring else 0.0))))
    bumpers = robot.bumpers
    # a side's bumper covers the outline a touch on that side can be at (Body.side_of: the
    # simulator's rule), an arc the outline between its bearings
    drawn = [Bumper(side, robot.body.face(side)) for side in bumpers.sides]
    drawn += [Bumper(name, outline_arc(polygon, a, b)) for name, (a, b) in bumpers.arcs.items()]
    front = max(x for x, _ in polygon)
    return RobotDrawing(
        name=robot.name, footprint=polygon, heading=((0.0, 0.0), (0.7 * front, 0.0)),
        cones=tuple(cones), bumpers=tuple(drawn), bump_event=bumpers.event,
        groups=tuple(groups), theta=ring.theta if ring else 0.0, cone_length=length,
        y_min=ring.y_min if ring else 0.0, y_max=ring.y_max if ring else 0.0,
        notes=tuple(notes))


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):.4g}"


def metres(value: float) -> str:
    """A length in metres as the drawings print it (four significant figures)."""
    return f"{value:.4g}"


def scale_length(size: float) -> float:
    """The scale bar's length for a drawing ``size`` metres wide: a round third of it.

    Examples
    --------
    >>> scale_length(2.9)
    0.5
    """
    return max([n for n in NICE if n <= size / 3] or [NICE[0]])


def legend(d: RobotDrawing) -> list[tuple[str | None, str]]:
    """The legend's lines, each ``(swatch colour or None, text)``, as every writer prints them.

    Examples
    --------
    >>> from des_robot.core.loader import load_model
    >>> legend(robot_drawing(load_model("models/labmate.py")))[1]
    ('#1f77b4', 'LS-FRWD: min of transducers 21, 22, 23, 0, 1, 2')
    """
    xs = [x for x, _ in d.footprint]
    ys = [y for _, y in d.footprint]
    lines: list[tuple[str | None, str]] = [
        (None, f"footprint {metres(max(xs) - min(xs))} m x {metres(max(ys) - min(ys))} m, "
               f"to scale; the arrow is the heading")]
    lines += [(g.colour, f"{g.name}: {g.fusion} of transducers "
                         f"{', '.join(map(str, g.transducers))}") for g in d.groups]
    if d.cones:
        lines.append((None, f"{len(d.cones)} transducers, cone half-angle {_deg(d.theta)} deg, "
                            f"drawn to {metres(d.cone_length)} m; true range "
                            f"{metres(d.y_min)} to {metres(d.y_max)} m"))
    if d.bumpers:
        lines.append((None, f"bumpers (thick): {', '.join(b.name for b in d.bumpers)}; a hit "
                            f"steps {d.bump_event}"))
    else:
        lines.append((None, "no bumpers"))
    lines += [(None, note) for note in d.notes]
    return lines
