"""Experiment 3's clients: a map builder on dumb sensors, a monitor on intelligent sensors.

The paper's Section 5.1 uses the sensors at three levels at once: commanding sensors for
collision avoidance, dumb sensors "to provide feedback information for a general navigator"
and map construction, and intelligent sensors "providing information to a monitoring
process". These two clients are the last two; neither moves the robot.
"""

from __future__ import annotations

from collections.abc import Generator, Mapping, Sequence
from typing import Any

import numpy as np
import simpy

from des_robot.core.model import Model
from des_robot.geometry import FiringSchedule, Pose, SonarRing
from des_robot.runtime.context import Context
from des_robot.runtime.messages import Position
from des_robot.studies.mapping.grid import OccupancyGrid
from des_robot.trace import kinds

__all__ = ["SIDES", "firing_poses", "map_builder", "monitor", "straight_speeds"]

Process = Generator[simpy.Event, Any, None]

SIDES: Mapping[str, str] = {"LS-FRWD": "ahead", "LS-BKWD": "behind", "LS-LEFT": "on the left",
                            "LS-RIGHT": "on the right"}
"""Where each of the paper's logical sensors looks, for the monitor's messages."""

_SIGN = {"forward": 1.0, "backward": -1.0}


def straight_speeds(model: Model) -> dict[str, float]:
    """The sign of the robot's speed in its rest and straight-motion states, from the model.

    The rest state is 0; the state the command bound to ``forward`` (``backward``) leads to
    from rest is +1 (-1): for the LABMATE ``{"IDLE": 0.0, "FORWARD": 1.0, "BACKWARD": -1.0}``.
    """
    rest = model.rest_state
    out = {rest: 0.0}
    if model.robot is None:
        return out
    for action, sign in _SIGN.items():
        cmd = model.robot.command_for(action)
        target = model.automaton.next_state(rest, cmd) if cmd is not None else None
        if target is not None and target != rest:
            out[target] = sign
    return out


def firing_poses(pos: Position, v: float, t_scan: float, schedule: FiringSchedule
                 ) -> list[Pose]:
    """Where the robot was at each group's firing of the scan completed at ``t_scan``.

    ``pos`` is a position taken after the scan while the robot moved straight at ``v``
    (m/s, signed) since before the scan began: each firing pose lies ``v (t - t_fire)``
    behind it along the heading.
    """
    c, s = np.cos(pos.heading), np.sin(pos.heading)
    start = t_scan - schedule.cycle
    out = []
    for k in range(schedule.n_groups):
        back = v * (pos.t - (start + k * schedule.t_m))
        out.append(Pose(pos.x - back * c, pos.y - back * s, pos.heading))
    return out


def map_builder(ctx: Context, grid: OccupancyGrid, *, ring: SonarRing,
                schedule: FiringSchedule, v_r: float, batch: int = 8,
                margin: float = 0.01, speeds: Mapping[str, float] | None = None) -> Process:
    """A general controller that builds ``grid`` from the raw ring (dumb sensors).

    After every scan it asks for the position (with the command the robot binds to
    ``get-position``, through the server like any command) and works out where each firing
    group was, from the robot's straight motion (its speed ``v_r`` and the broadcast
    state). Scans taken while the robot turned, or while a command changed its motion, are
    skipped: their poses are not known well enough. Each used scan is a ``map_scan`` trace
    record (firing poses and ranges), and every ``batch`` scans are integrated into the
    grid. ``speeds`` maps the rest and straight-motion states to the sign of the speed
    (default: from the model's motion states, ``ctx.motions``; :func:`straight_speeds`).
    """
    query = ctx.bound("get-position")
    pending: list[tuple[list[Pose], np.ndarray]] = []
    groups = [tuple(int(i) for i in g) for g in schedule.groups]
    ctx.trace.emit(ctx.env.now, kinds.MAP_START, client=ctx.name, **grid.settings())
    while True:
        yield ctx.next_scan()
        t_scan = ctx.env.now
        ranges = ctx.ring()
        quiet_since = t_scan - schedule.cycle - margin
        state = ctx.state
        sign = _sign(ctx, state, speeds)
        if sign is None or _changed(ctx, quiet_since):
            continue
        pos: Position | None = yield from ctx.ask(query)
        if pos is None or ctx.state != state or _changed(ctx, quiet_since):
            continue
        # integrate exactly what the trace keeps (poses to 1e-9, ranges to the mm), so that
        # the map rebuilt from the trace is this very map
        poses = [Pose(*(round(v, 9) for v in (p.x, p.y, p.heading)))
                 for p in firing_poses(pos, sign * v_r, t_scan, schedule)]
        ranges = np.round(ranges, 3)
        ctx.trace.emit(ctx.env.now, kinds.MAP_SCAN, scan=t_scan,
                       poses=[[p.x, p.y, p.heading] for p in poses], ranges=ranges.tolist())
        pending.append((poses, ranges))
        if len(pending) >= batch:
            integrate(grid, ring, groups, pending)
            pending = []


def _sign(ctx: Context, state: str, speeds: Mapping[str, float] | None) -> float | None:
    """The sign of the speed in ``state``: given, or the model's; ``None`` when not straight."""
    if speeds is not None:
        return speeds.get(state)
    if state == ctx.rest:
        return 0.0
    return _SIGN.get(ctx.motions.get(state, ""))


def _changed(ctx: Context, since: float) -> bool:
    """Whether any other client's command (or the robot's DONE/BUMP) was broadcast since."""
    return any(t >= since for sender, t in ctx.heard.items() if sender != ctx.name)


def integrate(grid: OccupancyGrid, ring: SonarRing, groups: Sequence[Sequence[int]],
              scans: Sequence[tuple[Sequence[Pose], np.ndarray]]) -> None:
    """Add scans (one pose per firing group, and the ring's ranges) to ``grid``."""
    apexes, axes, ys = [], [], []
    for poses, ranges in scans:
        for pose, group in zip(poses, groups, strict=True):
            xy, a = ring.apexes(pose)
            idx = list(group)
            apexes.append(xy[idx])
            axes.append(a[idx])
            ys.append(np.asarray(ranges, float)[idx])
    if apexes:
        grid.integrate(np.vstack(apexes), np.concatenate(axes), np.concatenate(ys),
                       y_max=ring.y_max)


def monitor(ctx: Context, *, sensors: Mapping[str, str] = SIDES) -> Process:
    """A monitoring process that listens to intelligent sensors only and never commands.

    After every scan it takes each logical sensor's event (close/far through T, with the
    interpretation's hysteresis) and, when it changes, writes a ``monitor`` trace record
    such as "obstacle close on the left" (the paper's example output device is a speaker).
    """
    close = ctx.close_label
    last: dict[str, str] = {}
    while True:
        yield ctx.next_scan()
        for name, where in sensors.items():
            event = ctx.event(name)
            was = last.get(name)
            if event != was and (was is not None or event == close):
                text = (f"obstacle close {where}" if event == close else
                        f"clear {where} again")
                ctx.trace.emit(ctx.env.now, kinds.MONITOR, client=ctx.name, sensor=name,
                               event=event, was=was, message=text)
            last[name] = event
