"""Experiment 4 (ours; the paper's text of it is lost): locate a doorway's edge within a
requested tolerance, for several tolerances and strategies, with collision avoidance running.

The robot faces a doorway; one transducer looks squarely at the wall with its axis inside
the doorway, so the nearest point in its cone is a door jamb's corner: the doorway's edge.
A logical-sensor request asks for that point within a tolerance; the tolerance planner
chooses the moves (approach, sideways, rotate, the neighbour's reading, or an approach
followed by one of them), which go through the server with priority 3, below collision
avoidance's 1. When an approach meets an edge the request turns a little either way and
reads again to tell which side strip holds it (the paper's Section 4.1). The main run makes
three requests in turn; the report then sweeps tolerances x strategies over placements and
writes experiment4.md/.json and tradeoff.png.

    des-robot run sim/experiment4.py
"""

import json
from pathlib import Path

import numpy as np

from des_robot import Scenario, collision_avoidance
from des_robot.core.loader import load_file
from des_robot.studies.requests import Request
from des_robot.studies.requests.doorway import CONFIGS, placements, sweep
from des_robot.studies.requests.recipes import request_report, requests
from des_robot.studies.requests.tradeoff import plot_tradeoff, table, table_markdown

TUNED = load_file(Path(__file__).parent / "tuned.py").TUNED
"""Collision avoidance's tuned figures (sim/tuned.py), as in experiment 1."""

# Collision avoidance calls a side "close" below 0.6 m (0.05 m hysteresis); keeping the
# measuring transducer 0.7 m from the point keeps the request's approach out of its way.
STANDOFF = 0.7
TOLERANCES = (0.6, 0.4, 0.25)
PLACEMENTS = 8
PLACEMENT_SEED = 4

REQUESTS = [
    Request(0, tolerance=0.6, standoff=STANDOFF, label="edge within 0.6 m"),
    Request(0, tolerance=0.35, min_probability=0.1, standoff=STANDOFF,
            label="edge within 0.35 m, p >= 0.1"),
    Request(0, deadline=1.0, standoff=STANDOFF, label="edge within 1 s"),
]


def sweep_report(prepared, out):
    """Sweep tolerances x strategies over placements; write the table and the plot."""
    world, model, ring = prepared.world, prepared.model, prepared.sim.ring
    places = placements(world, ring, PLACEMENTS, np.random.default_rng(PLACEMENT_SEED))
    rows = sweep(model, world, ring, places, TOLERANCES, CONFIGS, standoff=STANDOFF,
                 seed=prepared.sim.seed, avoidance=collision_avoidance(**TUNED))
    entries = table(rows)
    notes = (f"{PLACEMENTS} placements (seed {PLACEMENT_SEED}) facing a jamb of the doorway "
             f"in world {world.name!r}, transducer 0 at 1.8-2.5 m from the wall, the corner "
             f"uniformly across its cone; collision avoidance running; standoff {STANDOFF} m. "
             "Times are from the request to its answer. 'corner in region': the jamb's "
             "corner lies in the region the request claims; 'met': it does and the estimate "
             "is within half the requested tolerance of it. After an approach meets an edge "
             "the request turns a little left and right to tell which strip holds it "
             "(docs/experiments34.md, Section 2).")
    md = out / "experiment4.md"
    md.write_text(table_markdown(entries, title="Experiment 4: locating a doorway's edge",
                                 notes=notes), encoding="utf-8")
    js = out / "experiment4.json"
    js.write_text(json.dumps({"tolerances": TOLERANCES, "standoff": STANDOFF,
                              "placements": PLACEMENTS, "table": entries, "runs": rows},
                             indent=1) + "\n", encoding="utf-8")
    png = plot_tradeoff(entries, [out / "tradeoff.png"],
                        title="Experiment 4: time against accuracy when locating a doorway edge")
    return [md, js, *png]


scenario = Scenario(
    name="experiment4",
    description="logical-sensor requests locating a doorway edge, with collision avoidance",
    model="../models/labmate.py",
    world="doorway",
    start="start",
    clients=[collision_avoidance(**TUNED), requests(REQUESTS, end_run=True)],
    until=120.0,
    seed=0,
    reports=[request_report, sweep_report],
)
