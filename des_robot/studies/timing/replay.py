"""A checker's worst case, replayed in the simulator: the witness schedule as a SimPy run.

Item 4b of timed verification (docs/verify.md): the zone checker's ``sup{obs.done}: r``
on the centralized pipeline comes with a witness schedule; :func:`replay_worst_case` runs
the study's simulation on that schedule and measures the reaction the simulator gives, so
that the proof and the simulator are held to each other from both sides (no simulated
reaction above the sup, and the sup reached by a run of the simulator).

**Fixing the figures.** The network's spans must be points for its schedule to be one run:
the sonar's firing time ``t_m = 2 y_max / v_s`` is rounded up to a whole unit by setting the
speed of sound (62.39 ms becomes 63 ms on the LABMATE); every other figure must already be
whole (refused by name otherwise). The network then has one choice left per run, the
instants: the controller's first pass (``begins``) and the onset.

**The run.** The study's scenario in an open world of its own: the robot at rest at the
origin, facing +x, with a plank across the axis of the forward logical sensor's
transducer nearest the heading, inside that transducer's cone and, where the ring's cones do
not overlap, outside its neighbours'. The controller's first pass starts at the witness's instant
(``centralized(begin=...)``); the robot starts at its first navigation command; the plank's
distance is set so that the close onset (as the study computes it,
:func:`.runner.reactions`) falls at the witness's onset plus ``lag``. The network is built
for that transducer's firing group. No sonar noise (the network has none).

**Ties.** The witness's instants lie on the edges of its zone: a pass may begin exactly at
an echo, or the onset exactly at a firing's start, and the network takes simultaneous steps
in either order. A run resolves each tie one way, so the replay tries a few sub-millisecond
offsets of the controller's first pass (``shifts``) and keeps the longest reaction; each is
still a schedule of the network, so none may exceed the sup.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import shapely

from des_robot.analysis.timed import zones
from des_robot.analysis.timed.pipeline import pipeline_network
from des_robot.analysis.timed.query import parse_query
from des_robot.geometry import World
from des_robot.geometry.kinematics import Pose
from des_robot.geometry.robot import ring_for
from des_robot.geometry.world import Obstacle
from des_robot.studies.timing.models import centralized
from des_robot.studies.timing.onsets import Path as RunPath
from des_robot.studies.timing.runner import (
    RunSpec,
    ahead,
    build,
    close_threshold,
    load_study,
    reactions,
    sensor_bands,
    study_defaults,
)
from des_robot.studies.timing.sensing import firing_order
from des_robot.studies.timing.timed import figures, span, witness_timing

__all__ = ["Replay", "replay_worst_case"]

SHIFTS = (0.0, -0.0002, 0.0002)
"""Offsets (s) of the controller's first pass tried against ties (see the module)."""
_THICK = 0.02
"""The plank's thickness (m)."""


@dataclass(frozen=True)
class Replay:
    """A worst case proved and replayed: the sup, the witness's instants, the runs."""

    sup: Fraction
    """The zone checker's supremum of the reaction latency (units, ms by default)."""
    attained: bool
    begin: float
    """The witness's first pass of the controller (s)."""
    onset: float
    """The witness's onset (s)."""
    t_m: float
    """The firing time the replay runs with (s, whole units)."""
    group: int
    """The firing group of the transducer that sees the plank."""
    cycles: int
    """The ring cycles the network's onset waited for (the robot comes from afar)."""
    runs: list[dict[str, Any]] = field(default_factory=list)
    """Per offset tried: ``shift``, ``onset`` (the run's, s), ``latency`` (s, None if the
    run answered no onset)."""

    @property
    def latency(self) -> float | None:
        """The longest reaction of the runs (s)."""
        found = [r["latency"] for r in self.runs if r["latency"] is not None]
        return max(found) if found else None


def _transducer(model: Any, schedule_groups: Any) -> tuple[int, int, str]:
    """The forward logical sensor's transducer nearest the heading, its group, the sensor."""
    sensor = next(iter(ahead(model).values()))
    ring = ring_for(model)
    looks = model.sensors[sensor].sensors
    j = min(looks, key=lambda k: abs(math.remainder(float(ring.angles[k]), math.tau)))
    group = next(g for g, members in enumerate(schedule_groups) if j in members)
    return j, group, sensor


def _half_width(model: Any, j: int, distance: float) -> float:
    """Half the length of a plank across transducer ``j``'s axis that only ``j`` sees.

    Its ends stay a degree clear of the nearest other cone (seen from ``j``'s mount, the
    robot at rest, the mounts' offsets neglected); ``ValueError`` if ``j``'s axis lies in
    another cone (no obstacle is seen by one transducer alone).
    """
    ring = ring_for(model)
    a = ring.angles
    gaps = [abs(math.remainder(float(a[k] - a[j]), math.tau)) for k in range(ring.n) if k != j]
    half = min(gaps) - ring.theta - math.radians(1.0) if gaps else math.pi / 4
    if half <= 0:
        raise ValueError(f"the ring's cones overlap (half-angle {math.degrees(ring.theta):.1f} "
                         f"deg, transducers {math.degrees(min(gaps)):.1f} deg apart): no "
                         f"obstacle is seen by one transducer alone, which the network's worst "
                         f"case assumes")
    return distance * math.tan(min(half, math.radians(60.0)))


def _world(model: Any, j: int, distance: float | None, half: float) -> World:
    """Open floor, and a plank across transducer ``j``'s axis at ``distance`` from it.

    ``half``: the plank's half-length. ``distance`` ``None``: no plank (where the robot is at
    the onset, with nothing in sight).
    """
    ring = ring_for(model)
    apex = ring.apexes(Pose(0.0, 0.0, 0.0))[0][j]
    span = 4 * ring.y_max + 10.0
    if distance is None:
        return World("replay", shapely.box(-span, -span, span, span))
    a = float(ring.angles[j])
    u = (math.cos(a), math.sin(a))
    v = (-u[1], u[0])
    near = (float(apex[0]) + distance * u[0], float(apex[1]) + distance * u[1])
    far = (near[0] + _THICK * u[0], near[1] + _THICK * u[1])
    corners = [(p[0] + sign * half * v[0], p[1] + sign * half * v[1])
               for p, sign in ((near, 1), (near, -1), (far, -1), (far, 1))]
    plank = Obstacle("plank", shapely.Polygon(corners))
    reach = max(abs(c) for xy in corners for c in xy)
    return World("replay", shapely.box(-span, -span, span + reach, span + reach), [plank])


def _far_level(model: Any, sensor: str) -> float:
    """The reading above which the forward sensor's interpretation is far, whatever before."""
    bands = sensor_bands(model, sensor)
    return bands.bands[0].high + bands.hysteresis


def replay_worst_case(scenario: str | Path, *, sensors: int | None = None,
                      io: str | None = None, processors: int = 1,
                      lag: float = 1e-4, shifts: tuple[float, ...] = SHIFTS,
                      max_states: int = 400_000) -> Replay:
    """Prove the centralized pipeline's worst case and replay its witness in the simulator.

    Parameters
    ----------
    scenario : str or Path
        A timing study's scenario file (its model, costs and ``centralized`` scheme).
    sensors, io, processors : optional
        The grid point (default: the model's ring, the study's I/O, one processor).
    lag : float
        How long after the witness's onset the run's onset is placed (s): the witness's
        onset may coincide with a firing that must miss it.
    shifts : tuple of float
        Offsets of the controller's first pass tried against ties (s).
    max_states : int
        For the checker.

    Raises
    ------
    ValueError
        If the study has no built-in ``centralized`` scheme, a figure is not whole in
        milliseconds (the network's spans would not be points), the witness has no first
        pass of the controller, or the robot cannot come from afar before the onset.
    """
    study = load_study(scenario)
    scheme = study.schemes.get("centralized")
    if scheme is None or scheme.bound != "centralized":
        raise ValueError(f"{scenario}: the replay needs the study's 'centralized' scheme")
    ring_n, _ = study_defaults(study)
    robot = study.model.robot
    if robot is None or robot.drive is None:
        raise ValueError(f"{scenario}: the replay needs the robot's drive")
    n = ring_n if sensors is None else sensors
    spec = RunSpec(str(scenario), "centralized", n, processors, study.scenario.seed, 1.0, io=io)
    sim, _, model, _, _, costs = build(spec)
    y_max = ring_for(model).y_max
    t_m = math.ceil(sim.timing.t_m(y_max) * 1e3 - 1e-9) / 1e3
    spec = dataclasses.replace(spec, timing=(("v_s", 2 * y_max / t_m),))
    sim, _, model, _, _, costs = build(spec)
    timing = sim.timing
    j, group, sensor = _transducer(model, sim.schedule.groups)
    _half_width(model, j, 1.0)  # the cones must not overlap
    fig = figures("centralized", n, timing, costs, y_max=y_max)
    wide = [name for name in ("firing", "message", "window", "select", "execute", "first")
            if getattr(fig, name).lo != getattr(fig, name).hi]
    wide += [f"{name}[0]" for name in ("reads", "works")
             if getattr(fig, name)[0].lo != getattr(fig, name)[0].hi]
    if wide:
        raise ValueError(f"{scenario}: the replay needs whole milliseconds; {wide} are not")
    speed = robot.drive.speed
    threshold = close_threshold(model, sensor)
    far_level = _far_level(model, sensor)
    # the robot drives along +x: the range along j's axis closes cos(a) as fast
    closing = math.cos(float(ring_for(model).angles[j]))
    if fig.serial:  # the pass reads j at its place in the firing order, not the earliest
        place = firing_order(range(n), sim.schedule.groups).index(j) + 1
        fig = dataclasses.replace(fig, first=span(place * costs.read, place * costs.read, 1e-3))
    for cycles in (4, 8, 16):
        net = pipeline_network("centralized", dataclasses.replace(fig, cycles=cycles),
                               group=group)
        answer = zones.check(net, parse_query(net, "sup{obs.done}: r"),
                             max_states=max_states)
        if answer.value is None:
            raise ValueError(f"{scenario}: the checker gave no finite worst case ({answer})")
        w = witness_timing(answer)
        begin = w["begins"].get("central")
        if begin is None:
            raise ValueError(f"{scenario}: the witness has no first pass of the controller")
        target = w["onset"] + lag
        # where the robot is at the onset, driving with nothing in sight
        sim, *_ = build(spec, world=_world(model, j, None, 0.0), start=(0.0, 0.0, 0.0),
                        noise=False, clients=[centralized(costs, begin=begin)])
        sim.run(target)
        travelled = RunPath(sim.trace.records).pose(target).x * closing
        if threshold + travelled > far_level + 0.01:
            break
    else:
        raise ValueError(f"{scenario}: the robot does not come from beyond {far_level} m "
                         f"before the witness's onset")
    out = Replay(answer.value, answer.attained, begin, w["onset"], t_m, group, cycles)
    reaction_s = float(answer.value) * 1e-3
    for shift in shifts:
        distance = threshold + travelled
        run: dict[str, Any] = {"shift": shift, "onset": None, "latency": None}
        for _ in range(6):
            world = _world(model, j, distance, _half_width(model, j, distance))
            sim, _, _, _, sch, _ = build(
                spec, world=world, start=(0.0, 0.0, 0.0), noise=False,
                clients=[centralized(costs, begin=max(0.0, begin + shift))])
            sim.run(target + 1.5 * reaction_s + 0.2)
            onsets, reaction = reactions(sim.trace.records, model, world, sch, first=True)
            if not onsets:
                break
            run["onset"] = onsets[0].t
            error = target - onsets[0].t
            if abs(error) < 2e-5:
                run["latency"] = reaction.get("max")
                break
            distance += speed * closing * error
        out.runs.append(run)
    return out
