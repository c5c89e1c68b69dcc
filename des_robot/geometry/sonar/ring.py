"""The sonar ring: transducer layout, the cone model of each beam and vectorised scans.

By default (the LABMATE's ring) each transducer sits on a circle of radius ``mount_radius``
round the robot's centre and points radially outward; transducer ``i`` is at angle
``first_angle + 2 pi i / n`` from the heading, so with the default ``first_angle = 0`` index 0
points forward and the numbering runs counter-clockwise (index 6 of 24 points left, 12
backward, 18 right). A ring declared with ``mounts`` has each transducer where its
``(x, y, heading)`` in the robot's frame puts it: the cone's apex is the mount point and its
axis the heading (a fan on a rectangle's front face, say).

Following the paper's simplified beam pattern (Section 4, Figure 4), a transducer returns the
distance ``y`` from its apex to the closest obstacle or wall point inside its cone, the 2-D wedge
of half-angle ``theta`` round its axis. The reading is clipped: nothing within ``y_max`` gives
``y_max`` (no echo) and anything closer than ``y_min`` gives ``y_min`` (the blind zone). Apexes are
assumed to lie in free space (the robot does not overlap an obstacle).

:meth:`SonarRing.ranges` is the vectorised hot path (:mod:`des_robot.geometry.sonar.cone`);
:meth:`SonarRing.ranges_reference` computes the same readings with plain shapely.
Firing order and timing are in :mod:`des_robot.geometry.sonar.firing`, noise models in
:mod:`des_robot.geometry.sonar.noise`.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from des_robot.geometry.kinematics import Pose
from des_robot.geometry.sonar import reference
from des_robot.geometry.sonar.cone import _cone_rows, _kernel, _kernel_min, _table
from des_robot.geometry.sonar.cone_jit import compiled, noise_kernel, world_arrays
from des_robot.geometry.world import World

__all__ = ["Scan", "SonarRing"]

_F = NDArray[np.float64]


@dataclass(frozen=True)
class Scan:
    """One full scan of the ring: readings and, per transducer, what produced them."""

    ranges: _F
    """Clipped readings (m), shape (n,)."""
    distances: _F
    """Unclipped distance to the closest point in the cone (m), ``inf`` if none, shape (n,)."""
    segments: NDArray[np.intp]
    """Index into :attr:`World.segments` of the segment hit, -1 if none, shape (n,)."""
    points: _F
    """Closest point hit, ``nan`` if none, shape (n, 2)."""
    incidence: _F
    """Angle (rad) between the ray to the hit point and the surface normal, ``nan`` if none."""


_BOUNDS: weakref.WeakKeyDictionary[World, tuple[float, float, float, float]] = (
    weakref.WeakKeyDictionary())


def _bounds(world: World) -> tuple[float, float, float, float]:
    """The world's bounds, cached (shapely computes them on every access)."""
    hit = _BOUNDS.get(world)
    if hit is None:
        hit = _BOUNDS[world] = world.bounds
    return hit


_NO_CULL = 256
"""Worlds of at most this many segments skip the tree query on the compiled path."""

_NEAR_CELL = 1.0
"""Boxes asked of :func:`_near_cached` are grown to whole cells of this side (m)."""
_NEAR_CACHE: weakref.WeakKeyDictionary[World, dict[tuple[int, int, int, int],
                                                   NDArray[np.intp]]] = (
    weakref.WeakKeyDictionary())


def _near_cached(world: World, box: tuple[float, float, float, float]) -> NDArray[np.intp]:
    """The segments whose bounding boxes meet ``box`` grown to whole cells (a superset).

    Robots move a little between firings, so the grown boxes repeat and the tree is asked
    once per cell box; the superset changes no reading (every segment it adds is one the
    kernel would reach anyway, or one farther than the box the caller relies on).
    """
    q = _NEAR_CELL
    key = (math.floor(box[0] / q), math.floor(box[1] / q), math.ceil(box[2] / q),
           math.ceil(box[3] / q))
    cache = _NEAR_CACHE.get(world)
    if cache is None:
        cache = _NEAR_CACHE[world] = {}
    hit = cache.get(key)
    if hit is None:
        if len(cache) >= 1 << 14:
            cache.clear()
        hit = cache[key] = np.ascontiguousarray(world.segments_near(
            (key[0] * q, key[1] * q, key[2] * q, key[3] * q)))
    return hit


_NEAR_FIRST = _NO_CULL
"""Worlds of more segments look at the segments near the robot first (``_near_first``)."""
_NEAR_BOX = 4.5
"""Half side (m) of the box of near segments in ``_near_first``."""


class _Cones(NamedTuple):
    """The cones of a list of firings, for the compiled kernel (see ``SonarRing._cones``)."""

    pose_of: NDArray[np.intp]
    """Per cone, the firing (pose) it belongs to."""
    angle_of: _F
    """Per cone, its transducer's axis angle from the heading (rad)."""
    mount_of: _F
    """Per cone, its apex's distance from the robot's centre (m)."""
    bearing_of: _F
    """Per cone, its apex's bearing from the heading (rad; the axis, for a radial ring)."""
    bounds: list[tuple[int, int]]
    """Per firing, its slice of a flat output."""
    flat: NDArray[np.intp]
    """Per cone, its position in a flat output (``0 .. cones - 1``)."""
    transducer: NDArray[np.intp]
    """Per cone, its transducer."""


def _compiled_inputs(world: World, idx: NDArray[np.intp]) -> tuple[_F, NDArray[np.intp]]:
    """The world's segments and the rows ``idx`` as the compiled kernels take them."""
    arrays = world_arrays(world)
    return arrays.segments, (arrays.all_segments if idx is world.all_segments else idx)


def _groups(firings: Sequence[tuple[Pose, Sequence[int]]]) -> list[tuple[int, ...]]:
    """Each firing's transducers as a tuple of ints (the cache key of its cones)."""
    return [g if type(g) is tuple else tuple(int(i) for i in g) for _, g in firings]


def _transform(cx: float, cy: float, heading: float) -> list[list[float]]:
    """The 5 x 5 map of :func:`_to_robot` for a centre ``(cx, cy)`` relative to the origin."""
    c, s = math.cos(heading), math.sin(heading)
    return [[c, s, -(c * cx + s * cy), 0.0, 0.0],
            [-s, c, s * cx - c * cy, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0, 0.0],
            [-2.0 * cx, -2.0 * cy, cx * cx + cy * cy, 1.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 1.0]]


def _to_robot(pose: Pose, origin: _F) -> _F:
    """Map robot-frame kernel rows to the world (table) frame.

    A point p in the robot frame is R^T (P - c), and |p|^2 = |P|^2 - 2 c.P + |c|^2, all linear
    in the table's columns.
    """
    c, s = math.cos(pose.heading), math.sin(pose.heading)
    cx, cy = pose.x - origin[0], pose.y - origin[1]
    return np.array([
        [c, s, -(c * cx + s * cy), 0.0, 0.0],
        [-s, c, s * cx - c * cy, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0],
        [-2.0 * cx, -2.0 * cy, cx * cx + cy * cy, 1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0],
    ])


@dataclass(frozen=True)
class SonarRing:
    """A ring of ``n`` sonar transducers with the cone model (see the module docstring).

    Parameters
    ----------
    n : int
        Number of transducers (24 on the LABMATE).
    theta : float
        Cone half-angle in radians, strictly between 0 and 90 degrees (11 degrees in the paper).
    y_min, y_max : float
        Shortest and longest measurable distances (m), ``0 <= y_min < y_max``.
    mount_radius : float
        Distance of each transducer from the robot's centre (m), >= 0.
    first_angle : float
        Angle of transducer 0 from the heading (rad).
    axes : sequence of float, optional
        Every transducer's axis from the heading (rad), for a ring that is not evenly
        spaced (``first_angle`` is then ignored).
    mounts : sequence of (x, y, heading), optional
        Every transducer's pose in the robot's frame (m, m, rad), for transducers that are
        not on one circle or not radial. The headings are the axes (``axes``, if given too,
        must equal them), and ``mount_radius`` becomes the farthest mount's distance from
        the centre (the bound of every reach box).

    Raises
    ------
    ValueError
        If a parameter is out of range; the message names the limit.

    Examples
    --------
    >>> ring = SonarRing()
    >>> ring.n, round(ring.theta_deg, 6), round(math.degrees(ring.angles[6]), 6)
    (24, 11.0, 90.0)
    >>> fan = SonarRing(n=2, mounts=((0.4, 0.1, 0.3), (0.4, -0.1, -0.3)))
    >>> round(fan.mount_radius, 4), fan.apexes(Pose(1.0, 0.0))[0].round(3).tolist()
    (0.4123, [[1.4, 0.1], [1.4, -0.1]])
    """

    n: int = 24
    """Number of transducers."""
    theta: float = math.radians(11.0)
    """Cone half-angle (rad)."""
    y_min: float = 0.15
    """Shortest measurable distance (m); closer readings are clipped up to it."""
    y_max: float = 10.7
    """Longest measurable distance (m); no echo within it reads ``y_max``."""
    mount_radius: float = 0.38
    """Distance of the transducers from the robot's centre (m)."""
    first_angle: float = 0.0
    """Angle of transducer 0 relative to the heading (rad)."""
    axes: tuple[float, ...] | None = None
    """Every transducer's axis (rad) when not evenly spaced, else ``None``."""
    mounts: tuple[tuple[float, float, float], ...] | None = None
    """Every transducer's ``(x, y, heading)`` in the robot's frame, or ``None`` (radial)."""
    _robot_rows: _F = field(init=False, repr=False, compare=False)
    _mount_of: _F = field(init=False, repr=False, compare=False)
    _bearing_of: _F = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.n, bool) or not isinstance(self.n, int):
            raise TypeError(f"SonarRing.n must be an int, got {type(self.n).__name__}")
        if self.n < 1:
            raise ValueError(f"SonarRing.n must be >= 1, got {self.n}")
        if not 0 < self.theta < math.pi / 2:
            raise ValueError(f"SonarRing.theta must be in (0, 90) degrees, got "
                             f"{math.degrees(self.theta):g} degrees ({self.theta!r} rad)")
        if not 0 <= self.y_min < self.y_max < math.inf:
            raise ValueError(f"SonarRing needs 0 <= y_min < y_max < inf, got "
                             f"y_min={self.y_min!r}, y_max={self.y_max!r}")
        if not 0 <= self.mount_radius < math.inf:
            raise ValueError(f"SonarRing.mount_radius must be >= 0, got {self.mount_radius!r}")
        if self.mounts is not None:
            self._set_mounts()
        if self.axes is not None:
            axes = tuple(float(a) for a in self.axes)
            if len(axes) != self.n or not all(math.isfinite(a) for a in axes):
                raise ValueError(f"SonarRing.axes must be {self.n} finite angles, got "
                                 f"{self.axes!r}")
            object.__setattr__(self, "axes", axes)
        a = self.angles
        if self.mounts is None:
            apex = self.mount_radius * np.column_stack((np.cos(a), np.sin(a)))
            mount_of, bearing_of = np.full(self.n, float(self.mount_radius)), a
        else:
            apex = np.array([(x, y) for x, y, _ in self.mounts], dtype=float)
            mount_of = np.hypot(apex[:, 0], apex[:, 1])
            bearing_of = np.arctan2(apex[:, 1], apex[:, 0])
        object.__setattr__(self, "_mount_of", np.ascontiguousarray(mount_of))
        object.__setattr__(self, "_bearing_of", np.ascontiguousarray(bearing_of))
        # Cone rows for the robot at the origin with heading 0, mapped to each pose in _nearest.
        object.__setattr__(self, "_robot_rows", _cone_rows(apex, a, self.theta))

    def _set_mounts(self) -> None:
        """Check ``mounts``; make the headings the axes and the farthest mount the radius."""
        m = self.mounts
        ok = m is not None and not isinstance(m, str | bytes) and len(m) == self.n and all(
            len(p) == 3 and all(isinstance(v, int | float) and not isinstance(v, bool)
                                and math.isfinite(v) for v in p) for p in m)
        if not ok:
            raise ValueError(f"SonarRing.mounts must be {self.n} (x, y, heading) triples of "
                             f"finite numbers, got {m!r}")
        clean = tuple((float(x), float(y), float(h)) for x, y, h in m)  # type: ignore[union-attr]
        heads = tuple(h for _, _, h in clean)
        if self.axes is not None and tuple(float(a) for a in self.axes) != heads:
            raise ValueError(f"SonarRing.axes {self.axes!r} differ from the mounts' headings "
                             f"{heads!r}")
        object.__setattr__(self, "mounts", clean)
        object.__setattr__(self, "axes", heads)
        object.__setattr__(self, "mount_radius",
                           max(math.hypot(x, y) for x, y, _ in clean))

    @property
    def radial(self) -> bool:
        """Whether every transducer sits on the mount circle pointing outward (no ``mounts``)."""
        return self.mounts is None

    @property
    def theta_deg(self) -> float:
        """Cone half-angle in degrees."""
        return math.degrees(self.theta)

    @property
    def angles(self) -> _F:
        """Axis angle of each transducer relative to the heading (rad), shape (n,)."""
        if self.axes is not None:
            return np.array(self.axes, dtype=float)
        return self.first_angle + 2 * math.pi * np.arange(self.n) / self.n

    def apexes(self, pose: Pose) -> tuple[_F, _F]:
        """Return the transducer positions (n, 2) and world axis angles (n,) at ``pose``."""
        a = pose.heading + self.angles
        b = pose.heading + self._bearing_of
        xy = np.column_stack((pose.x + self._mount_of * np.cos(b),
                              pose.y + self._mount_of * np.sin(b)))
        return xy, a

    def clip(self, distances: _F) -> _F:
        """Clip distances to ``[y_min, y_max]`` (``inf``, no echo, becomes ``y_max``)."""
        return np.clip(distances, self.y_min, self.y_max)

    def ranges(self, world: World, pose: Pose, indices: Sequence[int] | None = None) -> _F:
        """Return the clipped readings (m) of all transducers at ``pose``, shape (n,).

        With ``indices``, only those transducers are computed (a firing group), in that order.

        The STRtree is queried once for the segments near the disc of radius
        ``y_max + mount_radius`` round the centre (by its bounding box); every (transducer,
        segment) pair is then treated at once (see :func:`~des_robot.geometry.cone_distances`),
        with no Python loop over either.

        Examples
        --------
        >>> import shapely
        >>> room = World("room", shapely.box(-5.0, -5.0, 2.0, 5.0))
        >>> SonarRing(n=4).ranges(room, Pose(0.0, 0.0)).round(3).tolist()
        [1.62, 4.62, 4.62, 4.62]
        """
        if compiled() is not None:
            group = range(self.n) if indices is None else indices
            return self.ranges_batch(world, [(pose, group)])[0]
        d2, _, _, _ = self._nearest(world, pose, indices)
        return self.clip(np.sqrt(np.maximum(d2, 0.0)))

    def _rows_for(self, indices: Sequence[int] | None) -> tuple[_F, int]:
        """The kernel rows of a subset of transducers (cached per subset)."""
        if indices is None:
            return self._robot_rows, self.n
        key = tuple(int(i) for i in indices)
        cache = self.__dict__.setdefault("_subset_rows", {})
        if key not in cache:
            idx = np.asarray(key, dtype=np.intp)
            if len(idx) and (idx.min() < 0 or idx.max() >= self.n):
                raise ValueError(f"transducer indices must be in 0..{self.n - 1}, got {key}")
            n = self.n
            cache[key] = self._robot_rows[np.concatenate((idx, n + idx, 2 * n + idx))]
        return cache[key], len(key)

    def ranges_reference(self, world: World, pose: Pose) -> _F:
        """Return the same readings as :meth:`ranges`, computed one cone at a time with shapely.

        See :func:`des_robot.geometry.sonar.reference.ranges_reference`.
        """
        return reference.ranges_reference(world, pose, self)

    def scan(self, world: World, pose: Pose) -> Scan:
        """Return a full :class:`Scan`: readings plus the segment, point and incidence of each hit.

        Examples
        --------
        >>> import shapely
        >>> room = World("room", shapely.box(-5.0, -5.0, 2.0, 5.0))
        >>> s = SonarRing().scan(room, Pose(0.0, 0.0))
        >>> round(float(s.ranges[0]), 6), int(s.segments[0]), float(s.incidence[0])
        (1.62, 0, 0.0)
        """
        d2, local, t, idx = self._nearest(world, pose)
        dist = np.sqrt(np.maximum(d2, 0.0))
        hit = np.isfinite(dist)
        seg = np.where(hit, idx[local] if len(idx) else -1, -1)
        rows = world.segments[np.where(hit, seg, 0)] if len(world.segments) else np.zeros((0, 4))
        d = rows[:, 2:] - rows[:, :2]
        points = np.where(hit[:, None], rows[:, :2] + t[:, None] * d, np.nan)
        ray = points - self.apexes(pose)[0]
        cross = np.abs(d[:, 0] * ray[:, 1] - d[:, 1] * ray[:, 0])
        norm = np.hypot(d[:, 0], d[:, 1]) * np.hypot(ray[:, 0], ray[:, 1])
        with np.errstate(invalid="ignore", divide="ignore"):
            cos_inc = np.where(norm > 0, cross / np.where(norm > 0, norm, 1.0), 1.0)
        incidence = np.where(hit, np.arccos(np.clip(cos_inc, 0.0, 1.0)), np.nan)
        return Scan(self.clip(dist), dist, seg, points, incidence)

    def _segments_for(self, world: World, pose: Pose) -> NDArray[np.intp]:
        reach = self.y_max + self.mount_radius
        box = (pose.x - reach, pose.y - reach, pose.x + reach, pose.y + reach)
        wx0, wy0, wx1, wy1 = _bounds(world)
        if box[0] <= wx0 and box[1] <= wy0 and box[2] >= wx1 and box[3] >= wy1:
            return world.all_segments  # the disc's box covers the world: skip the tree
        return world.segments_near(box)

    def _nearest(
        self, world: World, pose: Pose, indices: Sequence[int] | None = None
    ) -> tuple[_F, NDArray[np.intp], _F, NDArray[np.intp]]:
        rows, n = self._rows_for(indices)
        idx = self._segments_for(world, pose)
        if len(idx) == 0:
            return np.full(n, np.inf), np.zeros(n, np.intp), np.zeros(n), idx
        kernels = compiled()
        if kernels is not None:
            group = tuple(range(self.n)) if indices is None else tuple(int(i) for i in indices)
            cones = self._cones((group,))
            d2, local, t = np.empty(n), np.empty(n, np.intp), np.empty(n)
            segments, sub = _compiled_inputs(world, idx)
            kernels[1](np.array([(pose.x, pose.y, pose.heading)]), cones.pose_of,
                       cones.angle_of, cones.mount_of, cones.bearing_of, self.theta, segments,
                       sub, d2, local, t)
            return d2, local, t, idx
        origin, table = _table(world)
        d2, seg, t = _kernel(rows @ _to_robot(pose, origin), table[idx], n)
        return d2, seg, t, idx

    def ranges_batch(self, world: World, firings: Sequence[tuple[Pose, Sequence[int]]]
                     ) -> list[_F]:
        """Readings of several firings (each a pose and a group of transducers) in one pass.

        Equivalent to ``[ranges(world, pose, group) for pose, group in firings]``, with one
        kernel call for all of them and the pose transforms built as one array.
        """
        if not firings:
            return []
        groups = _groups(firings)
        kernels = compiled()
        if kernels is not None:
            return self._ranges_batch_compiled(kernels[0], world, firings, groups)
        origin, table = _table(world)
        sizes = [len(g) for g in groups]
        key = tuple(groups)
        cache = self.__dict__.setdefault("_batch_rows", {})
        stacked = cache.get(key)
        if stacked is None:
            if len(set(sizes)) != 1:  # ragged groups: stack them one by one
                stacked = [self._rows_for(g)[0] for g in groups]
            else:
                stacked = np.stack([self._rows_for(g)[0] for g in groups])  # (K, 3m, 5)
            cache[key] = stacked
        poses = [p for p, _ in firings]
        k = len(poses)
        ox, oy = float(origin[0]), float(origin[1])
        # a handful of poses: building the transforms in plain floats beats array arithmetic
        t = np.array([_transform(p.x - ox, p.y - oy, p.heading) for p in poses])
        total = sum(sizes)
        if isinstance(stacked, np.ndarray):
            m = sizes[0]
            mapped = np.matmul(stacked, t).reshape(k, 3, m, 5).transpose(1, 0, 2, 3)
        else:
            mapped_parts = [(r @ t[i]).reshape(3, sizes[i], 5) for i, r in enumerate(stacked)]
            mapped = np.concatenate(mapped_parts, axis=1)
        rows = mapped.reshape(3 * total, 5)
        idx = self._segments_for_many(world, poses)
        if len(idx) == 0:
            return [np.full(n, self.y_max) for n in sizes]
        d2 = _kernel_min(rows, table if idx is world.all_segments else table[idx], total)
        flat = self.clip(np.sqrt(np.maximum(d2, 0.0)))
        out, at = [], 0
        for n in sizes:
            out.append(flat[at:at + n])
            at += n
        return out

    def _ranges_batch_compiled(self, kernel: Any, world: World,
                               firings: Sequence[tuple[Pose, Sequence[int]]],
                               groups: list[tuple[int, ...]]) -> list[_F]:
        """:meth:`ranges_batch` through the compiled kernel (:mod:`.cone_jit`)."""
        cones = self._cones(tuple(groups))
        out = np.empty(len(cones.flat))
        self._compiled_into(kernel, world, firings, cones, cones.flat, out)
        return [out[a:b] for a, b in cones.bounds]

    def read_into(self, world: World, firings: Sequence[tuple[Pose, Sequence[int]]],
                  out: _F) -> None:
        """Write each firing's readings into ``out`` at its transducers, in order.

        The same as ``out[list(group)] = values`` for each firing of :meth:`ranges_batch`
        (a later firing of a transducer overwrites an earlier one), without the
        intermediate arrays: the sonar bus's hot path. ``out`` is a float array of length
        :attr:`n`.
        """
        kernels = compiled()
        if kernels is None or not firings:
            for (_, group), values in zip(firings, self.ranges_batch(world, firings),
                                          strict=True):
                out[list(group)] = values
            return
        cones = self._cones(tuple(_groups(firings)))
        self._compiled_into(kernels[0], world, firings, cones, cones.transducer, out)

    def read_noisy_into(self, world: World, firings: Sequence[tuple[Pose, Sequence[int]]],
                        draws: _F, codes: NDArray[np.intp], params: _F, out: _F) -> None:
        """:meth:`read_into` with elementwise noise applied in the compiled kernel.

        ``draws[f, m]`` are the ``n`` numbers noise model ``m`` drew for firing ``f``; the
        models are coded ``codes`` with parameters ``params`` (see
        :class:`des_robot.geometry.sonar.noise.FusedNoise`, which builds all three). Only
        where :func:`~des_robot.geometry.sonar.cone_jit.noise_kernel` is available.

        Raises
        ------
        RuntimeError
            If the compiled kernels are not available in this process.
        """
        kernels, noise = compiled(), noise_kernel()
        if kernels is None or noise is None:
            raise RuntimeError("read_noisy_into needs the compiled kernels (cone_jit)")
        if not firings:
            return
        cones = self._cones(tuple(_groups(firings)))
        ideal = np.empty(len(cones.flat))
        self._compiled_into(kernels[0], world, firings, cones, cones.flat, ideal)
        noise(ideal, cones.pose_of, cones.transducer, draws, codes, params, self.y_min,
              self.y_max, out)

    def _compiled_into(self, kernel: Any, world: World,
                       firings: Sequence[tuple[Pose, Sequence[int]]], cones: _Cones,
                       slots: NDArray[np.intp], out: _F) -> None:
        xyh = np.array([(p.x, p.y, p.heading) for p, _ in firings])
        if len(world.segments) <= _NO_CULL:
            # a segment beyond the reach box is farther than y_max from every apex, so its
            # reading clips to y_max anyway: below this size the kernel's division-free miss
            # is cheaper than querying the tree, and the readings are the same
            idx = world.all_segments
        elif len(world.segments) > _NEAR_FIRST and len(set(slots.tolist())) == len(slots):
            self._near_first(kernel, world, firings, xyh, cones, slots, out)
            return
        else:
            idx = self._segments_for_many(world, [p for p, _ in firings])
        segments, idx = _compiled_inputs(world, idx)
        kernel(xyh, cones.pose_of, cones.angle_of, cones.mount_of, cones.bearing_of,
               self.theta, segments, idx, self.y_min, self.y_max, slots, out)

    def _near_first(self, kernel: Any, world: World,
                    firings: Sequence[tuple[Pose, Sequence[int]]], xyh: _F, cones: _Cones,
                    slots: NDArray[np.intp], out: _F) -> None:
        """Readings in a large world: the segments near the robot first, the rest if need be.

        A segment whose bounding box misses the box ``near`` round every firing's centre is
        farther than ``near - mount_radius`` from every apex, so a reading shorter than
        that, found among the near segments, is exact; only the cones reading farther are
        computed again against every segment within ``y_max`` (a room's walls hide most of a
        tiled world, and most readings are short).
        """
        # the firings' centres as plain floats: min and max of a handful of them without
        # numpy's per-call cost (the same numbers: a minimum is exact)
        xs = [p.x for p, _ in firings]
        ys = [p.y for p, _ in firings]
        x0, y0, x1, y1 = min(xs), min(ys), max(xs), max(ys)
        near = _NEAR_BOX
        box = (x0 - near, y0 - near, x1 + near, y1 + near)
        segments = world_arrays(world).segments
        kernel(xyh, cones.pose_of, cones.angle_of, cones.mount_of, cones.bearing_of,
               self.theta, segments, _near_cached(world, box), self.y_min, self.y_max, slots,
               out)
        again = np.flatnonzero(out[slots] >= near - self.mount_radius)
        if len(again) == 0:
            return
        reach = self.y_max + self.mount_radius
        idx = _near_cached(world, (x0 - reach, y0 - reach, x1 + reach, y1 + reach))
        kernel(xyh, np.ascontiguousarray(cones.pose_of[again]),
               np.ascontiguousarray(cones.angle_of[again]),
               np.ascontiguousarray(cones.mount_of[again]),
               np.ascontiguousarray(cones.bearing_of[again]), self.theta,
               segments, idx, self.y_min, self.y_max, np.ascontiguousarray(slots[again]), out)

    def lower_into(self, segments: _F, pose: Pose, group: Sequence[int], out: _F) -> None:
        """Lower ``out`` at the transducers of ``group`` to what they read of ``segments``.

        ``segments`` (m, 4) are more walls seen from ``pose`` on top of what ``out`` already
        holds (a fleet's other robots, their outlines at the firing's instant): each reading
        becomes the smaller of the two, which is the reading of the union (clipping is
        monotone).
        """
        if len(segments) == 0:
            return
        grp = group if type(group) is tuple else tuple(int(i) for i in group)
        segs = np.ascontiguousarray(segments, dtype=float)
        kernels = compiled()
        if kernels is not None:
            cones = self._cones((grp,))
            tmp = np.empty(len(grp))
            kernels[0](np.array([(pose.x, pose.y, pose.heading)]), cones.pose_of,
                       cones.angle_of, cones.mount_of, cones.bearing_of, self.theta, segs,
                       np.arange(len(segs), dtype=np.intp), self.y_min, self.y_max,
                       cones.flat, tmp)
        else:
            from des_robot.geometry.sonar.cone import cone_distances

            apex, axis = self.apexes(pose)
            sel = list(grp)
            d, _, _ = cone_distances(apex[sel], axis[sel], self.theta, segs)
            tmp = self.clip(d)
        sel = list(grp)
        out[sel] = np.minimum(out[sel], tmp)

    def _cones(self, groups: tuple[tuple[int, ...], ...]) -> _Cones:
        """The :class:`_Cones` of firings of these groups (cached per list of groups)."""
        cache = self.__dict__.setdefault("_compiled_cones", {})
        cones = cache.get(groups)
        if cones is None:
            for g in groups:
                self._rows_for(g)  # validates the indices
            flat = np.array([i for g in groups for i in g], dtype=np.intp)
            sizes = [len(g) for g in groups]
            pose_of = np.repeat(np.arange(len(groups), dtype=np.intp), sizes)
            ends = np.cumsum(sizes).tolist()
            bounds = list(zip([0, *ends[:-1]], ends, strict=True))
            cones = cache[groups] = _Cones(pose_of, np.ascontiguousarray(self.angles[flat]),
                                           np.ascontiguousarray(self._mount_of[flat]),
                                           np.ascontiguousarray(self._bearing_of[flat]),
                                           bounds, np.arange(len(flat), dtype=np.intp), flat)
        return cones

    def _segments_for_many(self, world: World, poses: Sequence[Pose]) -> NDArray[np.intp]:
        reach = self.y_max + self.mount_radius
        xs = [p.x for p in poses]
        ys = [p.y for p in poses]
        box = (min(xs) - reach, min(ys) - reach, max(xs) + reach, max(ys) + reach)
        wx0, wy0, wx1, wy1 = _bounds(world)
        if box[0] <= wx0 and box[1] <= wy0 and box[2] >= wx1 and box[3] >= wy1:
            return world.all_segments
        return world.segments_near(box)
