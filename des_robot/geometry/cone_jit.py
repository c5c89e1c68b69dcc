"""The sonar readings' hot path compiled with Numba, and the switch between it and numpy.

:func:`des_robot.geometry.cone._kernel_min` evaluates every (cone, segment) pair with about
twenty numpy operations; for one firing cycle of the LABMATE ring (24 cones against the ~50
segments of the lab) each operation costs more in numpy's per-call overhead than in
arithmetic. Here the same geometry runs as one compiled loop: per cone, the apex and edge
normals are built from the pose, each segment is clipped to the wedge by Liang-Barsky against
the two edge half-planes, and the squared distance is minimised over the clipped interval at
the clamped vertex of the convex quadratic (the derivation is in :mod:`des_robot.geometry.cone`).
The arithmetic is plain IEEE double (no ``fastmath``), in the world frame with differences
taken directly, so it agrees with the numpy kernel and the shapely reference to rounding
(about 1e-13 m; tested).

Numba is imported the first time readings are computed, not with :mod:`des_robot`; the
compiled function is cached on disk next to this file (or in Numba's user-wide cache where
that is not writable), so only the first run on a machine pays the compilation (about a
second). Set the environment variable ``DES_ROBOT_JIT=0`` to use the numpy kernel instead,
or run where Numba is not installed: :func:`backend` says which one is in use. On first use
both kernels are checked on a tiny case; if that fails (Numba installed but unable to
compile, say), a ``RuntimeWarning`` says why and the numpy kernel is used.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["backend", "compiled"]

_STATE: dict[str, Any] = {}


def _build() -> tuple[Callable[..., None], Callable[..., None]] | None:
    if os.environ.get("DES_ROBOT_JIT", "1").strip().lower() in ("0", "no", "off", "false"):
        return None
    try:
        import numba
    except ImportError:
        return None
    import math

    jit = numba.njit(cache=True, nogil=True)

    @jit
    def wedge(poses: Any, k: int, angle: float, mount: float, theta: float
              ) -> tuple[float, float, float, float, float, float]:  # pragma: no cover
        """Apex and the inward normals of the two edge rays: inside is n.(X - A) >= 0."""
        a = poses[k, 2] + angle
        ap, am = a + theta, a - theta
        return (poses[k, 0] + mount * math.cos(a), poses[k, 1] + mount * math.sin(a),
                math.sin(ap), -math.cos(ap), -math.sin(am), math.cos(am))

    @jit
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

    @jit
    def ranges_min(poses: Any, pose_of: Any, angle_of: Any, mount: float, theta: float,
                   segments: Any, idx: Any, y_min: float, y_max: float,
                   out: Any) -> None:  # pragma: no cover - compiled; tested through callers
        for c in range(pose_of.shape[0]):
            ax, ay, n1x, n1y, n2x, n2y = wedge(poses, pose_of[c], angle_of[c], mount, theta)
            best = math.inf
            for jj in range(idx.shape[0]):
                d2 = pair(ax, ay, n1x, n1y, n2x, n2y, segments, idx[jj])[0]
                if d2 < best:
                    best = d2
            d = math.sqrt(best)
            out[c] = y_min if d < y_min else (y_max if d > y_max else d)

    @jit
    def nearest(poses: Any, pose_of: Any, angle_of: Any, mount: float, theta: float,
                segments: Any, idx: Any, d2_out: Any, local_out: Any,
                t_out: Any) -> None:  # pragma: no cover - compiled; tested through callers
        for c in range(pose_of.shape[0]):
            ax, ay, n1x, n1y, n2x, n2y = wedge(poses, pose_of[c], angle_of[c], mount, theta)
            best, at, tt = math.inf, 0, 0.0
            for jj in range(idx.shape[0]):
                d2, t = pair(ax, ay, n1x, n1y, n2x, n2y, segments, idx[jj])
                if d2 < best:
                    best, at, tt = d2, jj, t
            d2_out[c], local_out[c], t_out[c] = best, at, tt

    return ranges_min, nearest


def _checked(kernels: tuple[Callable[..., None], Callable[..., None]]
             ) -> tuple[Callable[..., None], Callable[..., None]] | None:
    """Compile (or load) both kernels now on a tiny case and check their answer.

    A machine where Numba imports but cannot compile gets the numpy kernel and one warning,
    not a failure in the middle of a run.
    """
    import numpy as np

    ranges_min, nearest = kernels
    poses = np.zeros((1, 3))
    cone = np.zeros(1, np.intp)
    axis = np.zeros(1)
    wall = np.array([[2.0, -1.0, 2.0, 1.0]])  # 2 m straight ahead, across the axis
    seg = np.zeros(1, np.intp)
    out, d2, local, t = np.empty(1), np.empty(1), np.empty(1, np.intp), np.empty(1)
    try:
        ranges_min(poses, cone, axis, 0.0, 0.2, wall, seg, 0.1, 10.0, out)
        nearest(poses, cone, axis, 0.0, 0.2, wall, seg, d2, local, t)
    except Exception as exc:
        warnings.warn(f"des-robot: the compiled sonar kernel is unavailable "
                      f"({type(exc).__name__}: {exc}); using the numpy kernel",
                      RuntimeWarning, stacklevel=3)
        return None
    if not (out[0] == 2.0 and d2[0] == 4.0 and local[0] == 0 and t[0] == 0.5):
        warnings.warn("des-robot: the compiled sonar kernel gave a wrong answer on its check; "
                      "using the numpy kernel", RuntimeWarning, stacklevel=3)
        return None
    return kernels


def compiled() -> tuple[Callable[..., None], Callable[..., None]] | None:
    """The compiled kernels ``(ranges_min, nearest)``, or ``None`` to use the numpy kernel.

    Both treat cone ``c`` as the transducer at angle ``angle_of[c]`` (from the heading) on a
    ring of radius ``mount``, robot at ``poses[pose_of[c]]`` (x, y, heading), against the rows
    ``idx`` of ``segments``. ``ranges_min`` fills ``out[c]`` with the reading clipped to
    ``[y_min, y_max]``; ``nearest`` fills the squared distance (``inf`` if no segment meets
    the cone), the position in ``idx`` of the segment attaining it (0 if none) and the
    parameter of the closest point along that segment.
    """
    if "kernels" not in _STATE:
        kernels = _build()
        _STATE["kernels"] = None if kernels is None else _checked(kernels)
    return _STATE["kernels"]


def backend() -> str:
    """``"numba"`` or ``"numpy"``: which kernel computes the sonar readings in this process.

    Examples
    --------
    >>> backend() in ("numba", "numpy")
    True
    """
    return "numpy" if compiled() is None else "numba"
