"""Robot pose, the LABMATE body and footprints, and its two motion primitives in closed form.

The LABMATE (Transitions Research Corporation) is a square platform about 30 in (0.762 m) on a
side that either translates along its heading or rotates in place; it never drives an arc. A
:class:`Motion` is therefore a translation at signed speed ``v`` (m/s, negative = backward) or a
rotation in place at signed angular speed ``w`` (rad/s, positive = counter-clockwise), and the
pose during a motion has a closed form (:func:`pose_at`). Swept regions and contact times are in
:mod:`des_robot.geometry.contact`. :func:`wrap_angle` is the package's one angle wrap.

A body is the model's own :class:`des_robot.core.robot.Body` (a convex polygon round the
centre); :data:`LABMATE` is the default.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import overload

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely import Polygon

from des_robot.core.robot import Body

__all__ = [
    "LABMATE",
    "Motion",
    "Pose",
    "footprint",
    "footprints",
    "pose_at",
    "wrap_angle",
]


@overload
def wrap_angle(angle: float) -> float: ...
@overload
def wrap_angle(angle: NDArray[np.float64]) -> NDArray[np.float64]: ...
def wrap_angle(angle: float | NDArray[np.float64]) -> float | NDArray[np.float64]:
    """An angle (rad) or an array of them wrapped into ``[-pi, pi)``.

    The one angle wrap of the package: ``(angle + pi) % (2 pi) - pi``, elementwise on an
    array. ``pi`` itself wraps to ``-pi``.

    Parameters
    ----------
    angle : float or numpy.ndarray
        Angle or angles in radians, any magnitude.

    Returns
    -------
    float or numpy.ndarray
        The same angles in ``[-pi, pi)``, of the same type as ``angle``.

    Examples
    --------
    >>> round(wrap_angle(3 * math.pi / 2), 12)
    -1.570796326795
    >>> wrap_angle(math.pi) == -math.pi
    True
    >>> wrap_angle(np.array([0.0, 2 * math.pi + 0.5])).round(6).tolist()
    [0.0, 0.5]
    """
    return (angle + math.pi) % (2 * math.pi) - math.pi


def _finite(owner: str, **values: float) -> None:
    for key, value in values.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TypeError(f"{owner}.{key} must be a number, got {type(value).__name__}")
        if not math.isfinite(value):
            raise ValueError(f"{owner}.{key} must be finite, got {value!r}")


@dataclass(frozen=True)
class Pose:
    """Position (m) and heading (rad, 0 = +x, counter-clockwise positive; not wrapped).

    Parameters
    ----------
    x, y : float
        Position in the world (m), finite.
    heading : float, default 0.0
        Heading (rad), finite; 0 along +x, counter-clockwise positive.

    Raises
    ------
    ValueError
        If a value is not finite.

    Examples
    --------
    >>> Pose(1.0, 2.0, math.pi / 2).heading_deg
    90.0
    """

    x: float
    """Position along the world x axis (m)."""
    y: float
    """Position along the world y axis (m)."""
    heading: float = 0.0
    """Heading in radians, 0 along +x, counter-clockwise positive."""

    def __post_init__(self) -> None:
        _finite("Pose", x=self.x, y=self.y, heading=self.heading)

    @property
    def heading_deg(self) -> float:
        """Heading in degrees."""
        return math.degrees(self.heading)

    @classmethod
    def _trusted(cls, x: float, y: float, heading: float) -> Pose:
        """A pose from values already known to be finite floats (the kinematics' hot path)."""
        pose = object.__new__(cls)
        object.__setattr__(pose, "x", x)
        object.__setattr__(pose, "y", y)
        object.__setattr__(pose, "heading", heading)
        return pose


LABMATE = Body.rectangle(0.762, 0.762)
"""The LABMATE body: a 0.762 m (30 in) square (the default of the functions here)."""


def _local(body: Body) -> NDArray[np.float64]:
    """The body's corners in its own frame as an array (k, 2)."""
    return np.array(body.polygon, dtype=float)


@dataclass(frozen=True)
class Motion:
    """A motion primitive: translate at ``v`` (m/s) or rotate in place at ``w`` (rad/s).

    Raises
    ------
    ValueError
        If both ``v`` and ``w`` are non-zero (the LABMATE does one or the other).

    Examples
    --------
    >>> Motion.translate(0.5).kind, Motion.rotate(-0.3).kind, Motion().kind
    ('translate', 'rotate', 'stop')
    """

    v: float = 0.0
    """Signed linear speed along the heading (m/s); negative drives backward."""
    w: float = 0.0
    """Signed angular speed (rad/s); positive turns counter-clockwise."""

    def __post_init__(self) -> None:
        _finite("Motion", v=self.v, w=self.w)
        if self.v != 0 and self.w != 0:
            raise ValueError(
                f"Motion(v={self.v!r}, w={self.w!r}) combines translation and rotation; "
                "the LABMATE either translates or rotates in place"
            )

    @classmethod
    def translate(cls, v: float) -> Motion:
        """Translate along the heading at signed speed ``v`` (m/s)."""
        return cls(v=v)

    @classmethod
    def rotate(cls, w: float) -> Motion:
        """Rotate in place at signed angular speed ``w`` (rad/s)."""
        return cls(w=w)

    @property
    def kind(self) -> str:
        """``'translate'``, ``'rotate'`` or ``'stop'``."""
        if self.v != 0:
            return "translate"
        return "rotate" if self.w != 0 else "stop"


def footprint(pose: Pose, body: Body = LABMATE) -> Polygon:
    """Return the body's rectangle at ``pose`` as a shapely polygon.

    Examples
    --------
    >>> round(footprint(Pose(0.0, 0.0, 0.3)).area, 6)
    0.580644
    """
    return Polygon(_corners(pose, body))


def _corners(pose: Pose, body: Body) -> NDArray[np.float64]:
    c, s = math.cos(pose.heading), math.sin(pose.heading)
    local = _local(body)
    return np.column_stack(
        (pose.x + c * local[:, 0] - s * local[:, 1], pose.y + s * local[:, 0] + c * local[:, 1])
    )


def pose_at(pose: Pose, motion: Motion, t: float) -> Pose:
    """Return the pose ``t`` seconds into ``motion`` started at ``pose`` (closed form).

    Examples
    --------
    >>> pose_at(Pose(0.0, 0.0, 0.0), Motion.translate(-0.5), 2.0)
    Pose(x=-1.0, y=0.0, heading=0.0)
    """
    if not math.isfinite(t):
        raise ValueError(f"pose_at: t must be finite, got {t!r}")
    if motion.v != 0:
        d = motion.v * t
        return Pose._trusted(pose.x + d * math.cos(pose.heading),
                             pose.y + d * math.sin(pose.heading), pose.heading)
    return Pose._trusted(pose.x, pose.y, pose.heading + motion.w * t)


def footprints(
    xy: NDArray[np.float64] | Sequence[Sequence[float]],
    heading: NDArray[np.float64] | Sequence[float],
    body: Body = LABMATE,
) -> NDArray[np.object_]:
    """Return footprints for arrays of positions (k, 2) and headings (k,) as an array of polygons.

    Examples
    --------
    >>> footprints([[0.0, 0.0], [1.0, 1.0]], [0.0, 1.0]).shape
    (2,)
    """
    xy = np.asarray(xy, dtype=float)
    h = np.asarray(heading, dtype=float)[:, None]
    local = _local(body)
    c, s = np.cos(h), np.sin(h)
    x = xy[:, :1] + c * local[:, 0] - s * local[:, 1]
    y = xy[:, 1:] + s * local[:, 0] + c * local[:, 1]
    result: NDArray[np.object_] = shapely.polygons(np.stack((x, y), axis=-1))
    return result
