"""First contact of two moving robots.

Each robot moves by one of the two motion primitives (:class:`~des_robot.geometry.Motion`):
a translation along its heading or a rotation in place, so both poses are closed-form in
time. :func:`pair_contact` finds the first instant the two footprints (convex polygons)
touch:

* neither rotates (translations and stops): in the frame of one body the other translates
  at the difference of their velocities, and the first contact of two convex polygons under
  a translation is the shortest ray cast from either's corners, along the relative motion,
  to the other's edges (exact, as for the walls in :mod:`des_robot.geometry.sweep`);
* one rotates and the other stands: the rotating body's swept region is bisected against
  the standing footprint down to ``tol``, as :func:`~des_robot.geometry.first_contact` does
  against the walls;
* both move and one of them rotates: conservative advancement. The gap between the two
  footprints cannot shrink faster than the sum of the fastest point speeds of the two bodies
  (``|v|`` for a translation, ``|w| r`` for a rotation, ``r`` the body's radius), so the
  next instant worth looking at is ``gap / speed`` ahead; contact is declared when the gap
  is below ``gap_tol`` and shrinking.

In every case the answer is at most ``tol`` seconds (or, in the last, ``gap_tol`` metres)
before the true contact, never after it, and the footprints are apart at that instant.
Where each body is touched is :func:`~des_robot.geometry.contact.touch_at`, the rule a
contact with the world follows too.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from numpy.typing import NDArray

from des_robot.core.robot import Body
from des_robot.geometry.contact import first_hit, swept
from des_robot.geometry.kinematics import Motion, Pose, _corners, footprint, pose_at
from des_robot.geometry.sonar.cone_jit import sweep_kernels
from des_robot.geometry.sweep import _ray_hits

__all__ = ["pair_contact", "point_speed"]

_F = NDArray[np.float64]


def point_speed(motion: Motion, body: Body) -> float:
    """The fastest speed of any point of ``body`` under ``motion`` (m/s)."""
    if motion.v != 0.0:
        return abs(motion.v)
    return abs(motion.w) * body.radius


def _edges(corners: _F) -> _F:
    return np.hstack((corners, np.roll(corners, -1, axis=0)))


def _translation_pair(pa: Pose, va: float, ba: Body, pb: Pose, vb: float, bb: Body,
                      duration: float) -> float | None:
    """Exact first contact of two translating (or standing) convex bodies, or ``None``."""
    ux = va * math.cos(pa.heading) - vb * math.cos(pb.heading)
    uy = va * math.sin(pa.heading) - vb * math.sin(pb.heading)
    speed = math.hypot(ux, uy)
    if speed == 0.0:
        return None
    ux, uy = ux / speed, uy / speed
    ca = np.ascontiguousarray(_corners(pa, ba))
    cb = np.ascontiguousarray(_corners(pb, bb))
    kernels = sweep_kernels()
    if kernels is not None:
        dist = float(kernels[0](ca, ux, uy, np.ascontiguousarray(_edges(cb)), cb))
    else:
        u = np.array([ux, uy])
        d1 = _ray_hits(ca, u, _edges(cb)).min(initial=math.inf)
        d2 = _ray_hits(cb, -u, _edges(ca)).min(initial=math.inf)
        dist = float(min(d1, d2))
    t = dist / speed
    return None if t > duration else t


def pair_contact(pa: Pose, ma: Motion, ba: Body, pb: Pose, mb: Motion, bb: Body,
                 duration: float, *, tol: float = 1e-6, gap_tol: float = 1e-6
                 ) -> float | None:
    """The first time within ``duration`` s at which two moving footprints touch, or ``None``.

    ``pa``, ``ma``, ``ba`` are the first robot's pose at time 0, its motion and its body;
    ``pb``, ``mb``, ``bb`` the second's. Footprints that already overlap give 0. The
    answer is never after the true contact (see the module docstring for the three cases).

    Examples
    --------
    >>> from des_robot.geometry.kinematics import LABMATE
    >>> t = pair_contact(Pose(0.0, 0.0), Motion.translate(0.3), LABMATE,
    ...                  Pose(3.0, 0.0, math.pi), Motion.translate(0.3), LABMATE, 60.0)
    >>> abs(t - (3.0 - 0.762) / 0.6) < 1e-6
    True
    """
    if ma.kind == "stop" and mb.kind == "stop":
        return None
    # far apart: no contact before the gap could close at the fastest point speeds
    reach = (point_speed(ma, ba) + point_speed(mb, bb)) * duration
    if math.hypot(pa.x - pb.x, pa.y - pb.y) > ba.radius + bb.radius + reach:
        return None
    fa, fb = footprint(pa, ba), footprint(pb, bb)
    if shapely.intersects(fa, fb):
        return 0.0
    if ma.w == 0.0 and mb.w == 0.0:
        hit = _translation_pair(pa, ma.v, ba, pb, mb.v, bb, duration)
        return None if hit is None else max(0.0, hit - tol / 2)
    if mb.kind == "stop" or ma.kind == "stop":
        rot, rm, rb, fixed = (pa, ma, ba, fb) if mb.kind == "stop" else (pb, mb, bb, fa)
        if shapely.distance(shapely.Point(rot.x, rot.y), fixed) > rb.radius:
            return None  # the rotating body's disc misses the standing one
        shapely.prepare(fixed)
        return first_hit(lambda a, b: bool(shapely.intersects(
            fixed, swept(pose_at(rot, rm, a), rm, b - a, body=rb))), duration, tol)
    return _advance(pa, ma, ba, pb, mb, bb, duration, gap_tol)


def _advance(pa: Pose, ma: Motion, ba: Body, pb: Pose, mb: Motion, bb: Body,
             duration: float, gap_tol: float) -> float | None:
    """Conservative advancement of two moving bodies (one of them rotating)."""
    speed = point_speed(ma, ba) + point_speed(mb, bb)

    def gap(t: float) -> float:
        return float(shapely.distance(footprint(pose_at(pa, ma, t), ba),
                                      footprint(pose_at(pb, mb, t), bb)))

    t, g = 0.0, gap(0.0)
    if g <= gap_tol:  # touching at the start: only a shrinking gap is a contact
        h = gap_tol / speed
        if gap(h) < g:
            return 0.0
        t, g = h, gap(h)
    while t <= duration:
        if g <= gap_tol:
            return t
        t += (g - gap_tol / 2) / speed  # the gap is still >= gap_tol / 2 there
        if t > duration:
            return None
        g = gap(t)
    return None
