"""The report's entries: what the paper shows, regenerated from the model and the scenarios."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from des_robot.core.loader import load_model
from des_robot.diagram import have_dot, table_markdown, write
from des_robot.experiments.run import run_scenario
from des_robot.experiments.timing.grid import Grid, parse_vary
from des_robot.experiments.timing.report import write_report
from des_robot.experiments.timing.runner import load_study
from des_robot.experiments.timing.sweep import sweep
from des_robot.experiments.tolerance import (
    SonarParams,
    measurement_time,
    min_width,
    overlap_start,
)
from des_robot.paper.figures import (
    plot_reaction_cases,
    plot_sensor_groups,
    plot_tolerance_curves,
)
from des_robot.paper.inputs import input_file

__all__ = ["Entry", "model_entries", "optional_entries", "run_entries"]


@dataclass
class Entry:
    """One item of the report: what the paper shows, and ours."""

    title: str
    section: str
    text: str = ""
    images: list[str] = field(default_factory=list)
    markdown: str = ""
    missing: str = ""


def model_entries(out: Path) -> list[Entry]:
    """Figures 13-16, Table 1 and the tolerance figure, from the LABMATE model."""
    model = load_model(input_file("models", "labmate.py"))
    entries = []
    fmt = "svg" if have_dot() else "dot"
    diagram = write(model.automaton, out, fmt)
    write(model.automaton, out, "mermaid")
    results = model.run_checks()
    rows = "\n".join(f"| {r.subject} | {r.check} | {'pass' if r.passed else 'FAIL: ' + r.detail} |"
                     for r in results)
    entries.append(Entry(
        "Figure 13: commands and states", "Section 5.1",
        "The LABMATE's state diagram as `models/labmate.py` declares it; the same automaton "
        "object is enforced by the simulated low-level controller. A change of direction "
        "passes IDLE; BUMP (dashed: uncontrollable) leads to FAULT, which only RESET leaves.",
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
    p = SonarParams()
    entries.append(Entry(
        "Tolerance of a sonar reading", "Sections 3.4 and 4",
        f"Region width 2 y tan(theta) and what moving or combining sensors gains. Best "
        f"tolerance 2 y_min tan(theta) = {min_width(p) * 100:.1f} cm; one measurement takes "
        f"t_m = 2 y_max / v_s = {measurement_time(p) * 1e3:.1f} ms; neighbours on a 24-sonar "
        f"ring start to overlap at {overlap_start(p, 2 * 3.141592653589793 / 24):.2f} m. The "
        f"printed formulas that disagree with the geometry are corrected in docs/tolerance.md.",
        images=[plot_tolerance_curves(out / "tolerance.png").name]))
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
        result = run_scenario(input_file("sim", f"{name}.py"), folder, world=world, seed=seed)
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
            f"circles mark where collision avoidance took over. The server's printout "
            f"begins:",
            images=[f"{folder.name}/trajectory.png"],
            markdown="```\n" + "\n".join(log[:12]) + "\n```\n"))
    return entries


def optional_entries(out: Path, seed: int, progress: Callable[[str], None]) -> list[Entry]:
    """Experiments 3 and 4 and the timing comparison."""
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
    progress("timing comparison (a small sweep)")
    entries.append(_timing_entry(out / "timing"))
    return entries


def _timing_entry(folder: Path) -> Entry:
    """A small sweep of the timing study: 2 replications of 120 s over sensors and processors."""
    path = input_file("sim", "timing.py")
    study = load_study(path)
    axes = parse_vary(["sensors=8,24,48", "processors=1,4", "scheme=centralized,distributed"],
                      schemes=list(study.schemes))
    grid = Grid(path, axes, 2, 120.0)
    result = sweep(grid, folder)
    write_report(study, grid, result.rows, folder)
    return Entry(
        "Timing: distributed against centralized control", "Sections 1 and 5",
        "The paper's central claim, measured: response time (between consecutive executed "
        "commands) and reaction latency (from an obstacle entering the close band to the "
        "avoiding command) as sensors are added, for one central controller and for the "
        "distributed scheme, on 1 and 4 processors (a small sweep: 2 replications of 120 s; "
        "docs/timing.md has the full one and the assumptions). `worst / bound` compares the "
        "longest simulated reaction with the analytic worst case.",
        images=["timing/response_time.png", "timing/reaction_latency.png"],
        markdown=(folder / "summary.md").read_text(encoding="utf-8"))
