"""The ``des-robot tolerance`` subcommand: tolerance regions, moves and plans as tables or JSON."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from typing import Any

from des_robot.analysis.tolerance.params import DEFAULT_TEMPERATURE_C
from des_robot.analysis.tolerance.plans import STRATEGIES
from des_robot.cli.tolerance_reports import (
    Handler,
    Row,
    approach_report,
    plan_report,
    region_report,
    ring_report,
    rotate_report,
    sideways_report,
)

__all__ = ["main", "register"]


def _table(rows: Sequence[Row]) -> str:
    cells = [(q, f"{v:.6g}" if isinstance(v, float) else v, u) for q, v, u in rows]
    wq = max(len(q) for q, _, _ in cells)
    wv = max(len(v) for _, v, _ in cells)
    return "\n".join(f"{q:<{wq}}  {v:>{wv}}  {u}".rstrip() for q, v, u in cells)


def _robot(path: str | None) -> Any:
    """The robot of the model file ``path`` (the LABMATE's model when ``None``)."""
    from des_robot.core.loader import load_model

    if path is None:
        from des_robot.paper.inputs import input_file

        path = str(input_file("models", "labmate.py"))
    model = load_model(path)
    if model.robot is None:
        raise ValueError(f"{path}: the model declares no robot (Model(robot=Robot(...))); the "
                         f"tolerance analysis reads its sonar ring and drive")
    return model.robot


def _runner(handler: Handler) -> Callable[[argparse.Namespace], int]:
    def run(args: argparse.Namespace) -> int:
        from des_robot.cli.common import error
        from des_robot.errors import DesRobotError

        try:
            args.robot = _robot(args.model)
            rows, data = handler(args)
        except (ValueError, DesRobotError) as exc:
            return error(exc)
        # every output names the robot it analysed
        rows = [("robot", args.robot.name, ""), *rows]
        data = {"robot": args.robot.name, **data}
        print(json.dumps(data, indent=2) if args.json else _table(rows))
        return 0

    return run


def _common() -> argparse.ArgumentParser:
    parent = argparse.ArgumentParser(add_help=False)
    g = parent.add_argument_group(
        "sensor and robot: the model's robot, changed by these options (lengths in --unit)")
    g.add_argument("--model", metavar="MODEL.py",
                   help="model file whose robot (sonar ring, drive) is analysed (the LABMATE)")
    g.add_argument("--unit", choices=("m", "in"), default="m", help="unit of lengths in and out")
    g.add_argument("--theta", type=float, help="cone half-angle, deg (the model's; 11)")
    g.add_argument("--y-min", type=float, help="minimum range (the model's; 0.15 m)")
    g.add_argument("--y-max", type=float, help="maximum range (the model's; 10.7 m)")
    g.add_argument(
        "--temperature",
        type=float,
        help=f"air temperature, deg C, sets the speed of sound (default: the model's "
             f"speed of sound; {DEFAULT_TEMPERATURE_C:g} deg C gives 343.2 m/s)",
    )
    g.add_argument("--v-r", type=float, help="robot speed, m/s (the model's; 0.3)")
    g.add_argument("--w-r", type=float, help="robot turn rate, rad/s (the model's; 0.785)")
    g.add_argument("--t-d", type=float, help="decision time, s (0.05)")
    g.add_argument("--radius", type=float, help="sonar ring radius (the model's; 0.38 m)")
    g.add_argument("--json", action="store_true", help="print JSON (always SI units)")
    return parent


_COMMANDS: dict[str, tuple[Handler, str, str]] = {
    "region": (region_report, "tolerance region of one reading y", "region 2.0"),
    "approach": (approach_report, "move dy towards the point and read again", "approach 2.0 0.5"),
    "sideways": (
        sideways_report,
        "move dx sideways and read again",
        "sideways 2.0 0.1 --y-new 2.4",
    ),
    "rotate": (rotate_report, "rotate phi degrees and read again", "rotate 2.0 5"),
    "ring": (
        ring_report,
        "combine a reading with its neighbour's on the ring",
        "ring 2.0 --model models/scout.py   |   ring 2.0 --sensors 24",
    ),
    "plan": (
        plan_report,
        "fastest plan to a tolerance, or best plan by a deadline",
        "plan 2.0 --tolerance 0.3   |   plan 2.0 --deadline 3 --min-probability 0.9",
    ),
}


def _arguments(name: str, sp: argparse.ArgumentParser) -> None:
    sp.add_argument("y", type=float, help="the reading (range of the point)")
    if name == "approach":
        sp.add_argument("dy", type=float, help="distance to move towards the point")
    elif name == "sideways":
        sp.add_argument("dx", type=float, help="lateral move, positive to the right")
    elif name == "rotate":
        sp.add_argument("phi", type=float, help="rotation in degrees, positive to the left")
    if name in ("approach", "sideways", "rotate"):
        sp.add_argument("--y-new", type=float, help="the second reading (default: the same point)")
    if name in ("ring", "plan"):
        sp.add_argument("--sensors", type=int,
                        help="analyse an even ring of N sensors instead of the model's ring "
                             "as declared (each neighbouring pair with its own angle)")
    if name == "plan":
        limit = sp.add_mutually_exclusive_group(required=True)
        limit.add_argument("--tolerance", type=float, help="required full width of the region")
        limit.add_argument("--deadline", type=float, help="time limit in s")
        sp.add_argument(
            "--min-probability",
            type=float,
            default=1.0,
            help="smallest acceptable probability of the region (1.0)",
        )
        sp.add_argument("--strategies", help=f"comma-separated subset of {','.join(STRATEGIES)}")


def register(subparsers: Any) -> None:
    """Add the ``tolerance`` subcommand to an argparse ``subparsers`` object.

    Each leaf sets ``func``: call ``args.func(args)`` to run it; it returns the exit code
    (0, or 2 after printing ``error: ...`` to stderr for bad input).
    """
    top = subparsers.add_parser(
        "tolerance",
        help="sonar tolerance analysis (paper, Section 4)",
        description="Sonar tolerance analysis (paper, Section 4).",
    )
    sub = top.add_subparsers(dest="tolerance_command", required=True, metavar="COMMAND")
    parent = _common()
    for name, (handler, summary, example) in _COMMANDS.items():
        sp = sub.add_parser(
            name,
            parents=[parent],
            help=summary,
            description=summary + ".",
            epilog=f"example: des-robot tolerance {example}",
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        _arguments(name, sp)
        sp.set_defaults(func=_runner(handler))


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``des-robot tolerance ARGV...`` and return its exit code.

    Examples
    --------
    >>> main(["region", "2.0"])
    robot                          labmate
    reading y                            2  m
    half-width z = y tan(theta)   0.388761  m
    width 2z                      0.777521  m
    x_min = y_min tan(theta)      0.029157  m
    t_m = 2 y_max / v_s          0.0623907  s
    0
    """
    parser = argparse.ArgumentParser(prog="des-robot")
    register(parser.add_subparsers(dest="command", required=True))
    try:
        args = parser.parse_args(["tolerance", *(sys.argv[1:] if argv is None else argv)])
    except SystemExit as exc:  # argparse already printed usage or help
        return exc.code if isinstance(exc.code, int) else 2
    code: int = args.func(args)
    return code
