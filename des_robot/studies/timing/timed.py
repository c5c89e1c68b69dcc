"""The timing study's reaction pipeline as a timed network, with figures from a run's Timing.

:func:`reaction_network` turns the figures ``reaction_bound`` reads (a ``Timing``, the
``SensorCosts``, the ring's ``y_max``, the logical sensors) into whole units of ``unit``
seconds and builds the network of
:func:`des_robot.analysis.timed.pipeline.pipeline_network`, so that a checker's
``sup{obs.done}: r`` is the worst reaction latency of the pipeline, from a close onset seen
by group G's transducer to the broadcast of the avoiding command: the quantity of
:func:`~des_robot.studies.timing.bound.reaction_bound` and of the study's
``onset_to_reaction`` (the server's ``broadcast`` record).

The pure builder lives in the analysis layer and takes plain integers; this adapter is the
one place that knows the runtime's parameters, so that the analysis layer stays free of the
runtime (and the model of the pipeline free of SimPy).

**Rounding, outward.** Every duration d becomes a span ``[floor(d / unit), ceil(d /
unit)]`` (a quotient within 1e-9 of a whole number counts as whole): a step may happen from
the lower end and must by the upper one. The network's runs then include the simulator's,
so the sup it proves is safe; with figures that are whole units (the defaults in ms, but
for t_m = 62.39 ms, which becomes [62, 63]) the spans are points.

**What is modelled.** The ring's firing cycle (groups in turn, each ``t_m``); the onset at
any instant after every client has begun its loop and the first navigation command (the
one that starts the robot) has been broadcast; the reads (one serial link, first come
first served, or parallel), the interpretations and the decisions on a pool of
``Timing.processors`` (first come first served; 0: one each); the passes' fresh-echo rule;
the post of "close" to the decider (one message latency); the messages to and from the
server; the window, the selection, the controller's execution (stop and start for the
avoiding command; the drive's start for the first navigation command, which starts the
robot from rest; the later navigation queries take no time) and the broadcast; the navigator's
queries that keep the server busy; each client beginning its loop at any instant of the
first sonar cycle (every phase between ring and clients).

**What is not modelled.** Sonar noise and geometry: the onset is an instant, and the
obstacle stays close until seen (the bound's assumption). Random decision times: a
distribution is modelled by its support, ``decision=(low, high)``. The other sides'
readings: they never make Table 1 answer (a side reaction before the one ahead is not
modelled), though the decider may be deciding on their news when "close" arrives
(``side_news``). The robot's state: FORWARD throughout (an onset at the change into it,
2c after which the decider hears of the state, is not modelled; nor an earlier avoiding
command awaiting its answer, the ``c`` of the bound's ``max(w + t_d, c)``). Faults, message
loss and jitter, supervisors, the server's ``stale="clear"`` and ``hold`` policies (the
avoiding command outranks every held motion of the study). Exact ties of the simulator's
event order: at one instant, the network takes simultaneous steps in any order.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from des_robot.analysis.timed.model import Network
from des_robot.analysis.timed.pipeline import Figures, Span, pipeline_network
from des_robot.analysis.timed.query import Answer
from des_robot.errors import one_of
from des_robot.geometry.robot import ring_for
from des_robot.runtime.params import Timing
from des_robot.studies.timing.bound import reaction_bound
from des_robot.studies.timing.sensing import SensorCosts

__all__ = ["StudyNetwork", "figures", "reaction_network", "rounded_bound", "span",
           "study_network", "witness_timing"]

_TOL = 1e-9


def span(low: float, high: float, unit: float) -> Span:
    """``[low, high]`` seconds as whole units, rounded outward.

    Examples
    --------
    >>> span(0.005, 0.005, 1e-3), span(0.0624, 0.0624, 1e-3), span(0.02, 0.05, 0.01)
    (Span(lo=5, hi=5), Span(lo=62, hi=63), Span(lo=2, hi=5))
    """
    lo, hi = low / unit, high / unit
    down = round(lo) if abs(lo - round(lo)) <= _TOL * max(1.0, lo) else math.floor(lo)
    up = round(hi) if abs(hi - round(hi)) <= _TOL * max(1.0, hi) else math.ceil(hi)
    return Span(int(down), int(up))


def figures(scheme: str, sensors: int, timing: Timing, costs: SensorCosts, *, y_max: float,
            logical: Sequence[int] | None = None, unit: float = 1e-3,
            decision: tuple[float, float] | None = None) -> Figures:
    """The pipeline's figures in whole units of ``unit`` seconds (see the module).

    Parameters are :func:`reaction_network`'s.

    Examples
    --------
    >>> f = figures("distributed", 24, Timing(processors=1), SensorCosts(), y_max=10.7)
    >>> f.firing, f.reads[0], f.works[0], f.decision, f.processors, f.boot
    (Span(lo=62, hi=63), Span(lo=12, hi=12), Span(lo=18, hi=18), Span(lo=50, hi=50), 1, 252)
    """
    if not (isinstance(unit, (int, float)) and math.isfinite(unit) and unit > 0):
        raise ValueError(f"unit must be a positive number of seconds, got {unit!r}")
    t_m = timing.t_m(y_max)
    td = (timing.decision_time,) * 2 if decision is None else tuple(decision)
    if len(td) != 2 or not 0 <= td[0] <= td[1]:
        raise ValueError(f"decision must be (low, high) seconds with 0 <= low <= high, got "
                         f"{decision!r}")
    firing = span(t_m, t_m, unit)
    groups = int(timing.n_groups)
    common: dict[str, Any] = {
        "firing": firing, "groups": groups,
        "message": span(timing.message_latency, timing.message_latency, unit),
        "window": span(timing.server_window, timing.server_window, unit),
        "select": span(timing.server_latency, timing.server_latency, unit),
        "execute": span(timing.stop_time + timing.start_time,
                     timing.stop_time + timing.start_time, unit),
        "boot": groups * firing.hi, "serial": costs.io == "serial",
        "first": span(costs.read, costs.read, unit),
        "start": span(timing.start_time, timing.start_time, unit),
        "processors": int(timing.processors)}
    if scheme == "centralized":
        work = sensors * costs.interpret
        return Figures(reads=(span(costs.read_span(sensors), costs.read_span(sensors), unit),),
                       works=(span(work + td[0], work + td[1], unit),), **common)
    sizes = list(logical) if logical is not None else [sensors // 4] * 4
    return Figures(reads=tuple(span(costs.read_span(n), costs.read_span(n), unit)
                               for n in sizes),
                   works=tuple(span(n * costs.interpret, n * costs.interpret, unit)
                               for n in sizes),
                   decision=span(td[0], td[1], unit),
                   ahead=max(range(len(sizes)), key=lambda k: (sizes[k], -k)), **common)


def reaction_network(scheme: str, sensors: int, timing: Timing, costs: SensorCosts, *,
                     y_max: float, logical: Sequence[int] | None = None, unit: float = 1e-3,
                     group: int = 0, decision: tuple[float, float] | None = None,
                     ) -> tuple[Network, dict[str, str]]:
    """The reaction pipeline of ``scheme`` as a timed network, and the queries to ask.

    Parameters
    ----------
    scheme : str
        ``"centralized"`` or ``"distributed"``.
    sensors : int
        Transducers in the ring (N).
    timing : Timing
        The run's time constants (``processors`` included), as the resolver derives them.
    costs : SensorCosts
        Read and interpretation times per transducer, and the I/O mode.
    y_max : float
        The sonar's range (m): a firing lasts ``2 y_max / v_s``.
    logical : sequence of int, optional
        The distributed scheme's logical sensors by their transducers (default four of
        N / 4); the one that sees the onset is the largest (the bound's k).
    unit : float
        Seconds per time unit of the network (default milliseconds).
    group : int
        The firing group of the transducer that sees the onset.
    decision : (float, float), optional
        The support of a random decision time (s); default ``timing.decision_time``.

    Returns
    -------
    (Network, dict)
        The network, and queries by name: ``"worst"``, the sup of the reaction latency
        (``r`` at the instant of the avoiding command's broadcast); ``"respond"``, that
        every onset is answered within the analytic bound of the network's figures
        (:func:`rounded_bound`);
        ``"reached"``, that a reaction happens at all.

    Examples
    --------
    >>> net, q = reaction_network("centralized", 24, Timing(), SensorCosts(), y_max=10.7)
    >>> [a.name for a in net.automata], q["worst"], q["respond"]
    (['ring', 'obs', 'server', 'central'], 'sup{obs.done}: r', 'obs.seen --> obs.done within 1034')
    """
    fig = figures(scheme, sensors, timing, costs, y_max=y_max, logical=logical, unit=unit,
                  decision=decision)
    net = pipeline_network(scheme, fig, group=group)
    within = rounded_bound(scheme, sensors, timing, costs, y_max=y_max, logical=logical,
                           unit=unit, decision=decision)
    return net, {"worst": "sup{obs.done}: r", "respond": f"obs.seen --> obs.done within {within}",
                 "reached": "E<> obs.done"}


@dataclass(frozen=True)
class StudyNetwork:
    """The reaction pipeline of one grid point of a timing study, and what it was built from."""

    network: Network
    queries: dict[str, str]
    """As :func:`reaction_network` names them, with ``"bounded"``: the sup at most the
    analytic bound of the network's figures."""
    scheme: str
    """The study's scheme (its clients), whose pipeline shape is ``pipeline``."""
    pipeline: str
    sensors: int
    processors: int
    io: str
    bound: int
    """:func:`rounded_bound` of the figures, in units."""
    unit: float


def study_network(scenario: str | Path, *, scheme: str, sensors: int | None = None,
                  processors: int | None = None, io: str | None = None,
                  unit: float = 1e-3) -> StudyNetwork:
    """The reaction pipeline of a scenario file's timing study, as one of its runs has it.

    The run is built as ``des-robot timing`` builds it (:func:`.runner.build`, the
    resolver's ``Timing`` of the scenario with ``processors``, the study's ``SensorCosts``
    with ``io``, the model's ring with ``sensors`` transducers), and its figures become
    the network of :func:`reaction_network` for the scheme's pipeline shape
    (``Scheme.bound``), with the model's logical sensors and the ring's range.

    Parameters
    ----------
    scenario : str or Path
        A scenario file (its ``costs`` and ``schemes``, or the study's defaults).
    scheme : str
        One of the study's schemes.
    sensors, processors, io : optional
        The grid point; default the model's ring, the scenario's processors, the costs' I/O.
    unit : float
        Seconds per time unit of the network.

    Raises
    ------
    ModelLoadError, ValueError
        What the study cannot use, in one line naming the file or the part (the messages
        of ``des-robot timing``); a scheme with no pipeline shape.
    """
    from des_robot.experiments.scenario import naming
    from des_robot.studies.timing.runner import (
        RunSpec,
        build,
        check_study,
        load_study,
        logical_sizes,
        study_defaults,
    )

    study = load_study(scenario)
    with naming(study.scenario):
        ring_n, cpus = study_defaults(study)
        if scheme not in study.schemes:
            raise ValueError(one_of("scheme", scheme, sorted(study.schemes)))
        pipeline = study.schemes[scheme].bound
        if pipeline is None:
            raise ValueError(f"scheme {scheme!r} declares no pipeline shape (Scheme.bound "
                             f"'centralized' or 'distributed'), so it has no reaction network")
        n = ring_n if sensors is None else sensors
        k = cpus if processors is None else processors
        spec = RunSpec(scenario=str(scenario), scheme=scheme, sensors=n, processors=k,
                       replication=study.scenario.seed, until=study.scenario.until, io=io)
        check_study(spec)
        sim, _, model, _, _, costs = build(spec)
        y_max = ring_for(model).y_max
        logical = logical_sizes(model) if pipeline == "distributed" else None
        net, queries = reaction_network(pipeline, n, sim.timing, costs, y_max=y_max,
                                        logical=logical, unit=unit)
        bound = rounded_bound(pipeline, n, sim.timing, costs, y_max=y_max, logical=logical,
                              unit=unit)
    queries["bounded"] = f"{queries['worst']} <= {bound}"
    return StudyNetwork(net, queries, scheme, pipeline, n, k, costs.io, bound, unit)


def rounded_bound(scheme: str, sensors: int, timing: Timing, costs: SensorCosts, *,
                  y_max: float, logical: Sequence[int] | None = None, unit: float = 1e-3,
                  decision: tuple[float, float] | None = None) -> int:
    """``reaction_bound`` of the network's own figures, in whole units (rounded up).

    Each figure is taken at the upper end of its span (t_m = 62.39 ms as 63), so that the
    bound is comparable with the sup of :func:`reaction_network`'s network, whose
    durations reach those ends: with the LABMATE's figures the network's worst case is up
    to 5 x 0.61 ms above the bound of the exact figures, an artefact of the rounding.

    Examples
    --------
    >>> rounded_bound("centralized", 24, Timing(), SensorCosts(), y_max=10.7)
    1034
    """
    def up(seconds: float) -> float:
        return span(seconds, seconds, unit).hi * unit

    td = timing.decision_time if decision is None else decision[1]
    t = timing.with_(message_latency=up(timing.message_latency),
                     server_window=up(timing.server_window),
                     server_latency=up(timing.server_latency), decision_time=up(td),
                     stop_time=up(timing.stop_time), start_time=up(timing.start_time))
    c = SensorCosts(read=up(costs.read), interpret=up(costs.interpret), io=costs.io)
    y_up = up(timing.t_m(y_max)) * timing.v_s / 2
    bound = reaction_bound(scheme, sensors, t, c, y_max=y_up, logical=logical)
    return span(bound.total, bound.total, unit).hi


def _names(width: int) -> list[str]:
    if width == 4:
        return ["ring", "obs", "server", "central"]
    return ["ring", "obs", "server"] + [f"ls{k}" for k in range(width - 7)] \
        + ["decider", "nav", "board"]


_TIMED = {"first": "read", "read": "read", "work": "interpret", "think_av": "decide",
          "think_nav": "decide", "decide": "decide", "old": "decide", "send": "message",
          "send_av": "message", "send_nav": "message", "hear": "message", "flying": "message"}
"""Locations whose stay is one of the figures a replay fixes, and which figure."""


def _seconds(t: Fraction, unit: float) -> float:
    # rounded so that 57 units of 10 ms read 0.57, not 0.5700000000000001
    return round(float(t) * unit, 12)


def witness_timing(answer: Answer, *, unit: float = 1e-3) -> dict[str, Any]:
    """The concrete figures of a checker's witness schedule, in seconds.

    From the witness of an answer on a :func:`reaction_network` (the schedule reaching the
    supremum of ``"worst"``, say): ``onset`` and ``reaction`` (the avoiding command's
    broadcast) and their difference ``latency``; ``begins``, when each client began its
    loop (its phase against the ring, which fires group 0 at time 0); per automaton the
    stays that are figures of a run (``"read"``, ``"interpret"``, ``"decide"``,
    ``"message"``) as ``(figure, start, length)`` in order; and ``window``, when each of
    the server's windows opened.

    :func:`.replay.replay_worst_case` runs the centralized scheme's witness in the
    simulator: figures that are whole units (every span a point), the central controller's
    ``begins`` through ``centralized(begin=...)``, the onset by an obstacle's distance.
    The distributed clients have no ``begin`` yet, and no run has a firing time that
    varies between the ends of its span.

    Raises
    ------
    ValueError
        If the answer has no witness, or the witness has no onset.
    """
    steps = answer.witness
    if not steps:
        raise ValueError(f"{answer.query.text!r}: the answer has no witness schedule")
    names = _names(len(steps[0].locations))
    out: dict[str, Any] = {"onset": None, "reaction": None, "begins": {}, "window": [],
                           "stays": {n: [] for n in names}}
    since: dict[str, Fraction] = {n: Fraction(0) for n in names}
    before = steps[0].locations
    for step in steps[1:]:
        t = Fraction(step.time)
        sec = _seconds(t, unit)
        for e in step.edges:
            who, _, label = e.partition(": ")
            if who == "obs" and label == "onset":
                out["onset"] = sec
            elif who == "obs" and label == "react":
                out["reaction"] = sec
            elif label.startswith("boot"):
                out["begins"][who] = sec
        for k, (old, new) in enumerate(zip(before, step.locations, strict=True)):
            who = names[k]
            if who == "server" and new == "window" and old != "window":
                out["window"].append(sec)
            if old != new or any(e.startswith(f"{who}: ") for e in step.edges):
                if old in _TIMED and who not in ("ring", "obs", "server"):
                    stays = out["stays"][who]
                    begin, length = _seconds(since[who], unit), _seconds(t - since[who], unit)
                    if old == "read" and stays and stays[-1][0] == "read":
                        # the serial read's first transducer and the rest: one read
                        begin, length = stays[-1][1], round(stays.pop()[2] + length, 12)
                    stays.append((_TIMED[old], begin, length))
                since[who] = t
        before = step.locations
    if out["onset"] is None:
        raise ValueError(f"{answer.query.text!r}: the witness has no onset (obs: onset)")
    out["latency"] = None if out["reaction"] is None else \
        round(out["reaction"] - out["onset"], 12)
    out["stays"] = {k: v for k, v in out["stays"].items() if v}
    return out
