"""When an obstacle enters the close band ahead of the robot, from the trace and the world.

The robot's exact path follows from the ``motion`` records (piecewise closed form, see
:func:`des_robot.geometry.pose_at`) and its automaton state from the ``state`` records. While
the state is one Table 1 reacts in (FORWARD, BACKWARD), the logical sensor facing the
direction of travel (LS-FRWD forwards, LS-BKWD backwards) is *close* when the true cone
distance of one of its transducers, as the sonar model would read it at that instant, is
below the close-entry threshold (:func:`~des_robot.studies.timing.sensing.close_entry`). Table 1
answers a close reading ahead with a command whatever the other sides read, so each such
onset demands a reaction. Distances are sampled every ``dt`` seconds and each change of the
condition is located by bisection.
"""

from __future__ import annotations

import bisect
import dataclasses
import itertools
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from des_robot.geometry import Motion, Pose, SonarRing, World, pose_at
from des_robot.trace.metrics import Onset
from des_robot.trace.records import initial_state

__all__ = ["Onset", "Path", "close_onsets"]

_CHUNK = 256  # poses per vectorised call (a fixed size keeps the ring's row cache small)


class Path:
    """The robot's pose and state at any instant of a run, from its trace records."""

    def __init__(self, records: Sequence[Mapping[str, Any]]) -> None:
        moves = [r for r in records if r["kind"] == "motion"]
        if not moves:
            raise ValueError("the trace has no motion records to rebuild the path from")
        self._mt = [float(r["t"]) for r in moves]
        self._poses = [Pose(r["x"], r["y"], r["heading"]) for r in moves]
        self._motions = [Motion(v=r["v"], w=r["w"]) for r in moves]
        states = [r for r in records if r["kind"] == "state"]
        self._st = [float(r["t"]) for r in states]
        self._states = [str(r["to"]) for r in states]
        self._initial = initial_state(records) or ""
        self.changes = sorted(set(self._mt) | set(self._st))
        """Every instant at which the motion or the state changes."""

    def pose(self, t: float) -> Pose:
        """The exact pose at ``t`` (after every record at ``t``)."""
        i = max(0, bisect.bisect_right(self._mt, t) - 1)
        return pose_at(self._poses[i], self._motions[i], t - self._mt[i])

    def state(self, t: float) -> str:
        """The controller's state at ``t`` (after every record at ``t``)."""
        i = bisect.bisect_right(self._st, t) - 1
        return self._states[i] if i >= 0 else self._initial


def _short_ring(ring: SonarRing, threshold: float) -> SonarRing:
    """The same ring listening only a little beyond the threshold (far fewer segments)."""
    reach = max(threshold + 0.25, ring.y_min + 0.25)
    return ring if reach >= ring.y_max else dataclasses.replace(ring, y_max=reach)


def close_onsets(records: Sequence[Mapping[str, Any]], world: World, ring: SonarRing,
                 ahead: Mapping[str, Sequence[int]], threshold: float, *, horizon: float,
                 dt: float = 0.01, tolerance: float = 1e-5) -> list[Onset]:
    """Every onset of the close condition ahead in a run.

    Parameters
    ----------
    records : sequence of dict
        The run's trace records.
    world : World
        The world it ran in.
    ring : SonarRing
        The run's sonar ring (the model's, see ``des_robot.runtime.system.ring_for``).
    ahead : mapping
        State -> the transducers that face the direction of travel in it.
    threshold : float
        Close-entry distance (m).
    horizon : float
        End of the run (s).
    dt, tolerance : float
        Sampling step, and the precision (s) of each located change.

    Returns
    -------
    list of Onset
    """
    path = Path(records)
    short = _short_ring(ring, threshold)
    samples = _sample_times(path, horizon, dt)
    close = _close_at(path, world, short, ahead, threshold, samples)

    def cond(t: float) -> bool:
        return bool(_close_at(path, world, short, ahead, threshold, np.array([t]))[0])

    onsets: list[Onset] = []
    start: tuple[float, str] | None = None
    for k in range(len(samples)):
        if bool(close[k]) == (start is not None):
            continue
        t = float(samples[k]) if k == 0 else _edge(cond, float(samples[k - 1]),
                                                    float(samples[k]), tolerance)
        if start is None:
            start = (t, path.state(t))
        else:
            onsets.append(Onset(round(start[0], 9), round(t, 9), start[1]))
            start = None
    if start is not None:
        onsets.append(Onset(round(start[0], 9), None, start[1]))
    return onsets


def _sample_times(path: Path, horizon: float, dt: float) -> np.ndarray:
    """Every ``dt`` from each change on, plus the changes themselves, up to the horizon."""
    edges = [t for t in path.changes if t < horizon] + [horizon]
    parts = [np.arange(a, b, dt) for a, b in itertools.pairwise(edges) if b > a]
    if not parts:
        return np.array([0.0])
    return np.unique(np.concatenate(parts))


def _close_at(path: Path, world: World, ring: SonarRing, ahead: Mapping[str, Sequence[int]],
              threshold: float, times: np.ndarray) -> np.ndarray:
    """Whether the condition holds at each of ``times`` (vectorised over the samples)."""
    out = np.zeros(len(times), dtype=bool)
    by_group: dict[tuple[int, ...], list[int]] = {}
    for k, t in enumerate(times):
        group = ahead.get(path.state(float(t)))
        if group is not None:
            by_group.setdefault(tuple(group), []).append(k)
    for group, ks in by_group.items():
        for lo in range(0, len(ks), _CHUNK):
            chunk = ks[lo:lo + _CHUNK]
            poses = [path.pose(float(times[k])) for k in chunk]
            poses += [poses[-1]] * (_CHUNK - len(poses)) if len(chunk) > 1 else []
            ranges = ring.ranges_batch(world, [(p, group) for p in poses])
            for k, r in zip(chunk, ranges, strict=False):
                out[k] = float(np.min(r)) < threshold
    return out


def _edge(cond: Callable[[float], bool], a: float, b: float, tol: float) -> float:
    """The instant in ``(a, b]`` where ``cond`` changes from its value at ``a``."""
    at_a = cond(a)
    while b - a > tol:
        m = 0.5 * (a + b)
        if cond(m) == at_a:
            a = m
        else:
            b = m
    return b
