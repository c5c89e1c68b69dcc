"""Exact first contact of a translating footprint, by casting rays (vectorised)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from des_robot.core.robot import Body
from des_robot.geometry.kinematics import LABMATE, Pose, _corners
from des_robot.geometry.sonar.cone_jit import sweep_kernels, world_arrays

if TYPE_CHECKING:
    from des_robot.geometry.world import World

__all__ = ["point_clearance", "segments_translation_contact", "translation_contact"]

_F = NDArray[np.float64]


def _ray_hits(origins: _F, u: _F, segs: _F) -> _F:
    """Distances along ``u`` from each origin to each segment (inf where none), shape (k, m)."""
    a = segs[:, :2]
    e = segs[:, 2:] - a
    denom = u[0] * e[:, 1] - u[1] * e[:, 0]  # cross(u, e), per segment
    w = a[None, :, :] - origins[:, None, :]  # a - p
    cross_we = w[..., 0] * e[None, :, 1] - w[..., 1] * e[None, :, 0]
    cross_wu = w[..., 0] * u[1] - w[..., 1] * u[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = cross_we / denom
        t = cross_wu / denom
    ok = (np.abs(denom) > 1e-15) & (t >= -1e-12) & (t <= 1 + 1e-12) & (s >= -1e-12)
    return np.where(ok, np.maximum(s, 0.0), np.inf)


def point_clearance(world: World, x: float, y: float) -> float:
    """Distance from ``(x, y)`` to the nearest wall or obstacle segment (vectorised)."""
    kernels = sweep_kernels()
    if kernels is not None:
        return float(kernels[1](float(x), float(y), world_arrays(world).segments))
    segs = world.segments
    a = segs[:, :2]
    d = segs[:, 2:] - a
    p = np.array([x, y]) - a
    t = np.clip((p * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
    q = p - t[:, None] * d
    return float(np.sqrt((q * q).sum(axis=1).min()))


def translation_contact(world: World, pose: Pose, v: float, duration: float, *,
                        body: Body = LABMATE) -> float | None:
    """Time at which the footprint, translating at signed speed ``v``, first touches the world.

    Contact of two polygons moving apart by a translation happens first either where a
    footprint corner meets a wall segment or where a wall vertex meets a footprint edge, so
    the earliest contact is the shortest of the rays cast from the footprint's corners along
    the motion and from every wall vertex against it. Returns ``None`` if there is none within
    ``duration``. The footprint is assumed free at the start.

    Examples
    --------
    >>> import shapely
    >>> from des_robot.geometry.world import Obstacle, World
    >>> w = World("demo", shapely.box(-5.0, -5.0, 10.0, 5.0),
    ...           [Obstacle("wall", shapely.box(4.0, -2.0, 4.01, 2.0))])
    >>> round(translation_contact(w, Pose(0.0, 0.0), 10.0, 10.0), 6)
    0.3619
    """
    if v == 0 or duration <= 0:
        return None
    u = np.array([math.cos(pose.heading), math.sin(pose.heading)]) * math.copysign(1.0, v)
    reach = abs(v) * duration
    corners = _corners(pose, body)
    kernels = sweep_kernels()
    if kernels is not None:
        arrays = world_arrays(world)
        segs, verts = arrays.segments, arrays.vertices
        dist = float(kernels[0](corners, float(u[0]), float(u[1]), segs, verts))
        return None if dist > reach else dist / abs(v)
    segs = world.segments
    d1 = _ray_hits(corners, u, segs).min(initial=math.inf)
    edges = np.hstack((corners, np.roll(corners, -1, axis=0)))
    verts = world_arrays(world).vertices
    d2 = _ray_hits(verts, -u, edges).min(initial=math.inf)
    dist = float(min(d1, d2))
    if dist > reach:
        return None
    return dist / abs(v)


def segments_translation_contact(segs: _F, pose: Pose, v: float, duration: float, *,
                                 body: Body = LABMATE) -> float | None:
    """:func:`translation_contact` against the segments ``segs`` (m, 4) alone.

    Their vertices are both ends of every segment; used for the few segments near a motion
    in a large world.
    """
    if v == 0 or duration <= 0:
        return None
    u = np.array([math.cos(pose.heading), math.sin(pose.heading)]) * math.copysign(1.0, v)
    reach = abs(v) * duration
    corners = np.ascontiguousarray(_corners(pose, body))
    verts = np.ascontiguousarray(np.vstack((segs[:, :2], segs[:, 2:])))
    kernels = sweep_kernels()
    if kernels is not None:
        dist = float(kernels[0](corners, float(u[0]), float(u[1]), segs, verts))
    else:
        d1 = _ray_hits(corners, u, segs).min(initial=math.inf)
        edges = np.hstack((corners, np.roll(corners, -1, axis=0)))
        d2 = _ray_hits(verts, -u, edges).min(initial=math.inf)
        dist = float(min(d1, d2))
    return None if dist > reach else dist / abs(v)
