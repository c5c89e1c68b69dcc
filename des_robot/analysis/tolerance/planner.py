"""The tolerance planner: measure a point within a tolerance or within a time limit."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

from des_robot.analysis.tolerance.formulas import check_reading, min_width
from des_robot.analysis.tolerance.params import SonarParams
from des_robot.analysis.tolerance.plans import STRATEGIES, InfeasibleRequest, Plan
from des_robot.analysis.tolerance.search import (
    Context,
    approach_head,
    assemble,
    fastest_tail,
    minimize,
    tail_within,
)
from des_robot.errors import one_of

__all__ = ["plan"]


def _split(name: str) -> tuple[bool, str]:
    head, _, tail = name.rpartition("+")
    if name in ("repeat", "approach"):
        return name == "approach", "none"
    return head == "approach", tail


def _fastest(ctx: Context, name: str, y: float, width: float) -> Plan | None:
    """Fastest plan of strategy ``name`` reaching ``width`` (None if it cannot)."""
    moves, kind = _split(name)
    if not moves:
        tail = fastest_tail(ctx, kind, y, width)
        return None if tail is None else assemble(ctx, name, None, tail)
    p = ctx.params
    if kind == "none":
        y_new = width / (2.0 * math.tan(p.theta))
        if not p.y_min <= y_new < y:
            return None
        return assemble(ctx, name, approach_head(ctx, y, y - y_new), ctx.single(y_new))

    def time_of(dy: float) -> tuple[float, Plan] | None:
        tail = fastest_tail(ctx, kind, max(y - dy, p.y_min), width)
        if tail is None:
            return None
        whole = assemble(ctx, name, approach_head(ctx, y, dy), tail)
        return whole.time, whole

    return minimize(time_of, (y - p.y_min) * 1e-6, y - p.y_min) if y > p.y_min else None


def _within(ctx: Context, name: str, y: float, deadline: float) -> Plan | None:
    """Plan of strategy ``name`` with the smallest width within ``deadline`` (None if none)."""
    moves, kind = _split(name)
    budget = deadline - ctx.t_m
    if budget < 0.0:
        return None
    if not moves:
        tail = tail_within(ctx, kind, y, budget)
        return None if tail is None else assemble(ctx, name, None, tail)
    p = ctx.params
    dy_max = min(y - p.y_min, (budget - p.t_d - ctx.t_m) * p.v_r)
    if dy_max <= 0.0:
        return None
    if kind == "none":
        y_new = max(y - dy_max, p.y_min)
        return assemble(ctx, name, approach_head(ctx, y, dy_max), ctx.single(y_new))

    def width_of(dy: float) -> tuple[float, Plan] | None:
        head = approach_head(ctx, y, dy)
        tail = tail_within(ctx, kind, max(y - dy, p.y_min), budget - head.time)
        if tail is None:
            return None
        whole = assemble(ctx, name, head, tail)
        # A hair of time in the score: among equally narrow plans prefer the quicker one.
        return whole.tolerance + 1e-9 * whole.time, whole

    return minimize(width_of, dy_max * 1e-6, dy_max)


def _check_strategies(strategies: Iterable[str]) -> tuple[str, ...]:
    chosen = (strategies,) if isinstance(strategies, str) else tuple(strategies)
    unknown = [s for s in chosen if s not in STRATEGIES]
    if unknown:
        raise ValueError(one_of("strategies", unknown, STRATEGIES))
    if not chosen:
        raise ValueError(f"strategies must not be empty: choose from {list(STRATEGIES)!r}")
    return chosen


def _named(chosen: tuple[str, ...]) -> str:
    return "any strategy" if set(chosen) == set(STRATEGIES) else f"strategies {list(chosen)!r}"


def plan(
    params: SonarParams,
    y: float,
    *,
    tolerance: float | None = None,
    deadline: float | None = None,
    strategies: Iterable[str] = STRATEGIES,
    min_probability: float = 1.0,
    n_sensors: int = 24,
    neighbour: tuple[float, float] | None = None,
) -> Plan:
    """Plan the measurement of the point seen at range ``y`` (paper, Sections 1 and 3.4).

    Give exactly one of ``tolerance`` (the fastest plan whose region is at most that wide)
    or ``deadline`` (the plan with the narrowest region taking at most that long).

    Parameters
    ----------
    params : SonarParams
        Sensor and robot parameters.
    y : float
        The current reading, in m.
    tolerance : float, optional
        Required full width of the region (``2z`` for one reading), in m.
    deadline : float, optional
        Time limit in s, counting the first reading (``math.inf`` for no limit).
    strategies : iterable of str, default STRATEGIES
        Strategies to consider, from :data:`~des_robot.analysis.tolerance.plans.STRATEGIES`.
    min_probability : float, default 1.0
        Smallest acceptable probability that the point lies in the predicted region. At 1.0
        only deterministic plans (``repeat``, ``approach``) qualify; lower it to let the
        two-reading strategies (sideways, rotate, neighbour and their combinations) compete.
    n_sensors : int, default 24
        Number of sensors on an even ring, for the neighbour strategies (their neighbour is
        ``2 pi / n_sensors`` away).
    neighbour : (phi, r), optional
        The neighbour of a declared ring instead: the angle between the two axes (rad) and
        the radius the pair's formulas take (m), as
        :func:`~des_robot.analysis.tolerance.ring.ring_pairs` gives them.

    Returns
    -------
    Plan

    Raises
    ------
    InfeasibleRequest
        If no strategy meets the request; its ``best`` attribute holds the best plan there
        is, and the message says why (physical limit ``2 x_min``, or ``t_m``).
    ValueError
        For bad arguments (both or neither limit, unknown strategy, reading out of range).

    Examples
    --------
    >>> p = SonarParams()
    >>> best = plan(p, 2.0, tolerance=0.3)
    >>> best.strategy, round(best.time, 3), round(best.tolerance, 3)
    ('approach', 4.269, 0.3)
    >>> plan(p, 2.0, deadline=0.1).strategy
    'repeat'
    """
    if (tolerance is None) == (deadline is None):
        raise ValueError("give exactly one of tolerance= or deadline=")
    y = check_reading(params, y)
    chosen = _check_strategies(strategies)
    if not 0.0 < min_probability <= 1.0:
        raise ValueError(f"min_probability must be in (0, 1], got {min_probability!r}")
    if isinstance(n_sensors, bool) or not isinstance(n_sensors, int) or n_sensors < 2:
        raise ValueError(f"n_sensors must be an integer >= 2, got {n_sensors!r}")
    ctx = Context(params, min_probability, n_sensors, neighbour)
    if tolerance is not None:
        return _plan_tolerance(ctx, y, tolerance, chosen)
    assert deadline is not None
    return _plan_deadline(ctx, y, deadline, chosen)


def _pick(plans: list[Plan | None], key: Callable[[Plan], tuple[float, ...]]) -> Plan | None:
    found = [q for q in plans if q is not None]
    return min(found, key=key) if found else None


def _by_time(q: Plan) -> tuple[float, ...]:
    return (round(q.time, 12), -q.probability, len(q.steps), STRATEGIES.index(q.strategy))


def _by_width(q: Plan) -> tuple[float, ...]:
    return (round(q.tolerance, 12), -q.probability, q.time, STRATEGIES.index(q.strategy))


def _plan_tolerance(ctx: Context, y: float, width: float, chosen: tuple[str, ...]) -> Plan:
    if not (width > 0.0 and math.isfinite(width)):
        raise ValueError(f"tolerance must be a width > 0 m, got {width!r}")
    found = _pick([_fastest(ctx, s, y, width) for s in chosen], _by_time)
    if found is not None:
        return found
    if "repeat" not in chosen:
        # whatever the strategies, a request the first reading already meets needs no more
        single = _fastest(ctx, "repeat", y, width)
        if single is not None:
            return single
    best = _pick([_within(ctx, s, y, math.inf) for s in chosen], _by_width)
    limit = min_width(ctx.params)
    if best is None:
        why = (
            f"tolerance {width:g} m is not reachable from y = {y:g} m with {_named(chosen)} "
            f"at probability >= {ctx.p_min:g}"
        )
    elif width < limit <= best.tolerance * (1 + 1e-9):
        why = (
            f"tolerance {width:g} m is below the physical limit 2*x_min = 2*y_min*tan(theta) "
            f"= {limit:.4g} m; the best plan reaches {best.tolerance:.4g} m ({best.strategy})"
        )
    else:
        why = (
            f"tolerance {width:g} m is not reachable with probability >= {ctx.p_min:g} using "
            f"{_named(chosen)}: the best plan reaches {best.tolerance:.4g} m ({best.strategy}, "
            f"probability {best.probability:.3g})"
        )
    raise InfeasibleRequest(why, best=best)


def _plan_deadline(ctx: Context, y: float, deadline: float, chosen: tuple[str, ...]) -> Plan:
    if not deadline > 0.0:
        raise ValueError(f"deadline must be a time > 0 s, got {deadline!r}")
    single = assemble(ctx, "repeat", None, ctx.single(y))
    if deadline < ctx.t_m:
        raise InfeasibleRequest(
            f"deadline {deadline:g} s is shorter than one measurement "
            f"t_m = 2*y_max/v_s = {ctx.t_m:.4g} s",
            best=single,
        )
    found = _pick([_within(ctx, s, y, deadline) for s in chosen], _by_width)
    if found is None:
        raise InfeasibleRequest(
            f"deadline {deadline:g} s is too short for {_named(chosen)} at probability "
            f">= {ctx.p_min:g}; a single reading (repeat) takes t_m = {ctx.t_m:.4g} s",
            best=single,
        )
    return found
