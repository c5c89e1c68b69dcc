"""The compiled sonar kernels (imported only where Numba is installed; see :mod:`.cone_jit`).

Module-level functions, so that Numba's on-disk cache finds them again in the next process
(functions made inside another function are compiled afresh every time).
"""

from __future__ import annotations

import math
from typing import Any

import numba

__all__ = ["nearest", "noise_into", "ranges_min"]

_jit = numba.njit(cache=True, nogil=True)


@_jit
def wedge(poses: Any, k: int, angle: float, mount: float, bearing: float, theta: float
          ) -> tuple[float, float, float, float, float, float]:  # pragma: no cover
    """Apex and the inward normals of the two edge rays: inside is n.(X - A) >= 0.

    The apex is ``mount`` from the robot's centre at ``bearing`` from its heading (a radial
    transducer's bearing is its axis ``angle``: the same sum, so the same bits).
    """
    a = poses[k, 2] + angle
    b = poses[k, 2] + bearing
    ap, am = a + theta, a - theta
    return (poses[k, 0] + mount * math.cos(b), poses[k, 1] + mount * math.sin(b),
            math.sin(ap), -math.cos(ap), -math.sin(am), math.cos(am))


@_jit
def pair(ax: float, ay: float, n1x: float, n1y: float, n2x: float, n2y: float,
         segments: Any, j: int) -> tuple[float, float]:  # pragma: no cover
    """Squared distance and parameter of segment j's closest point in the wedge."""
    x1, y1 = segments[j, 0], segments[j, 1]
    px, py = x1 - ax, y1 - ay
    dx, dy = segments[j, 2] - x1, segments[j, 3] - y1
    num1, nd1 = n1x * px + n1y * py, n1x * dx + n1y * dy
    num2, nd2 = n2x * px + n2y * py, n2x * dx + n2y * dy
    # n.(X - A) at the two ends: both ends outside one edge's half-plane is a miss (most
    # pairs), found without a division
    if (num1 < 0.0 and num1 + nd1 < 0.0) or (num2 < 0.0 and num2 + nd2 < 0.0):
        return math.inf, 0.0
    lo, hi = 0.0, 1.0
    if nd1 > 0.0:
        lo = max(lo, -num1 / nd1)
    elif nd1 < 0.0:
        hi = min(hi, -num1 / nd1)
    if nd2 > 0.0:
        lo = max(lo, -num2 / nd2)
    elif nd2 < 0.0:
        hi = min(hi, -num2 / nd2)
    if lo > hi:
        return math.inf, 0.0  # the segment misses the wedge
    t = min(max(-(px * dx + py * dy) / (dx * dx + dy * dy), lo), hi)
    qx, qy = px + t * dx, py + t * dy
    return qx * qx + qy * qy, t


@_jit
def ranges_min(poses: Any, pose_of: Any, angle_of: Any, mount_of: Any, bearing_of: Any,
               theta: float, segments: Any, idx: Any, y_min: float, y_max: float,
               slot_of: Any, out: Any) -> None:  # pragma: no cover - compiled; tested
    for c in range(pose_of.shape[0]):
        ax, ay, n1x, n1y, n2x, n2y = wedge(poses, pose_of[c], angle_of[c], mount_of[c],
                                           bearing_of[c], theta)
        best = math.inf
        for jj in range(idx.shape[0]):
            d2 = pair(ax, ay, n1x, n1y, n2x, n2y, segments, idx[jj])[0]
            if d2 < best:
                best = d2
        d = math.sqrt(best)
        out[slot_of[c]] = y_min if d < y_min else (y_max if d > y_max else d)


@_jit
def nearest(poses: Any, pose_of: Any, angle_of: Any, mount_of: Any, bearing_of: Any,
            theta: float, segments: Any, idx: Any, d2_out: Any, local_out: Any,
            t_out: Any) -> None:  # pragma: no cover - compiled; tested through callers
    for c in range(pose_of.shape[0]):
        ax, ay, n1x, n1y, n2x, n2y = wedge(poses, pose_of[c], angle_of[c], mount_of[c],
                                           bearing_of[c], theta)
        best, at, tt = math.inf, 0, 0.0
        for jj in range(idx.shape[0]):
            d2, t = pair(ax, ay, n1x, n1y, n2x, n2y, segments, idx[jj])
            if d2 < best:
                best, at, tt = d2, jj, t
        d2_out[c], local_out[c], t_out[c] = best, at, tt


@_jit
def noise_into(ideal: Any, pose_of: Any, transducer: Any, draws: Any, codes: Any, params: Any,
               y_min: float, y_max: float, out: Any) -> None:  # pragma: no cover - compiled
    """Apply elementwise noise models to clipped readings and write them clipped into ``out``.

    Cone ``c`` read ``ideal[c]`` at firing ``pose_of[c]`` with transducer ``transducer[c]``;
    model ``m`` (``codes[m]``, ``params[m]``) uses the number ``draws[firing, m, transducer]``
    that the model drew for that transducer (code 0, ``cone_jit.NOISE_GAUSSIAN``, is the
    Gaussian, any other the dropout). The arithmetic is the reference models' own
    (:mod:`des_robot.geometry.sonar.noise`), operation for operation, so the readings agree
    to the bit: ``r + (k * r) * z`` for the Gaussian, ``y_max`` where ``u < p`` for the dropout,
    then the clip. Cones in order: a later cone overwrites an earlier one's slot.
    """
    for c in range(ideal.shape[0]):
        r = ideal[c]
        f, i = pose_of[c], transducer[c]
        for m in range(codes.shape[0]):
            x = draws[f, m, i]
            if codes[m] == 0:  # cone_jit.NOISE_GAUSSIAN (the kernel's check holds them equal)
                r = r + params[m] * r * x
            elif x < params[m]:
                r = y_max
        out[i] = y_min if r < y_min else (y_max if r > y_max else r)
