"""Sensor frames in the world, and whether a second reading can see the first one's point.

A frame is a transducer's apex and axis in world coordinates. Inside a frame the tolerance
analysis uses ``depth`` along the axis and ``lateral``, positive to the right of the axis
(``docs/tolerance.md``, Section 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from des_robot.geometry import Pose, SonarRing

__all__ = ["Frame", "classify", "reach"]

_ARC_SAMPLES = 721


@dataclass(frozen=True)
class Frame:
    """A transducer's apex ``(x, y)`` and world axis angle ``axis`` (rad).

    Examples
    --------
    >>> f = Frame(0.0, 0.0, math.pi / 2)           # looking along +y
    >>> [round(v, 6) for v in f.to_world(0.5, 2.0)]  # 0.5 m to the right at depth 2
    [0.5, 2.0]
    >>> [round(v, 6) for v in f.local((0.5, 2.0))]
    [0.5, 2.0]
    """

    x: float
    y: float
    axis: float

    @classmethod
    def of(cls, ring: SonarRing, pose: Pose, transducer: int) -> Frame:
        """The frame of ``transducer`` of ``ring`` when the robot is at ``pose``.

        Its origin is the transducer's apex (where it is mounted), its axis where it points.
        """
        a = pose.heading + float(ring.angles[transducer])
        if ring.mounts is not None:  # declared poses: the apex is the mount point
            xy, _ = ring.apexes(pose)
            return cls(float(xy[transducer, 0]), float(xy[transducer, 1]), a)
        return cls(pose.x + ring.mount_radius * math.cos(a),
                   pose.y + ring.mount_radius * math.sin(a), a)

    @property
    def u(self) -> tuple[float, float]:
        """Unit vector along the axis."""
        return (math.cos(self.axis), math.sin(self.axis))

    @property
    def right(self) -> tuple[float, float]:
        """Unit vector to the right of the axis (lateral +)."""
        return (math.sin(self.axis), -math.cos(self.axis))

    def to_world(self, lateral: float, depth: float) -> tuple[float, float]:
        """The world point at ``(lateral, depth)`` of this frame."""
        (ux, uy), (rx, ry) = self.u, self.right
        return (self.x + depth * ux + lateral * rx, self.y + depth * uy + lateral * ry)

    def local(self, point: tuple[float, float]) -> tuple[float, float]:
        """``(lateral, depth)`` of a world point in this frame."""
        dx, dy = point[0] - self.x, point[1] - self.y
        (ux, uy), (rx, ry) = self.u, self.right
        return (dx * rx + dy * ry, dx * ux + dy * uy)

    def as_list(self) -> list[float]:
        """``[x, y, axis]`` for the trace."""
        return [self.x, self.y, self.axis]


def reach(a: Frame, y_a: float, b: Frame, theta: float) -> tuple[float, float] | None:
    """Shortest and longest distance from ``b``'s apex to the part of ``a``'s arc in ``b``'s cone.

    A reading ``y_a`` puts the point ``a`` saw on the arc of radius ``y_a`` inside ``a``'s
    cone (the simulated sonar returns the radial distance). If the same point is what ``b``
    sees, ``b`` reads a distance in this interval. ``None`` when no part of the arc lies in
    ``b``'s cone.
    """
    alpha = np.linspace(-theta, theta, _ARC_SAMPLES)
    (ux, uy), (rx, ry) = a.u, a.right
    px = a.x + y_a * (np.cos(alpha) * ux + np.sin(alpha) * rx)
    py = a.y + y_a * (np.cos(alpha) * uy + np.sin(alpha) * ry)
    dx, dy = px - b.x, py - b.y
    dist = np.hypot(dx, dy)
    bx, by = b.u
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_off = (dx * bx + dy * by) / dist
    inside = cos_off >= math.cos(theta) - 1e-12
    if not inside.any():
        return None
    seen = dist[inside]
    return float(seen.min()), float(seen.max())


def classify(a: Frame, y_a: float, b: Frame, y_b: float, theta: float, *,
             slack: float = 0.005) -> str:
    """Compare a second reading with the first: ``"same"``, ``"farther"`` or ``"nearer"``.

    ``"same"``: ``y_b`` is a distance at which ``b`` would see the point ``a`` saw (within
    ``slack`` metres, for rounding and small noise); this is the paper's "same reading",
    generalised to apexes that moved. ``"farther"``: ``b`` sees nothing there, so the point
    lies where ``b``'s cone does not reach (an edge). ``"nearer"``: ``b`` sees something
    closer than that point could be.

    Examples
    --------
    >>> a, b = Frame(0.0, 0.0, math.pi / 2), Frame(0.0, 1.0, math.pi / 2)  # moved 1 m closer
    >>> theta = math.radians(11)
    >>> classify(a, 3.0, b, 2.0, theta), classify(a, 3.0, b, 2.6, theta)
    ('same', 'farther')
    """
    span = reach(a, y_a, b, theta)
    if span is None:
        return "farther" if y_b > y_a else "nearer"
    lo, hi = span
    if y_b > hi + slack:
        return "farther"
    if y_b < lo - slack:
        return "nearer"
    return "same"
