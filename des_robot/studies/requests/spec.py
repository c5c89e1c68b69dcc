"""A logical-sensor request ("measure within a tolerance or a time limit") and its planning."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from des_robot.analysis.tolerance import (
    STRATEGIES,
    InfeasibleRequest,
    Plan,
    SonarParams,
    measurement_time,
    plan,
)
from des_robot.errors import one_of

__all__ = ["Request", "check_request", "plan_request", "sonar_params"]

_CHECK_RANGES = 24
"""Readings (log-spaced over the sensor's range) at which a request is tried eagerly."""


@dataclass(frozen=True)
class Request:
    """Measure the point a transducer (or logical sensor) sees, within a tolerance or a deadline.

    Parameters
    ----------
    sensor : int or str
        Ring index of a transducer, or the name of a logical sensor; for a logical sensor the
        request measures the point seen by its transducer with the shortest reading.
    tolerance : float, optional
        Full width (m) the region holding the point may have (the planner's ``tolerance``).
    deadline : float, optional
        Time limit (s) counting the first reading (the planner's ``deadline``).
    strategies : iterable of str, default every strategy
        Strategies the planner may choose from (:data:`des_robot.analysis.tolerance.STRATEGIES`).
    min_probability : float, default 1.0
        Smallest acceptable probability of the predicted region (1.0: deterministic plans).
    standoff : float, optional
        Closest range (m) a plan may bring the sensor to, e.g. to stay out of collision
        avoidance's "close" band; ``None`` keeps the sensor's own ``y_min``.
    retries : int, default 2
        How often the request starts again (new reading, new plan) when a step is lost to
        another client or interrupted.
    edge_side : bool, default True
        After an approach whose reading says "edge", turn a little either way and read
        again to tell which side strip holds it (paper, Section 4.1); ``False`` stops at
        the two-strip claim.
    label : str
        A name for the trace and the reports.

    Raises
    ------
    ValueError
        Naming the offending field.

    Examples
    --------
    >>> Request(0, tolerance=0.3).describe()
    'transducer 0 within 0.3 m'
    >>> Request("LS-FRWD", deadline=2.0, label="front").describe()
    'front: LS-FRWD within 2 s'
    >>> Request(0)
    Traceback (most recent call last):
    ...
    ValueError: request for transducer 0: give exactly one of tolerance= or deadline=
    """

    sensor: int | str
    tolerance: float | None = None
    deadline: float | None = None
    strategies: tuple[str, ...] = STRATEGIES
    min_probability: float = 1.0
    standoff: float | None = None
    retries: int = 2
    label: str = ""
    edge_side: bool = True

    def __post_init__(self) -> None:
        who = f"request for {self._sensor_name()}"
        s = self.sensor
        if isinstance(s, bool) or not isinstance(s, (int, str)) or (isinstance(s, int) and s < 0):
            raise ValueError(f"{who}: sensor must be a transducer index >= 0 or a logical "
                             f"sensor name, got {s!r}")
        if (self.tolerance is None) == (self.deadline is None):
            raise ValueError(f"{who}: give exactly one of tolerance= or deadline=")
        for name in ("tolerance", "deadline"):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                      or not value > 0 or math.isnan(value)):
                raise ValueError(f"{who}: {name} must be a number > 0, got {value!r}")
        chosen = (self.strategies,) if isinstance(self.strategies, str) else \
            tuple(self.strategies)
        unknown = [x for x in chosen if x not in STRATEGIES]
        if unknown:
            raise ValueError(one_of(f"{who}: strategies", unknown, STRATEGIES))
        if not chosen:
            raise ValueError(f"{who}: strategies must not be empty: choose from "
                             f"{list(STRATEGIES)!r}")
        object.__setattr__(self, "strategies", chosen)
        if not 0.0 < self.min_probability <= 1.0:
            raise ValueError(f"{who}: min_probability must be in (0, 1], got "
                             f"{self.min_probability!r}")
        if self.standoff is not None and not (self.standoff >= 0 and
                                              math.isfinite(self.standoff)):
            raise ValueError(f"{who}: standoff must be a distance >= 0 m, got {self.standoff!r}")
        if isinstance(self.retries, bool) or not isinstance(self.retries, int) or \
                self.retries < 0:
            raise ValueError(f"{who}: retries must be an integer >= 0, got {self.retries!r}")
        if not isinstance(self.edge_side, bool):
            raise ValueError(f"{who}: edge_side must be True or False, got {self.edge_side!r}")

    def _sensor_name(self) -> str:
        return f"transducer {self.sensor}" if isinstance(self.sensor, int) else str(self.sensor)

    def describe(self) -> str:
        """One line: which sensor, and the tolerance or deadline."""
        limit = (f"{self.tolerance:g} m" if self.tolerance is not None
                 else f"{self.deadline:g} s")
        head = f"{self.label}: " if self.label else ""
        return f"{head}{self._sensor_name()} within {limit}"

    def as_dict(self) -> dict[str, Any]:
        """The request's fields for the trace (SI units)."""
        return {"request": self.label or self.describe(), "sensor": self.sensor,
                "tolerance": self.tolerance, "deadline": self.deadline,
                "strategies": list(self.strategies), "min_probability": self.min_probability,
                "standoff": self.standoff, "edge_side": self.edge_side}


def sonar_params(ring: Any, timing: Any, decision_time: float) -> SonarParams:
    """The planner's parameters for a simulated ring and robot (one source of every number).

    ``ring`` is a :class:`~des_robot.geometry.SonarRing` (cone, range, mount radius) and
    ``timing`` a :class:`~des_robot.runtime.Timing` (speed of sound, robot speeds).
    """
    return SonarParams(theta=ring.theta, y_min=max(ring.y_min, 1e-6), y_max=ring.y_max,
                       v_s=timing.v_s, v_r=timing.v_r, w_r=timing.w_r, t_d=decision_time,
                       r=ring.mount_radius)


def _plan(params: SonarParams, req: Request, y: float, n_sensors: int,
          deadline: float | None) -> Plan:
    """The planner for ``req`` at reading ``y``, kept out of the request's standoff."""
    tol = req.tolerance
    dl = None if tol is not None else (deadline if deadline is not None else req.deadline)

    def run(p: SonarParams, strategies: tuple[str, ...]) -> Plan:
        return plan(p, y, tolerance=tol, deadline=dl, strategies=strategies,
                    min_probability=req.min_probability, n_sensors=n_sensors)

    physical = run(params, req.strategies)
    standoff = req.standoff
    if standoff is None or standoff <= params.y_min:
        return physical
    if y <= standoff:  # already inside the standoff: no strategy may approach any further
        kept = tuple(s for s in req.strategies if not s.startswith("approach"))
        if not kept:
            raise InfeasibleRequest(
                f"reading y = {y:g} m is already inside the standoff {standoff:g} m and "
                f"strategies {list(req.strategies)!r} all approach", best=physical)
        return run(params, kept)
    try:
        return run(replace(params, y_min=standoff), req.strategies)
    except InfeasibleRequest as exc:
        best = exc.best
        if tol is not None and best is not None and "physical limit" in str(exc):
            message = (f"tolerance {tol:g} m is below the standoff limit "
                       f"2*standoff*tan(theta) = {2 * standoff * math.tan(params.theta):.4g} m "
                       f"(the request keeps the sensor at least standoff = {standoff:g} m from "
                       f"the point); the best plan reaches {best.tolerance:.4g} m "
                       f"({best.strategy})")
        else:
            message = f"with the standoff {standoff:g} m: {exc}"
        raise InfeasibleRequest(message, best=best) from None


def plan_request(params: SonarParams, req: Request, y: float, *, n_sensors: int = 24,
                 spent: float = 0.0, overhead: Callable[[Plan], float] | None = None) -> Plan:
    """Plan ``req`` for a reading ``y``: the planner, kept out of the request's standoff.

    For a deadline, ``spent`` is the time already gone beyond the first reading's ``t_m``
    (waiting for its firing, asking the position) and ``overhead(plan)`` the time a plan
    needs beyond the planner's own estimate on the robot at hand; the plan is then chosen
    so that ``spent + plan.time + overhead(plan)`` stays within the deadline.

    Raises
    ------
    InfeasibleRequest
        From the planner (its message names the physical limit ``2 x_min`` or ``t_m``), or,
        when only the standoff or the overheads stand in the way, a message naming them.
    """
    if req.deadline is None or (overhead is None and spent == 0.0):
        return _plan(params, req, y, n_sensors, None)
    budget = req.deadline - spent
    extra, best = 0.0, None
    for _ in range(8):
        try:
            # never below t_m: a single reading (already taken) is the plan of last resort
            found = _plan(params, req, y, n_sensors,
                          max(budget - extra, measurement_time(params)))
        except InfeasibleRequest as exc:
            best = best or exc.best
            break
        need = overhead(found) if overhead is not None else 0.0
        if found.time + need <= budget + 1e-12:
            return found
        best = found
        extra = max(need, extra + 0.01)
    raise InfeasibleRequest(
        f"deadline {req.deadline:g} s cannot be kept: {spent:.3g} s went to the first "
        f"reading's firing slot and the position, and no plan of strategies "
        f"{list(req.strategies)!r} fits the remaining {budget:.3g} s with its overheads on "
        f"this robot (firing slots, server round trips, turns to the transducer's axis)",
        best=best)


def _ranges(params: SonarParams, req: Request) -> list[float]:
    """Readings worth trying: just ``y_max`` when no shorter reading can do better."""
    chosen = set(req.strategies)
    if req.deadline is not None:
        # a single reading answers any deadline of at least t_m, whatever the range
        enough = "repeat" in chosen
    else:
        # from y_max an approach reaches every shorter range, so if every strategy has its
        # approach+ form the best tolerance at any range is reachable from y_max too
        enough = all(s.startswith("approach") or f"approach+{s}" in chosen
                     or (s == "repeat" and "approach" in chosen) for s in chosen)
    if enough:
        return [params.y_max]
    lo, hi = math.log(params.y_min), math.log(params.y_max)
    return [math.exp(hi - (hi - lo) * i / (_CHECK_RANGES - 1)) for i in range(_CHECK_RANGES)]


def check_request(params: SonarParams, req: Request, *, n_sensors: int = 24) -> None:
    """Refuse, before any simulation, a request that no reading could make feasible.

    A deadline shorter than one measurement or a tolerance below the physical limit
    ``2 x_min`` fails whatever the sensor reads; so does anything the request's standoff
    rules out. The request is tried at the longest reading (from which an approach reaches
    every shorter one) or, when its strategies cannot approach, at readings spread over
    ``[y_min, y_max]``; it is refused only if it fails at every one of them, with the
    planner's message for the farthest.

    Raises
    ------
    InfeasibleRequest
        With the planner's message naming the limit (``2 x_min``, ``t_m``) or the standoff.

    Examples
    --------
    >>> check_request(SonarParams(), Request(0, tolerance=0.01))
    Traceback (most recent call last):
    ...
    des_robot.errors.InfeasibleRequest: tolerance 0.01 m is below the physical limit \
2*x_min = 2*y_min*tan(theta) = 0.05831 m; the best plan reaches 0.05831 m (approach)
    """
    first: InfeasibleRequest | None = None
    for y in _ranges(params, req):
        try:
            plan_request(params, req, y, n_sensors=n_sensors)
            return
        except InfeasibleRequest as exc:
            first = first or exc
    assert first is not None
    raise first
