"""The sonar readings' hot path compiled with Numba, and the switch between it and numpy.

:func:`des_robot.geometry.sonar.cone._kernel_min` evaluates every (cone, segment) pair with about
twenty numpy operations; for one firing cycle of the LABMATE ring (24 cones against the ~50
segments of the lab) each operation costs more in numpy's per-call overhead than in
arithmetic. Here the same geometry runs as one compiled loop: per cone, the apex and edge
normals are built from the pose, each segment is clipped to the wedge by Liang-Barsky against
the two edge half-planes, and the squared distance is minimised over the clipped interval at
the clamped vertex of the convex quadratic (the derivation is in
:mod:`des_robot.geometry.sonar.cone`).
The arithmetic is plain IEEE double (no ``fastmath``), in the world frame with differences
taken directly, so it agrees with the numpy kernel and the shapely reference to rounding
(about 1e-14 m; tested).

Numba is imported the first time readings are computed, not with :mod:`des_robot`; the
kernels (in :mod:`des_robot.geometry.sonar._cone_numba`) are cached on disk beside their module (or
in Numba's user-wide cache where that is not writable), so only the first run on a machine
pays the compilation (about a second); later processes load them in about half a second,
importing numba included. Set the environment variable ``DES_ROBOT_JIT=0`` to use the numpy
kernel instead, or run where Numba is not installed: :func:`backend` says which one is in
use. On first use both kernels are checked on a tiny case; if that fails (Numba installed but
unable to compile, say), a ``RuntimeWarning`` says why and the numpy kernel is used.
"""

from __future__ import annotations

import os
import warnings
import weakref
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from des_robot.geometry.world import World

__all__ = ["NOISE_DROPOUT", "NOISE_GAUSSIAN", "WorldArrays", "backend", "compiled",
           "noise_kernel", "sweep_kernels", "switched_off", "world_arrays"]

_STATE: dict[str, Any] = {}

NOISE_GAUSSIAN = 0
"""Code of :class:`~des_robot.geometry.sonar.noise.ProportionalGaussian` in the noise kernel."""
NOISE_DROPOUT = 1
"""Code of :class:`~des_robot.geometry.sonar.noise.Dropout` in the noise kernel."""


class WorldArrays(NamedTuple):
    """A world's arrays as the kernels take them: writable, C-contiguous copies.

    Numba checks a read-only array's type on a slow path (~8 us a call against ~0.7 us), and
    :class:`~des_robot.geometry.world.World` keeps its arrays read-only.
    """

    segments: NDArray[np.float64]
    """Copy of :attr:`World.segments`, shape (m, 4)."""
    all_segments: NDArray[np.intp]
    """Copy of :attr:`World.all_segments` (``0 .. m - 1``)."""
    vertices: NDArray[np.float64]
    """The distinct segment start points (every wall and obstacle vertex), shape (k, 2)."""


_ARRAYS: weakref.WeakKeyDictionary[World, WorldArrays] = weakref.WeakKeyDictionary()


def world_arrays(world: World) -> WorldArrays:
    """The :class:`WorldArrays` of ``world`` (made once per world, held weakly)."""
    hit = _ARRAYS.get(world)
    if hit is None:
        hit = _ARRAYS[world] = WorldArrays(
            world.segments.copy(), world.all_segments.copy(),
            np.ascontiguousarray(np.unique(world.segments[:, :2], axis=0)))
    return hit


def switched_off() -> bool:
    """Whether ``DES_ROBOT_JIT`` asks for the numpy kernel (``0``, ``no``, ``off``, ``false``)."""
    return os.environ.get("DES_ROBOT_JIT", "1").strip().lower() in ("0", "no", "off", "false")


def _build() -> tuple[Callable[..., None], Callable[..., None]] | None:
    if switched_off():
        return None
    try:
        from des_robot.geometry.sonar import _cone_numba
    except ImportError:
        return None
    return _cone_numba.ranges_min, _cone_numba.nearest


def _checked(kernels: tuple[Callable[..., None], Callable[..., None]]
             ) -> tuple[Callable[..., None], Callable[..., None]] | None:
    """Compile (or load) both kernels now on a tiny case and check their answer.

    A machine where Numba imports but cannot compile gets the numpy kernel and one warning,
    not a failure in the middle of a run.
    """
    ranges_min, nearest = kernels
    poses = np.zeros((1, 3))
    cone = np.zeros(1, np.intp)
    axis = np.zeros(1)
    wall = np.array([[2.0, -1.0, 2.0, 1.0]])  # 2 m straight ahead, across the axis
    seg = np.zeros(1, np.intp)
    out, d2, local, t = np.empty(1), np.empty(1), np.empty(1, np.intp), np.empty(1)
    try:
        ranges_min(poses, cone, axis, axis, axis, 0.2, wall, seg, 0.1, 10.0, cone, out)
        nearest(poses, cone, axis, axis, axis, 0.2, wall, seg, d2, local, t)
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

    Both treat cone ``c`` as the transducer whose axis is ``angle_of[c]`` from the heading and
    whose apex is ``mount_of[c]`` from the robot's centre at ``bearing_of[c]`` from the
    heading (a radial transducer's bearing is its axis), robot at ``poses[pose_of[c]]``
    (x, y, heading), against the rows
    ``idx`` of ``segments``. ``ranges_min`` fills ``out[slot_of[c]]`` with the reading clipped
    to ``[y_min, y_max]`` (cones in order, so a later cone overwrites an earlier one's slot);
    ``nearest`` fills the squared distance (``inf`` if no segment meets the cone), the
    position in ``idx`` of the segment attaining it (0 if none) and the parameter of the
    closest point along that segment.
    """
    if "kernels" not in _STATE:
        kernels = _build()
        _STATE["kernels"] = None if kernels is None else _checked(kernels)
    return _STATE["kernels"]


def sweep_kernels() -> tuple[Callable[..., float], Callable[..., float]] | None:
    """The compiled contact kernels ``(translation_min, clearance)``, or ``None``.

    Offered only where :func:`compiled` is (the same switch) and checked on a tiny case on
    first use, as those are (a failure warns and leaves the numpy code in use):
    ``translation_min(corners, ux, uy, segments, vertices)`` is the shortest ray of
    :func:`des_robot.geometry.sweep.translation_contact`, ``clearance(x, y, segments)`` the
    distance of :func:`des_robot.geometry.sweep.point_clearance`.
    """
    if "sweep" not in _STATE:
        kernels = None
        if compiled() is not None:
            from des_robot.geometry import _sweep_numba as k

            kernels = _checked_sweep((k.translation_min, k.clearance))
        _STATE["sweep"] = kernels
    return _STATE["sweep"]


def _checked_sweep(kernels: tuple[Callable[..., float], Callable[..., float]]
                   ) -> tuple[Callable[..., float], Callable[..., float]] | None:
    """Compile (or load) the contact kernels on a unit square facing a wall 2 m ahead."""
    translation_min, clearance = kernels
    square = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    wall = np.array([[2.0, -1.0, 2.0, 1.0]])
    try:
        answers = (translation_min(square, 1.0, 0.0, wall, wall[:, :2].copy()),
                   clearance(0.0, 0.0, wall))
    except Exception as exc:
        warnings.warn(f"des-robot: the compiled contact kernels are unavailable "
                      f"({type(exc).__name__}: {exc}); using the numpy code",
                      RuntimeWarning, stacklevel=3)
        return None
    if answers != (1.5, 2.0):
        warnings.warn("des-robot: the compiled contact kernels gave a wrong answer on their "
                      "check; using the numpy code", RuntimeWarning, stacklevel=3)
        return None
    return kernels


def noise_kernel() -> Callable[..., None] | None:
    """The compiled noise kernel ``noise_into``, or ``None`` (apply the models with numpy).

    Offered only where :func:`compiled` is (the same switch) and checked on a tiny case on
    first use (a failure warns and leaves the models' own numpy code in use):
    ``noise_into(ideal, pose_of, transducer, draws, codes, params, y_min, y_max, out)`` applies
    the elementwise models coded ``codes`` (:data:`NOISE_GAUSSIAN`, :data:`NOISE_DROPOUT`)
    with parameters ``params`` to the clipped readings ``ideal`` of the cones, using the
    numbers ``draws[firing, model, transducer]`` the models drew, and writes each reading,
    clipped, into ``out[transducer[c]]`` (see :class:`des_robot.geometry.sonar.noise.FusedNoise`).
    """
    if compiled() is None:
        return None
    if "noise" not in _STATE:
        from des_robot.geometry.sonar import _cone_numba as k

        _STATE["noise"] = _checked_noise(k.noise_into, (NOISE_GAUSSIAN, NOISE_DROPOUT))
    return _STATE["noise"]


def _checked_noise(kernel: Callable[..., None], codes: tuple[int, int]
                   ) -> Callable[..., None] | None:
    """Compile (or load) the noise kernel on two cones: one perturbed by 10 %, one lost."""
    one = np.zeros(2, np.intp)
    transducer = np.arange(2, dtype=np.intp)
    draws = np.array([[[1.0, -1.0], [0.5, 0.0]]])  # firing 0: Gaussian draws, dropout draws
    out = np.empty(2)
    try:
        kernel(np.array([2.0, 2.0]), one, transducer, draws, np.array(codes, np.intp),
               np.array([0.1, 0.25]), 0.1, 10.0, out)
    except Exception as exc:
        warnings.warn(f"des-robot: the compiled noise kernel is unavailable "
                      f"({type(exc).__name__}: {exc}); using the noise models' numpy code",
                      RuntimeWarning, stacklevel=3)
        return None
    if not (out[0] == 2.0 + 0.1 * 2.0 * 1.0 and out[1] == 10.0):
        warnings.warn("des-robot: the compiled noise kernel gave a wrong answer on its check; "
                      "using the noise models' numpy code", RuntimeWarning, stacklevel=3)
        return None
    return kernel


def backend() -> str:
    """``"numba"`` or ``"numpy"``: which kernel computes the sonar readings in this process.

    Examples
    --------
    >>> backend() in ("numba", "numpy")
    True
    """
    return "numpy" if compiled() is None else "numba"
