"""Reports of the tolerance CLI: each turns parsed arguments into table rows and JSON data."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from typing import Any

from des_robot.analysis.tolerance.formulas import (
    approach,
    approach_regions,
    half_width,
    measurement_time,
    x_min,
)
from des_robot.analysis.tolerance.params import SonarParams, speed_of_sound
from des_robot.analysis.tolerance.planner import plan
from des_robot.analysis.tolerance.plans import STRATEGIES, Move, Read, Step, Turn
from des_robot.analysis.tolerance.regions import Region
from des_robot.analysis.tolerance.ring import Pair, ring, ring_pairs
from des_robot.analysis.tolerance.rotation import (
    Rotation,
    max_rotation,
    rotate,
    rotation_regions,
)
from des_robot.analysis.tolerance.sideways import Sideways, sideways, sideways_regions

__all__ = [
    "Handler",
    "Row",
    "approach_report",
    "declared_pairs",
    "plan_report",
    "region_report",
    "ring_report",
    "rotate_report",
    "sideways_report",
]

_INCH = 0.0254
UNION_ASSUMED = "echo point uniform over the union of the two footprints"
"""The scene assumption behind every overlap probability (see ``scenes`` for others)."""
CERTAIN_ASSUMED = "a static scene and noise-free readings (the geometry alone)"
"""The assumption behind a region of probability 1."""


def assumed(probability: float) -> str:
    """The scene assumption a region's probability rests on.

    Examples
    --------
    >>> assumed(1.0)
    'a static scene and noise-free readings (the geometry alone)'
    """
    return CERTAIN_ASSUMED if probability >= 1.0 else UNION_ASSUMED
Row = tuple[str, float | str, str]
"""One table row: quantity, value, unit."""
Handler = Callable[[argparse.Namespace], tuple[list[Row], dict[str, Any]]]
"""A report: parsed arguments to table rows and a JSON-ready dict (SI units)."""


def _length(args: argparse.Namespace, value: float) -> float:
    """A length given on the command line, in metres."""
    return value * _INCH if args.unit == "in" else value


def _params(args: argparse.Namespace) -> SonarParams:
    """The model's robot's parameters (``args.robot``), with the options given changed."""
    changes: dict[str, float] = {
        name: _length(args, value)
        for name, value in (("y_min", args.y_min), ("y_max", args.y_max), ("r", args.radius))
        if value is not None
    }
    changes.update({name: value for name, value in (("v_r", args.v_r), ("w_r", args.w_r),
                                                    ("t_d", args.t_d)) if value is not None})
    if args.theta is not None:
        changes["theta"] = math.radians(args.theta)
    if args.temperature is not None:
        changes["v_s"] = speed_of_sound(args.temperature)
    robot = getattr(args, "robot", None)
    if robot is None:
        return SonarParams(**changes)
    return SonarParams.for_robot(robot, **changes)


def _m(args: argparse.Namespace, label: str, metres: float) -> Row:
    return (label, metres / _INCH if args.unit == "in" else metres, args.unit)


def _regions_rows(args: argparse.Namespace, regions: Sequence[Region]) -> list[Row]:
    rows: list[Row] = []
    scale = 1 / _INCH if args.unit == "in" else 1.0
    for reg in regions:
        spans = ", ".join(f"[{lo * scale:.4f}, {hi * scale:.4f}]" for lo, hi in reg.intervals)
        rows += [
            ("region", reg.label, ""),
            ("  lateral intervals", spans, args.unit),
            _m(args, f"  at depth ({reg.frame} pose)", reg.depth),
            _m(args, "  width", reg.width),
            ("  probability", reg.probability, ""),
            ("  assumes", assumed(reg.probability), ""),
        ]
    return rows


def _regions_json(regions: Sequence[Region]) -> list[dict[str, Any]]:
    return [
        {
            "label": reg.label,
            "intervals_m": [list(i) for i in reg.intervals],
            "width_m": reg.width,
            "depth_m": reg.depth,
            "frame": reg.frame,
            "probability": reg.probability,
            "probability_assumes": assumed(reg.probability),
        }
        for reg in regions
    ]


def region_report(args: argparse.Namespace) -> tuple[list[Row], dict[str, Any]]:
    """Rows and JSON data for one reading's region."""
    p, y = _params(args), _length(args, args.y)
    z = half_width(p, y)
    rows = [
        _m(args, "reading y", y),
        _m(args, "half-width z = y tan(theta)", z),
        _m(args, "width 2z", 2 * z),
        _m(args, "x_min = y_min tan(theta)", x_min(p)),
        ("t_m = 2 y_max / v_s", measurement_time(p), "s"),
    ]
    data = {"y_m": y, "z_m": z, "width_m": 2 * z, "x_min_m": x_min(p), "t_m_s": measurement_time(p)}
    return rows, data


def approach_report(args: argparse.Namespace) -> tuple[list[Row], dict[str, Any]]:
    """Rows and JSON data for an approach."""
    p, y, dy = _params(args), _length(args, args.y), _length(args, args.dy)
    a = approach(p, y, dy)
    y_new = a.y_new if args.y_new is None else _length(args, args.y_new)
    regions = approach_regions(p, y, dy, y_new)
    rows = [
        _m(args, "expected reading y - dy", a.y_new),
        _m(args, "shrink dx = dy tan(theta)", a.shrink),
        _m(args, "width 2 (y - dy) tan(theta)", a.width),
        _m(args, "edge tolerance 2 dx", a.edge_tolerance),
        ("move time dy / v_r + t_d", a.move_time, "s"),
        ("time with reading", a.time, "s"),
    ]
    data = {
        "y_m": y,
        "dy_m": dy,
        "y_new_m": a.y_new,
        "shrink_m": a.shrink,
        "width_m": a.width,
        "edge_tolerance_m": a.edge_tolerance,
        "move_time_s": a.move_time,
        "time_s": a.time,
        "regions": _regions_json(regions),
    }
    return rows + _regions_rows(args, regions), data


def _second_reading(args: argparse.Namespace, result: Sideways | Rotation,
                    labels: tuple[str, str], move_label: str, head: list[Row],
                    data: dict[str, Any],
                    regions: Sequence[Region]) -> tuple[list[Row], dict[str, Any]]:
    """Rows and JSON shared by the strategies that read again after a move."""
    rows = [
        *head,
        _m(args, labels[0], result.overlap),
        _m(args, labels[1], result.union),
        ("probability in overlap", result.probability, ""),
        ("  assumes", UNION_ASSUMED, ""),
        (move_label, result.move_time, "s"),
        ("time with reading", result.time, "s"),
    ]
    data = {**data, "overlap_m": result.overlap, "union_m": result.union,
            "probability": result.probability, "probability_assumes": UNION_ASSUMED,
            "move_time_s": result.move_time,
            "time_s": result.time, "regions": _regions_json(regions)}
    return rows + _regions_rows(args, regions), data


def sideways_report(args: argparse.Namespace) -> tuple[list[Row], dict[str, Any]]:
    """Rows and JSON data for a sideways move."""
    p, y, dx = _params(args), _length(args, args.y), _length(args, args.dx)
    s = sideways(p, y, dx)
    y_new = None if args.y_new is None else _length(args, args.y_new)
    regions = sideways_regions(p, y, dx, y_new)
    return _second_reading(args, s, ("overlap 2z - |dx|", "union 2z + |dx|"),
                           "move time pi/w_r + |dx|/v_r + t_d", [], {"y_m": y, "dx_m": dx},
                           regions)


def rotate_report(args: argparse.Namespace) -> tuple[list[Row], dict[str, Any]]:
    """Rows and JSON data for a rotation."""
    p, y, phi = _params(args), _length(args, args.y), math.radians(args.phi)
    rot = rotate(p, y, phi)
    y_new = None if args.y_new is None else _length(args, args.y_new)
    regions = rotation_regions(p, y, phi, y_new)
    limit = max_rotation(p, y)
    head: list[Row] = [_m(args, "overlap starts at d_o", rot.d_o),
                       ("limit on |phi| for this y", math.degrees(limit), "deg")]
    data = {"y_m": y, "phi_rad": phi, "d_o_m": rot.d_o, "phi_max_rad": limit}
    return _second_reading(args, rot, ("overlap", "union"), "move time |phi|/w_r + t_d",
                           head, data, regions)


def declared_pairs(args: argparse.Namespace, p: SonarParams, y: float) -> list[Pair] | None:
    """The model's ring's neighbouring pairs, or ``None`` where the even-ring formulas apply.

    ``None`` when ``--sensors N`` asks for an even ring of N, or when the model's ring is
    even with every transducer radial on one circle (the paper's ring: one angle, one
    radius). ``--radius`` gives every pair that radius.
    """
    robot = getattr(args, "robot", None)
    sonar = robot.sonar if robot is not None else None
    if args.sensors is not None or sonar is None:
        return None
    mounts = sonar.mounts
    r0 = math.hypot(mounts[0][0], mounts[0][1])
    radial = all(abs(math.hypot(x, yy) - r0) < 1e-9 and (
        math.hypot(x, yy) < 1e-12 or abs(math.remainder(math.atan2(yy, x) - h, 2 * math.pi))
        < 1e-9) for x, yy, h in mounts)
    if sonar.even and radial:
        return None
    pairs = ring_pairs(p, y, mounts)
    if args.radius is not None:
        pairs = ring_pairs(p, y, [(p.r * math.cos(h), p.r * math.sin(h), h)
                                  for _, _, h in mounts])
    return pairs


def _n_sensors(args: argparse.Namespace) -> int:
    """``--sensors``, else the model's ring's number of transducers."""
    if args.sensors is not None:
        return int(args.sensors)
    robot = getattr(args, "robot", None)
    sonar = robot.sonar if robot is not None else None
    return 24 if sonar is None else sonar.n


def _pair_name(pair: Pair) -> str:
    return f"pair {pair.first}-{pair.second}"


def ring_report(args: argparse.Namespace) -> tuple[list[Row], dict[str, Any]]:
    """Rows and JSON data for a neighbour on the ring: the model's pairs, or an even ring."""
    p, y = _params(args), _length(args, args.y)
    pairs = declared_pairs(args, p, y)
    if pairs is not None:
        return _pairs_report(args, p, y, pairs)
    g = ring(p, y, _n_sensors(args))
    rows = [
        ("phi = 360 / N", math.degrees(g.phi), "deg"),
        ("limit 2 theta", math.degrees(2 * p.theta), "deg"),
        _m(args, "overlap starts at d_o", g.d_o),
        _m(args, "one sensor: width 2z", g.width_single),
        _m(args, "two neighbours: overlap", g.overlap),
        ("probability in overlap", g.probability, ""),
        ("  assumes", UNION_ASSUMED, ""),
        ("time 2 t_m + t_d", g.time, "s"),
    ]
    data = {
        "y_m": y,
        "n_sensors": g.n_sensors,
        "phi_rad": g.phi,
        "d_o_m": g.d_o,
        "width_single_m": g.width_single,
        "overlap_m": g.overlap,
        "probability": g.probability,
        "probability_assumes": UNION_ASSUMED,
        "time_s": g.time,
    }
    return rows, data


def _pairs_report(args: argparse.Namespace, p: SonarParams, y: float, pairs: list[Pair]
                  ) -> tuple[list[Row], dict[str, Any]]:
    """Rows and JSON data for every neighbouring pair of a declared (uneven) ring."""
    rows: list[Row] = [
        _m(args, "reading y", y),
        ("neighbouring pairs", f"{len(pairs)} (each with its own angle phi)", ""),
        ("limit 2 theta", math.degrees(2 * p.theta), "deg"),
        _m(args, "one sensor: width 2z", 2 * half_width(p, y)),
        ("time 2 t_m + t_d", 2 * measurement_time(p) + p.t_d, "s"),
    ]
    listed = []
    for pair in pairs:
        name, g = _pair_name(pair), pair.result
        rows.append((f"{name}: phi", math.degrees(pair.phi), "deg"))
        rows.append(_m(args, "  radius r", pair.r))
        entry: dict[str, Any] = {"sensors": [pair.first, pair.second], "phi_rad": pair.phi,
                                 "r_m": pair.r, "combines": g is not None}
        if g is None:
            rows.append(("  does not combine", pair.reason, ""))
            entry["reason"] = pair.reason
        else:
            rows += [_m(args, "  overlap starts at d_o", g.d_o),
                     _m(args, "  two neighbours: overlap", g.overlap),
                     ("  probability in overlap", g.probability, "")]
            entry.update(d_o_m=g.d_o, overlap_m=g.overlap, probability=g.probability)
        listed.append(entry)
    rows.append(("probabilities assume", UNION_ASSUMED, ""))
    data = {
        "y_m": y,
        "n_sensors": len(pairs),
        "theta_rad": p.theta,
        "width_single_m": 2 * half_width(p, y),
        "time_s": 2 * measurement_time(p) + p.t_d,
        "probability_assumes": UNION_ASSUMED,
        "pairs": listed,
    }
    return rows, data


def _step_text(args: argparse.Namespace, step: Step) -> str:
    if isinstance(step, Read):
        return "read sensor" if step.sensor == 0 else f"read neighbour sensor +{step.sensor}"
    if isinstance(step, Turn):
        side = "left" if step.angle > 0 else "right"
        return f"turn {side} {abs(math.degrees(step.angle)):.3f} deg"
    assert isinstance(step, Move)
    return f"go {step.kind} {_m(args, '', step.amount)[1]:.4f} {args.unit}"


def _step_json(step: Step) -> dict[str, Any]:
    if isinstance(step, Read):
        return {"step": "read", "sensor": step.sensor}
    if isinstance(step, Turn):
        return {"step": "turn", "angle_rad": step.angle}
    return {"step": "move", "kind": step.kind, "amount_m": step.amount}


def plan_report(args: argparse.Namespace) -> tuple[list[Row], dict[str, Any]]:
    """Rows and JSON data for the planner's choice."""
    p, y = _params(args), _length(args, args.y)
    strategies = STRATEGIES if args.strategies is None else tuple(args.strategies.split(","))
    tol = None if args.tolerance is None else _length(args, args.tolerance)
    pairs = declared_pairs(args, p, y)
    pair = None
    if pairs is not None:  # the declared ring's closest neighbours, for the neighbour moves
        pair = min(pairs, key=lambda q: (round(q.phi, 9), q.first))
    best = plan(
        p,
        y,
        tolerance=tol,
        deadline=args.deadline,
        strategies=strategies,
        min_probability=args.min_probability,
        n_sensors=_n_sensors(args),
        neighbour=None if pair is None else (pair.phi, pair.r),
    )
    rows: list[Row] = [
        ("strategy", best.strategy, ""),
        ("time", best.time, "s"),
        _m(args, "tolerance (full width)", best.tolerance),
        ("probability", best.probability, ""),
    ]
    rows += [(f"step {i}", _step_text(args, s), "") for i, s in enumerate(best.steps, 1)]
    if pair is not None:
        rows.append(("neighbour (the closest pair)",
                     f"{_pair_name(pair)}, {math.degrees(pair.phi):g} deg apart", ""))
    data = {
        "strategy": best.strategy,
        "time_s": best.time,
        "tolerance_m": best.tolerance,
        "probability": best.probability,
        "steps": [_step_json(s) for s in best.steps],
    }
    if pair is not None:
        data["neighbour"] = {"sensors": [pair.first, pair.second], "phi_rad": pair.phi,
                             "r_m": pair.r}
    return rows, data
