"""An analytic worst-case bound on the reaction latency of each control scheme.

The derivation is in ``docs/timing.md`` ("The bound"); each term below carries the name used
there. All times are seconds. The bound assumes sonar readings without noise and an obstacle
that stays in the close band of the transducer that first saw it until that transducer fires
again (an obstacle that slips out of every cone between firings is never seen, and no bound
on a reaction to it can exist).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from des_robot.errors import one_of
from des_robot.runtime.params import Timing
from des_robot.studies.timing.sensing import SensorCosts

__all__ = ["Bound", "cpu_wait", "reaction_bound"]

CPU_USERS = {"centralized": 1, "distributed": 6}
"""Processes that compete for the processors: the central controller alone, or (on the
LABMATE) four logical sensors, the avoidance decider and the navigator; with ``logical``
given, :func:`reaction_bound` counts that many logical sensors plus the two."""


@dataclass(frozen=True)
class Bound:
    """A worst-case reaction latency and the terms it adds up."""

    scheme: str
    total: float
    terms: dict[str, float]

    def as_dict(self) -> dict[str, object]:
        """``{"scheme", "total", "terms"}`` with rounded numbers."""
        return {"scheme": self.scheme, "total": round(self.total, 9),
                "terms": {k: round(v, 9) for k, v in self.terms.items()}}


def cpu_wait(users: int, processors: int, longest: float) -> float:
    """Longest wait for a processor, first come first served.

    With ``users`` processes that each hold at most one request, a request finds at most
    ``users - 1`` ahead of it; on ``processors`` processors it starts once all but
    ``processors - 1`` of those have started and the first of the rest ended, which is at
    most ``floor((users - 1) / processors)`` bursts of at most ``longest`` seconds. No
    processors (0) means one per process: no wait.

    Examples
    --------
    >>> cpu_wait(6, 1, 0.05), cpu_wait(6, 2, 0.05), cpu_wait(6, 0, 0.05), cpu_wait(1, 1, 9.0)
    (0.25, 0.1, 0.0, 0.0)
    """
    if processors <= 0:
        return 0.0
    return ((users - 1) // processors) * longest


def reaction_bound(scheme: str, sensors: int, timing: Timing, costs: SensorCosts, *,
                   y_max: float, logical: Sequence[int] | None = None) -> Bound:
    """The worst-case time from a close onset ahead to the avoiding command's broadcast.

    Parameters
    ----------
    scheme : str
        ``"centralized"`` or ``"distributed"``.
    sensors : int
        Transducers in the ring (N); the distributed scheme's logical sensors have N / 4.
    timing : Timing
        The run's time constants (its ``processors`` included).
    costs : SensorCosts
        Per-transducer read and interpretation times, and how the transducers are read
        (``io``): over one serial link, where a logical sensor's pass may wait for the other
        three's, or in parallel, where a pass reads all its transducers in one read time.
    y_max : float
        The sonar's range (m), which sets a firing's time t_m = 2 y_max / v_s.
    logical : sequence of int, optional
        The distributed scheme's logical sensors, by their number of transducers (default:
        four of N / 4, the LABMATE's). The bound takes the largest as k, the others' reads
        as the wait for the serial link, and that many processes plus the decider and the
        navigator as the processor's users.

    Examples
    --------
    >>> b = reaction_bound("centralized", 24, Timing(), SensorCosts(), y_max=10.7)
    >>> round(b.total, 3), round(b.terms["read all"], 3)
    (1.031, 0.048)
    >>> p = reaction_bound("centralized", 24, Timing(), SensorCosts(io="parallel"), y_max=10.7)
    >>> round(p.terms["read all"], 3)
    0.002
    >>> d = reaction_bound("distributed", 24, Timing(), SensorCosts(), y_max=10.7)
    >>> d == reaction_bound("distributed", 24, Timing(), SensorCosts(), y_max=10.7,
    ...                     logical=[6, 6, 6, 6])
    True
    """
    if scheme not in CPU_USERS:
        raise ValueError(one_of("bounded scheme", scheme, sorted(CPU_USERS)))
    t_m = timing.t_m(y_max)
    c, w, lat = timing.message_latency, timing.server_window, timing.server_latency
    t_d, stop, start = timing.decision_time, timing.stop_time, timing.start_time
    sizes = list(logical) if logical is not None else [sensors // 4] * 4
    if not sizes or any(isinstance(n, bool) or not isinstance(n, int) or n < 1 for n in sizes):
        raise ValueError(f"logical must list each logical sensor's transducers (>= 1), got "
                         f"{logical!r}")
    k = sensors if scheme == "centralized" else max(sizes)
    read, interp = costs.read_span(k), k * costs.interpret
    # on the serial link a logical sensor's pass may find the others' passes ahead
    link = (sum(costs.read_span(n) for n in sizes) - read
            if scheme == "distributed" and costs.io == "serial" else 0.0)
    users = 1 if scheme == "centralized" else len(sizes) + 2
    wait = cpu_wait(users, int(timing.processors), max(interp, t_d))
    # the own decision: from the command's arrival to its broadcast (a stop first, if any)
    own = w + lat + 2 * c + stop + start
    terms = {"firing": timing.n_groups * t_m, "echo": t_m}
    if scheme == "centralized":
        # the pass under way when the reading arrives may have read that transducer already;
        # it ends with a navigation command (no stop) and its answer coming back
        terms["pass under way"] = read + interp + t_d + w + lat + 4 * c + start
        terms["read all"] = read
        terms["decide"] = interp + t_d
        terms["send"] = c
        terms["server"] = own
    else:
        group = link + read + wait + interp
        terms["pass under way"] = group
        terms["own pass"] = group
        terms["post"] = c
        # a decision on older news may be under way (or the answer to an earlier command)
        terms["decision under way"] = max(wait + t_d, c)
        terms["decide"] = wait + t_d
        terms["send"] = c
        # the navigator's decision may hold the server (it never stops the robot)
        terms["server busy"] = w + lat + 2 * c + start
        terms["server"] = own
    return Bound(scheme, sum(terms.values()), terms)
