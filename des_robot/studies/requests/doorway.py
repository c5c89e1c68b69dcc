"""Experiment 4's frame: robot placements facing a doorway's edge, and the sweep over them.

The target is a door jamb's corner, the edge of a doorway (paper, Section 4: "we would like
to locate edges and door ways within a reasonable tolerance"). A placement puts the robot
so that one transducer looks squarely at the wall, its axis inside the doorway at a lateral
distance ``offset`` from the jamb: the nearest surface point in its cone is then the corner
itself, and a request for "the point this transducer sees" locates the edge.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from des_robot.analysis.tolerance import STRATEGIES
from des_robot.core.model import Model
from des_robot.errors import one_of
from des_robot.experiments.recipes import ClientRecipe
from des_robot.geometry import Pose, SonarRing, World, footprint
from des_robot.studies.requests.spec import Request
from des_robot.studies.requests.trial import run_request

__all__ = ["CONFIGS", "Config", "Placement", "jambs", "placement", "placements", "sweep"]


@dataclass(frozen=True)
class Config:
    """A strategy choice for the sweep: a name, the strategies allowed, the probability floor."""

    name: str
    strategies: tuple[str, ...]
    min_probability: float


CONFIGS: tuple[Config, ...] = (
    Config("approach", ("approach",), 1.0),
    Config("sideways", ("sideways",), 0.1),
    Config("rotate", ("rotate",), 0.1),
    Config("neighbour", ("neighbour",), 0.1),
    Config("approach+sideways", ("approach+sideways",), 0.1),
    Config("approach+rotate", ("approach+rotate",), 0.1),
    Config("approach+neighbour", ("approach+neighbour",), 0.1),
    Config("planner's choice", STRATEGIES, 0.1),
)
"""Experiment 4's strategies: each alone, and the planner choosing among all of them."""


@dataclass(frozen=True)
class Placement:
    """A robot pose from which ``transducer`` sees the jamb corner ``corner`` first."""

    jamb: str
    """``"west"`` or ``"east"``."""
    corner: tuple[float, float]
    """The jamb's corner, the target (m)."""
    range: float
    """Distance from the transducer to the wall's face (m)."""
    offset: float
    """The corner's lateral coordinate in the transducer's frame (m, + right)."""
    start: Pose
    """The robot's pose."""
    transducer: int
    """The transducer looking at the wall."""


def jambs(world: World) -> dict[str, tuple[float, float]]:
    """The doorway's two corners facing the robot, from the obstacles ``wall-west``/``wall-east``.

    Raises
    ------
    ValueError
        If the world lacks either wall (the message names the missing one).
    """
    west = world.obstacle("wall-west").polygon.bounds
    east = world.obstacle("wall-east").polygon.bounds
    return {"west": (west[2], west[1]), "east": (east[0], east[1])}


def placement(world: World, ring: SonarRing, jamb: str, distance: float, offset: float, *,
              transducer: int = 0) -> Placement:
    """The robot pose whose ``transducer`` looks north at the wall, ``offset`` from the jamb.

    ``offset`` > 0 is how far into the doorway the axis passes the corner.

    Raises
    ------
    ValueError
        For an unknown jamb, an offset outside the cone at that distance, or a pose that
        puts the robot inside an obstacle.
    """
    corners = jambs(world)
    if jamb not in corners:
        raise ValueError(one_of("jamb", jamb, sorted(corners)))
    half = distance * math.tan(ring.theta)
    if not 0 < offset < half:
        raise ValueError(f"offset {offset:g} m must be in (0, {half:.4g}) m: the corner must "
                         f"lie inside the cone at distance {distance:g} m")
    cx, cy = corners[jamb]
    ax = cx + offset if jamb == "west" else cx - offset
    axis = math.pi / 2
    heading = axis - float(ring.angles[transducer])
    if ring.mounts is not None:  # declared poses: put that transducer's mount point there
        mx, my, _ = ring.mounts[transducer]
        c, s = math.cos(heading), math.sin(heading)
        start = Pose(ax - (c * mx - s * my), cy - distance - (s * mx + c * my), heading)
    else:
        start = Pose(ax - ring.mount_radius * math.cos(axis),
                     cy - distance - ring.mount_radius * math.sin(axis), heading)
    if not world.contains_free(footprint(start)):
        raise ValueError(f"placement at ({start.x:.3g}, {start.y:.3g}) puts the robot inside an "
                         f"obstacle or outside world {world.name!r}")
    lateral = -offset if jamb == "west" else offset
    return Placement(jamb, (cx, cy), distance, lateral, start, transducer)


def placements(world: World, ring: SonarRing, count: int, rng: np.random.Generator, *,
               distances: tuple[float, float] = (1.8, 2.5), transducer: int = 0
               ) -> list[Placement]:
    """``count`` placements: jamb, distance and offset drawn uniformly (offset over the cone).

    Uniform offsets over the cone's footprint are the only thing the first reading tells
    about where the corner is.
    """
    out = []
    for _ in range(count):
        jamb = "west" if rng.random() < 0.5 else "east"
        d = float(rng.uniform(*distances))
        half = d * math.tan(ring.theta)
        out.append(placement(world, ring, jamb, d, float(rng.uniform(0.02, 0.98)) * half,
                             transducer=transducer))
    return out


def _row(cfg: Config, tol: float, place: Placement, trial: Any) -> dict[str, Any]:
    r = trial.record
    row: dict[str, Any] = {"config": cfg.name, "tolerance": tol, "jamb": place.jamb,
                           "range": place.range, "offset": place.offset,
                           "retries": trial.retries}
    if r is None:
        row.update(status="refused" if trial.cause == "infeasible" else "failed",
                   cause=trial.cause, reason=trial.failure)
        return row
    target = place.corner
    est = r["estimate"]
    row.update(status="answered", strategy=r["strategy"], outcome=r["outcome"],
               predicted_time=r["predicted_time"], expected_time=r["expected_time"],
               time=r["time"],
               promised_tolerance=r["promised_tolerance"],
               promised_probability=r["promised_probability"],
               claimed_width=r["region"]["span"], error=r["error"], within=r["within"],
               met=r["met"], edge_error=math.hypot(est[0] - target[0], est[1] - target[1]),
               first_is_corner=r["first_truth"] is not None and math.hypot(
                   r["first_truth"][0] - target[0], r["first_truth"][1] - target[1]) < 1e-6)
    return row


def sweep(model: Model, world: World, ring: SonarRing, places: Sequence[Placement],
          tolerances: Sequence[float], configs: Sequence[Config] = CONFIGS, *,
          standoff: float | None = None, seed: int = 0,
          progress: Callable[[int], None] | None = None,
          avoidance: bool | ClientRecipe = True) -> list[dict[str, Any]]:
    """Run every (tolerance, config) from every placement; one row per run.

    Each run is a fresh simulation with collision avoidance and one request for the
    placement's transducer (``avoidance``: as :func:`~des_robot.studies.requests.trial.
    run_request` takes it). Rows hold the outcome, the predicted and simulated time, the
    true error (to the nearest point in the claimed cone) and ``edge_error``, the distance
    from the estimate to the jamb's corner.
    """
    rows = []
    n = 0
    for tol in tolerances:
        for cfg in configs:
            for i, place in enumerate(places):
                req = Request(place.transducer, tolerance=tol, strategies=cfg.strategies,
                              min_probability=cfg.min_probability, standoff=standoff,
                              label=f"{cfg.name} {tol:g} m #{i}")
                trial = run_request(model, world, place.start, req, seed=seed + i,
                                    avoidance=avoidance)
                rows.append(_row(cfg, tol, place, trial))
                n += 1
                if progress is not None:
                    progress(n)
    return rows
