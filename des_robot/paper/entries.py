"""The report's entries: what the paper shows, regenerated from the model and the scenarios."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from des_robot.analysis.tolerance import (
    SonarParams,
    measurement_time,
    min_width,
    overlap_start,
)
from des_robot.core.loader import load_model
from des_robot.diagram import have_dot, table_markdown, write
from des_robot.experiments.run import run_scenario
from des_robot.paper.entry import Entry
from des_robot.paper.figures import (
    plot_reaction_cases,
    plot_sensor_groups,
    plot_tolerance_curves,
)
from des_robot.paper.geometry_figures import geometry_entries
from des_robot.paper.inputs import input_file
from des_robot.paper.proved import proved_entry
from des_robot.studies.timing.claim import claim_lines, compare
from des_robot.studies.timing.grid import Grid
from des_robot.studies.timing.report import write_report
from des_robot.studies.timing.runner import load_study
from des_robot.studies.timing.summary import summarize
from des_robot.studies.timing.sweep import sweep

__all__ = ["Entry", "model_entries", "optional_entries", "run_entries"]


def model_entries(out: Path) -> list[Entry]:
    """Figures 3-10, 13-16, Table 1 and the tolerance figures, from the LABMATE model."""
    model = load_model(input_file("models", "labmate.py"))
    entries = geometry_entries(out, model)  # Figures 3-10 and the scene models
    fmt = "svg" if have_dot() else "dot"
    diagram = write(model.automaton, out, fmt, fold_queries=True)
    write(model.automaton, out, "mermaid", fold_queries=True)
    results = model.run_checks()
    rows = "\n".join(f"| {r.subject} | {r.check} | {'pass' if r.passed else 'FAIL: ' + r.detail} |"
                     for r in results)
    entries.append(Entry(
        "Figure 13: commands and states", "Section 5.1",
        "The LABMATE's state diagram as `models/labmate.py` declares it; the same automaton "
        "object is enforced by the simulated low-level controller. A change of direction "
        "passes IDLE; BUMP (dashed: uncontrollable) leads to FAULT, which only RESET leaves. "
        "As in the paper, the queries (READ-SONAR, GET-POSITION), accepted in every state "
        "without changing it, are named in a note instead of drawn as self-loops; "
        "`des-robot render --full` draws every transition.",
        images=[diagram.name] if fmt == "svg" and diagram is not None else [],
        markdown=("" if fmt == "svg" else "(Graphviz's dot is missing: the DOT text is in "
                  "labmate.dot)\n\n")
        + "| object | check | result |\n|---|---|---|\n" + rows + "\n"))
    entries.append(Entry(
        "Figure 14: four logical sensors", "Section 5.2",
        "24 sonars, 15 degrees apart, grouped six to a logical sensor; each reads the closest "
        "obstacle of its group (fusion by minimum).",
        images=[plot_sensor_groups(model, out / "figure14-sensors.png").name]))
    entries.append(Entry(
        "Table 1: reaction control", "Section 5.2",
        "Exactly as printed; c and f are readings below and above 0.6 m (our choice).",
        markdown=table_markdown(model.tables["table1"])))
    entries.append(Entry(
        "Figures 15 and 16: the reaction cases", "Section 5.2",
        "Every close/far combination in FORWARD and BACKWARD and what Table 1 answers. The "
        "first figure shows the turns as printed, which steer towards the close side; the "
        "second the mirrored turns that the simulated collision-avoidance client executes "
        "(docs/simulation.md).",
        images=[plot_reaction_cases(model, "table1", out / "figure15-16-printed.png",
                                    mirror=False).name,
                plot_reaction_cases(model, "table1", out / "figure15-16-mirrored.png",
                                    mirror=True).name]))
    assert model.robot is not None
    p = SonarParams.for_robot(model.robot)
    entries.append(Entry(
        "Tolerance of a sonar reading", "Sections 3.4 and 4",
        f"Region width 2 y tan(theta) and what moving or combining sensors gains. Best "
        f"tolerance 2 y_min tan(theta) = {min_width(p) * 100:.1f} cm; one measurement takes "
        f"t_m = 2 y_max / v_s = {measurement_time(p) * 1e3:.1f} ms; neighbours on a 24-sonar "
        f"ring start to overlap at {overlap_start(p, 2 * 3.141592653589793 / 24):.2f} m. The "
        f"widths are certain in a static scene without noise; the overlaps' probabilities "
        f"assume the echoing point uniform over the union of the two footprints (see the "
        f"scene-model entry). The 20 cm sideways overlap 2 y tan(theta) - 0.2 and the 0.5 m "
        f"approach 2 (y - 0.5) tan(theta) differ by only 2 (0.1 - 0.5 tan(theta)) = "
        f"{2 * (0.1 - 0.5 * math.tan(p.theta)) * 1000:.1f} mm, so their lines lie on top of "
        f"each other (drawn wide and dashed). The printed formulas that disagree with the "
        f"geometry are corrected in docs/tolerance.md.",
        images=[plot_tolerance_curves(out / "tolerance.png", p).name]))
    return entries


def run_entries(out: Path, seed: int, progress: Callable[[str], None]) -> list[Entry]:
    """Figures 17-19: experiments 1 and 2 in the lab and in the hallway."""
    runs = [("Figure 17: experiment 1 in the lab", "experiment1", "lab"),
            ("Figure 18: experiment 1 in the hallway", "experiment1", "hallway"),
            ("Figure 19: experiment 2 in the lab", "experiment2", "lab"),
            ("Figure 19 (hallway): experiment 2 in the hallway", "experiment2", "hallway")]
    entries = []
    for title, name, world in runs:
        progress(f"{name} in the {world}")
        folder = out / f"{name}-{world}"
        result = run_scenario(input_file("sim", f"{name}.py"), folder, world=world, seed=seed,
                              view=True)
        s = result.summary
        goal = (f" The goal was reached at {s['goal_time']:.0f} s." if s["goal_reached"]
                else "")
        log = (folder / "server.log").read_text(encoding="utf-8").splitlines()
        entries.append(Entry(
            title, "Section 5.4",
            f"{s['simulated_time']:.0f} simulated seconds, {s['distance']:.1f} m travelled, "
            f"{s['selections']} selections ({json.dumps(s['commands_selected'])}), "
            f"{s['collisions']} collisions, smallest clearance {s['min_clearance']:.2f} m, "
            f"{s['cells_visited']} cells of 0.5 m visited, {s['contested']} contested and "
            f"{s['held_windows']} held windows, {s['stuck']} stuck episodes."
            f"{goal} The path is coloured by the client whose command was moving the robot; "
            f"circles mark where collision avoidance took over. The replay page below plays "
            f"the run with its decisions (each window's contenders, the winner, the state; "
            f"docs/view.md). The server's printout begins:",
            images=[f"{folder.name}/trajectory.png"],
            links=[(f"replay: {name} in the {world}", f"{folder.name}/view.html")],
            markdown="```\n" + "\n".join(log[:12]) + "\n```\n"))
    return entries


def optional_entries(out: Path, seed: int, progress: Callable[[str], None]) -> list[Entry]:
    """Experiments 3-4, timing, fleet, ablations, dynamic priorities and the deadlock."""
    entries = []
    for name, title, section in [
            ("experiment3", "Experiment 3: monitoring and map building", "Section 5.4 (lost)"),
            ("experiment4", "Experiment 4: a doorway edge within a tolerance",
             "Sections 3.4, 4 and 5.4 (lost)")]:
        path = input_file("sim", f"{name}.py")
        progress(name)
        folder = out / name
        result = run_scenario(path, folder, seed=seed)
        images = [str(Path(p).relative_to(out)) for p in result.extra if p.endswith(".png")]
        tables = [Path(p) for p in result.extra if p.endswith(".md")]
        entries.append(Entry(title, section, "Ours: the paper's text of this experiment is "
                             "lost.", images=images or [f"{name}/trajectory.png"],
                             markdown="\n".join(t.read_text(encoding="utf-8") for t in tables)))
    progress("timing comparison (two small sweeps)")
    entries += _timing_entry(out / "timing")
    from des_robot.paper.fleet import fleet_entries

    entries += fleet_entries(out, seed, progress)
    # issue 23, items 4-7: the ablation of the tuned extras and the dynamic priorities
    from des_robot.paper.ablations import ablation_entries
    from des_robot.paper.priorities import priority_entries

    entries += ablation_entries(progress)
    entries += priority_entries(out, progress)
    # issue 23, item 3: the paper's deadlock held by a supervisor on sensor events
    from des_robot.paper.deadlock import deadlock_entries

    entries += deadlock_entries(out, seed, progress)
    # issue 23: the emergency exit fires (a mover runs into the robot's back)
    from des_robot.paper.emergency import emergency_entries

    entries += emergency_entries(out, seed, progress)
    return entries


TIMING_REPLICATIONS = 5
"""Replications of every grid point of the report's timing sweeps (seeds 0-4)."""
TIMING_UNTIL = 60.0
"""Simulated seconds per run of the report's timing sweeps."""


def _timing_sweep(folder: Path, axes: dict[str, list[Any]]
                  ) -> tuple[Grid, list[dict[str, Any]], list[dict[str, Any]]]:
    """One of the report's timing sweeps over ``axes``, its summary and plots in ``folder``.

    Returns the grid, the runs' rows and the summary's entries.
    """
    path = input_file("sim", "timing.py")
    study = load_study(path)
    grid = Grid(path, axes, TIMING_REPLICATIONS, TIMING_UNTIL)
    result = sweep(grid, folder)
    write_report(study, grid, result.rows, folder)
    return grid, result.rows, summarize(result.rows, grid.axes)


def _timing_entry(folder: Path) -> list[Entry]:
    """The timing study in two sweeps: equal hardware first, then more processors.

    The second sweep runs the distributed scheme only: the central controller is one
    process, so 4 processors change nothing for it, and its rows are the first sweep's.
    """
    grid, equal_rows, equal = _timing_sweep(folder, {
        "sensors": [8, 24, 48], "processors": [1], "io": ["serial", "parallel"],
        "scheme": ["centralized", "distributed"]})
    more_folder = folder.parent / f"{folder.name}-processors"
    more_grid, more_rows, _ = _timing_sweep(more_folder, {
        "sensors": [8, 24, 48], "processors": [4], "io": ["serial", "parallel"],
        "scheme": ["distributed"]})
    # one table and plot: the central controller (on its one processor) beside the
    # distributed scheme on 4, each labelled with its processors
    labels = {("centralized", 1): "centralized, 1 processor",
              ("distributed", 4): "distributed, 4 processors"}
    rows = [{**r, "params": {**r["params"], "scheme": labels[key], "processors": 4}}
            for r in (*equal_rows, *more_rows)
            if (key := (r["params"]["scheme"], r["params"]["processors"])) in labels]
    names = (labels[("centralized", 1)], labels[("distributed", 4)])
    combined = Grid(more_grid.scenario, {**more_grid.axes, "scheme": list(labels.values())},
                    more_grid.replications, more_grid.until)
    write_report(load_study(grid.scenario), combined, rows, more_folder)
    more = summarize(rows, combined.axes)
    n = max(grid.axes["sensors"])
    collided = sum(e["runs_with_collisions"] for e in equal)
    runs = sum(e["replications"] for e in equal)
    worst = [f"{io} I/O {compare(equal, 'reaction_latency', 'max', n, io=io)}"
             for io in ("serial", "parallel")]
    second = [f"With {io} I/O at {n} transducers: reaction latency (mean) "
              f"{compare(more, 'reaction_latency', 'mean', n, io=io, names=names)}."
              for io in ("serial", "parallel")]
    more_collided = sum(e["runs_with_collisions"] for e in more)
    caveat = (f" {collided} of the {runs} runs collided (ringed in the plots; the "
              f"collisions column): 8 transducers leave gaps between the cones."
              if collided else f" None of the {runs} runs collided.")
    common = (f"{TIMING_REPLICATIONS} replications (seeds 0-{TIMING_REPLICATIONS - 1}) of "
              f"{TIMING_UNTIL:g} s in the lab per grid point; ± is the half-width of a 95 % "
              f"confidence interval (Student's t). Both schemes read the same transducers "
              f"the same way: in the ring's firing order, after a fresh echo, over one "
              f"serial link that every reader shares or over parallel links, the one I/O "
              f"parameter of the run (docs/timing.md has a larger sweep).")
    verdicts = " ".join(claim_lines(equal, grid.axes))
    proved = proved_entry(grid.scenario, equal_rows)
    return [
        Entry("Timing on equal hardware: distributed against centralized control",
              "Sections 1 and 5",
              "The paper's claim that a central controller becomes a bottleneck as sensors "
              "are added, while the response to obstacles must stay fast, tested on equal "
              "hardware: both schemes on one processor, with serial and with parallel I/O "
              "(the claim, as tested, is stated under the table). " + verdicts
              + f" Each run's longest reaction at N = {n}, mean over the runs: "
              + "; ".join(worst) + ". "
              + common + caveat
              + " `worst / bound` compares the longest simulated wait with the analytic "
              "worst case.",
              images=[f"{folder.name}/response_time.png",
                      f"{folder.name}/reaction_latency.png"],
              markdown=(folder / "summary.md").read_text(encoding="utf-8")),
        Entry("Timing with more processors for the distributed scheme", "Sections 1 and 5",
              "The second result: the distributed scheme on a pool of 4 processors, which "
              "only it can use (six processes), beside the central controller, which is one "
              "process and runs as on one processor (its rows are the first sweep's). "
              + " ".join(second) + " " + common
              + (f" {more_collided} runs collided." if more_collided else ""),
              images=[f"{more_folder.name}/response_time.png",
                      f"{more_folder.name}/reaction_latency.png"],
              markdown=(more_folder / "summary.md").read_text(encoding="utf-8")),
        proved,
    ]
