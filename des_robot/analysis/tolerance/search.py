"""Building blocks of the tolerance planner: what follows a reading, and a 1-D minimiser."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

from des_robot.analysis.tolerance.formulas import approach, measurement_time
from des_robot.analysis.tolerance.params import SonarParams
from des_robot.analysis.tolerance.plans import Move, Plan, Read, Step, Turn
from des_robot.analysis.tolerance.ring import neighbour, ring
from des_robot.analysis.tolerance.rotation import max_rotation, rotate
from des_robot.analysis.tolerance.sideways import sideways

__all__ = [
    "SLACK",
    "Context",
    "Tail",
    "approach_head",
    "assemble",
    "fastest_tail",
    "minimize",
    "tail_within",
]

SLACK = 1e-12
"""Relative slack when comparing a width with the requested tolerance."""
_GRID = 48
_REFINE = 40
_BISECT = 60


@dataclass(frozen=True)
class Tail:
    """The part of a plan after a reading at some range: its steps, time and result."""

    steps: tuple[Step, ...]
    time: float
    width: float
    probability: float


@dataclass(frozen=True)
class Context:
    """What every search step needs: the parameters and the request's fixed options."""

    params: SonarParams
    p_min: float
    n_sensors: int
    neighbour: tuple[float, float] | None = None
    """A declared ring's neighbour, ``(phi, r)``; ``None``: the even ring's of ``n_sensors``."""

    @property
    def t_m(self) -> float:
        """Time of one reading, ``2 y_max / v_s``."""
        return measurement_time(self.params)

    def single(self, y: float) -> Tail:
        """No further action: the region of the reading at ``y``."""
        return Tail((), 0.0, 2.0 * y * math.tan(self.params.theta), 1.0)


# -- the second half of a plan, after a reading at range y ------------------------------


def _sideways(ctx: Context, y: float, dx: float) -> Tail:
    s = sideways(ctx.params, y, dx)
    steps = (Turn(-math.pi / 2), Move("forward", dx), Turn(math.pi / 2), Read(0))
    return Tail(steps, s.time, s.overlap, s.probability)


def _rotate(ctx: Context, y: float, phi: float) -> Tail:
    rot = rotate(ctx.params, y, phi)
    return Tail((Turn(phi), Read(0)), rot.time, rot.overlap, rot.probability)


def _neighbour(ctx: Context, y: float) -> Tail | None:
    try:
        if ctx.neighbour is None:
            g = ring(ctx.params, y, ctx.n_sensors)
        else:
            phi, r = ctx.neighbour
            g = neighbour(dataclasses.replace(ctx.params, r=r), y, phi, ctx.n_sensors)
    except ValueError:
        return None
    return Tail((Read(1),), g.time - ctx.t_m, g.overlap, g.probability)


def _phi_limit(ctx: Context, y: float) -> float:
    theta = ctx.params.theta
    return min(max_rotation(ctx.params, y), math.pi / 2 - theta) * (1.0 - 1e-12)


def _bisect(good: Callable[[float], bool], lo: float, hi: float) -> tuple[float, float]:
    """Shrink ``[lo, hi]`` around the switch of ``good`` (true at ``lo``, false at ``hi``)."""
    for _ in range(_BISECT):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if good(mid) else (lo, mid)
    return lo, hi


def _phi_for_probability(ctx: Context, y: float) -> float:
    """Largest rotation whose overlap probability is still at least ``p_min``."""
    limit = _phi_limit(ctx, y)
    if _rotate(ctx, y, limit).probability >= ctx.p_min:
        return limit
    return _bisect(lambda phi: _rotate(ctx, y, phi).probability >= ctx.p_min, 0.0, limit)[0]


def fastest_tail(ctx: Context, kind: str, y: float, width: float) -> Tail | None:
    """Fastest tail of kind ``kind`` reaching ``width`` at range ``y`` (None if it cannot)."""
    single = ctx.single(y)
    if kind == "none":
        return single if single.width <= width * (1 + SLACK) else None
    if single.width <= width:
        return None  # the reading alone suffices; the tail would add time for nothing
    sub: Tail | None
    if kind == "sideways":
        sub = _sideways(ctx, y, single.width - width)
    elif kind == "rotate":
        limit = _phi_limit(ctx, y)
        if _rotate(ctx, y, limit).width > width:
            return None
        phi = _bisect(lambda a: _rotate(ctx, y, a).width > width, 0.0, limit)[1]
        sub = _rotate(ctx, y, phi)
    else:
        sub = _neighbour(ctx, y)
    if sub is None or sub.width > width * (1 + SLACK) or sub.probability < ctx.p_min:
        return None
    return sub


def tail_within(ctx: Context, kind: str, y: float, budget: float) -> Tail | None:
    """Tail of kind ``kind`` with the smallest width at range ``y`` taking at most ``budget``."""
    p = ctx.params
    if kind == "none":
        return ctx.single(y)
    moving = budget - p.t_d - ctx.t_m
    if kind == "sideways":
        z2 = ctx.single(y).width
        dx = min((moving - math.pi / p.w_r) * p.v_r, z2 * (1 - ctx.p_min) / (1 + ctx.p_min))
        return _sideways(ctx, y, dx) if dx > SLACK else None
    if kind == "rotate":
        phi = min(moving * p.w_r, _phi_for_probability(ctx, y))
        return _rotate(ctx, y, phi) if phi > SLACK else None
    sub = _neighbour(ctx, y)
    if sub is None or sub.time > budget or sub.probability < ctx.p_min:
        return None
    return sub


# -- whole plans ------------------------------------------------------------------------


def approach_head(ctx: Context, y: float, dy: float) -> Tail:
    """Move ``dy`` towards the point seen at ``y`` and read again."""
    a = approach(ctx.params, y, dy)
    return Tail((Move("forward", dy), Read(0)), a.time, a.width, 1.0)


def assemble(ctx: Context, name: str, head: Tail | None, tail: Tail) -> Plan:
    """The plan: the first reading, then ``head`` (if any), then ``tail``."""
    steps: tuple[Step, ...] = (Read(0),)
    time = ctx.t_m
    if head is not None:
        steps += head.steps
        time += head.time
    return Plan(name, steps + tail.steps, time + tail.time, tail.width, tail.probability)


def minimize(f: Callable[[float], tuple[float, Plan] | None], lo: float, hi: float) -> Plan | None:
    """Best plan of ``f`` over ``[lo, hi]``: a grid, then golden-section search near its best."""
    best: tuple[float, Plan] | None = None

    def value(x: float) -> float:
        nonlocal best
        out = f(x)
        if out is None:
            return math.inf
        if best is None or out[0] < best[0]:
            best = out
        return out[0]

    xs = [lo + (hi - lo) * i / _GRID for i in range(_GRID + 1)]
    values = [value(x) for x in xs]
    i = min(range(len(xs)), key=values.__getitem__)
    a, b = xs[max(i - 1, 0)], xs[min(i + 1, _GRID)]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = value(c), value(d)
    for _ in range(_REFINE):
        if fc <= fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = value(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = value(d)
    return None if best is None else best[1]
