"""``des-robot paper``: regenerate the paper's figures and tables, and what it promised.

Writes ``DIR/index.html`` and its Markdown twin ``DIR/index.md``; each entry names the section
of the paper it answers. Parts whose code is not there yet are listed as missing, not faked.
"""

from __future__ import annotations

import argparse
import contextlib
import html
import importlib
import io
import json
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Entry", "build", "register"]

ROOT = Path(__file__).resolve().parent.parent.parent


@dataclass
class Entry:
    """One item of the report: what the paper shows, and ours."""

    title: str
    section: str
    text: str = ""
    images: list[str] = field(default_factory=list)
    markdown: str = ""
    missing: str = ""


def _repo_file(*parts: str) -> Path:
    """A file of the repository (models/, sim/), or of the current directory if not found."""
    here = ROOT.joinpath(*parts)
    return here if here.exists() else Path.cwd().joinpath(*parts)


def _model_entries(out: Path) -> list[Entry]:
    from des_robot.diagram import have_dot, write
    from des_robot.loader import load_model
    from des_robot.paper.figures import (
        plot_reaction_cases,
        plot_sensor_groups,
        plot_tolerance_curves,
    )

    model = load_model(_repo_file("models", "labmate.py"))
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
        markdown=model.tables["table1"].to_markdown()))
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
    from des_robot.tolerance import SonarParams, measurement_time, min_width, overlap_start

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


def _run_entries(out: Path, seed: int, progress: Callable[[str], None]) -> list[Entry]:
    from des_robot.cli_run import run_scenario

    runs = [("Figure 17: experiment 1 in the lab", "experiment1", "lab"),
            ("Figure 18: experiment 1 in the hallway", "experiment1", "hallway"),
            ("Figure 19: experiment 2 in the lab", "experiment2", "lab"),
            ("Figure 19 (hallway): experiment 2 in the hallway", "experiment2", "hallway")]
    entries = []
    for title, name, world in runs:
        progress(f"{name} in the {world}")
        folder = out / f"{name}-{world}"
        result = run_scenario(_repo_file("sim", f"{name}.py"), folder, world=world, seed=seed)
        s = result.summary
        goal = (f" The goal was reached at {s['goal_time']:.0f} s." if s["goal_reached"]
                else "")
        log = (folder / "server.log").read_text(encoding="utf-8").splitlines()
        entries.append(Entry(
            title, "Section 5.4",
            f"{s['simulated_time']:.0f} simulated seconds, {s['distance']:.1f} m travelled, "
            f"{s['selections']} selections ({json.dumps(s['commands_selected'])}), "
            f"{s['collisions']} collisions, smallest clearance {s['min_clearance']:.2f} m."
            f"{goal} The path is coloured by the client whose command was moving the robot; "
            f"circles mark where collision avoidance took over. The server's printout "
            f"begins:",
            images=[f"{folder.name}/trajectory.png"],
            markdown="```\n" + "\n".join(log[:12]) + "\n```\n"))
    return entries


def _optional_entries(out: Path, seed: int, progress: Callable[[str], None]) -> list[Entry]:
    """Experiments 3 and 4 and the timing comparison, when their code exists."""
    entries = []
    for name, title, section in [
            ("experiment3", "Experiment 3: monitoring and map building", "Section 5.4 (lost)"),
            ("experiment4", "Experiment 4: a doorway edge within a tolerance",
             "Sections 3.4, 4 and 5.4 (lost)")]:
        path = _repo_file("sim", f"{name}.py")
        if not path.exists():
            entries.append(Entry(title, section, missing=f"{path.name} does not exist yet"))
            continue
        from des_robot.cli_run import run_scenario

        progress(name)
        folder = out / name
        result = run_scenario(path, folder, seed=seed)
        images = [str(Path(p).relative_to(out)) for p in result.extra if p.endswith(".png")]
        tables = [Path(p) for p in result.extra if p.endswith(".md")]
        entries.append(Entry(title, section, "Ours: the paper's text of this experiment is "
                             "lost.", images=images or [f"{name}/trajectory.png"],
                             markdown="\n".join(t.read_text(encoding="utf-8") for t in tables)))
    study = _repo_file("sim", "timing.py")
    try:
        importlib.import_module("des_robot.timing.cli")
    except ModuleNotFoundError:
        entries.append(Entry("Timing: distributed against centralized control",
                             "Sections 1 and 5", missing="the timing analysis is not there yet"))
        return entries
    progress("timing comparison (a small sweep)")
    folder = out / "timing"
    from des_robot.cli import main

    argv = ["timing", str(study), "--vary", "sensors=8,24,48", "--vary", "processors=1,4",
            "--vary", "scheme=centralized,distributed", "--replications", "2",
            "--until", "120", "--out", str(folder)]
    with contextlib.redirect_stdout(io.StringIO()):  # the report shows the table itself
        code = main(argv)
    if code != 0:
        entries.append(Entry("Timing: distributed against centralized control",
                             "Sections 1 and 5", missing="the timing sweep failed"))
        return entries
    entries.append(Entry(
        "Timing: distributed against centralized control", "Sections 1 and 5",
        "The paper's central claim, measured: response time (between consecutive executed "
        "commands) and reaction latency (from an obstacle entering the close band to the "
        "avoiding command) as sensors are added, for one central controller and for the "
        "distributed scheme, on 1 and 4 processors (a small sweep: 2 replications of 120 s; "
        "docs/timing.md has the full one and the assumptions). `worst / bound` compares the "
        "longest simulated reaction with the analytic worst case.",
        images=["timing/response_time.png", "timing/reaction_latency.png"],
        markdown=(folder / "summary.md").read_text(encoding="utf-8")))
    return entries


def _markdown(entries: list[Entry], elapsed: float) -> str:
    lines = ["# The paper, regenerated", "",
             "Everything the paper shows, and what it promised, regenerated by des-robot from "
             "`models/labmate.py` and the scenarios in `sim/`. Each entry names the section of "
             f"the paper it answers. Built in {elapsed:.0f} s.", ""]
    for e in entries:
        lines += [f"## {e.title}", "", f"*Paper: {e.section}*", ""]
        if e.missing:
            lines += [f"**Not available yet:** {e.missing}.", ""]
            continue
        if e.text:
            lines += [e.text, ""]
        lines += [f"![{e.title}]({img})" for img in e.images]
        if e.images:
            lines.append("")
        if e.markdown:
            lines += [e.markdown, ""]
    return "\n".join(lines) + "\n"


def _html(entries: list[Entry], elapsed: float) -> str:
    body = ["<h1>The paper, regenerated</h1>",
            f"<p>Each entry names the section of the paper it answers. Built in "
            f"{elapsed:.0f} s.</p>"]
    for e in entries:
        body.append(f"<h2>{html.escape(e.title)}</h2><p><em>Paper: "
                    f"{html.escape(e.section)}</em></p>")
        if e.missing:
            body.append(f"<p><strong>Not available yet:</strong> {html.escape(e.missing)}.</p>")
            continue
        if e.text:
            body.append(f"<p>{html.escape(e.text)}</p>")
        body += [f'<p><img src="{html.escape(img)}" alt="{html.escape(e.title)}" '
                 f'style="max-width:100%"></p>' for img in e.images]
        if e.markdown:
            body.append(_md_block(e.markdown))
    style = ("body{font-family:sans-serif;max-width:72em;margin:2em auto;line-height:1.4}"
             "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px}"
             "pre{background:#f6f6f6;padding:0.5em;overflow-x:auto}")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>des-robot: the paper"
            f"</title><style>{style}</style></head><body>{''.join(body)}</body></html>\n")


def _md_block(text: str) -> str:
    """The small Markdown the entries use (tables, code blocks, paragraphs) as HTML."""
    out: list[str] = []
    table: list[list[str]] = []
    code: list[str] | None = None
    for line in text.splitlines():
        if line.startswith("```"):
            if code is None:
                code = []
            else:
                out.append("<pre>" + html.escape("\n".join(code)) + "</pre>")
                code = None
            continue
        if code is not None:
            code.append(line)
        elif line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if not all(set(c) <= {"-", ":"} for c in cells):
                table.append(cells)
        else:
            if table:
                out.append(_table(table))
                table = []
            if line.strip():
                out.append(f"<p>{html.escape(line.lstrip('# '))}</p>")
    if table:
        out.append(_table(table))
    return "".join(out)


def _table(rows: list[list[str]]) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                   for r in rows[1:])
    return f"<table><tr>{head}</tr>{body}</table>"


def build(out: str | Path, *, seed: int = 0,
          progress: Callable[[str], None] = lambda step: None) -> Path:
    """Regenerate everything into ``out``; return the path of ``index.html``."""
    start = time.perf_counter()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    entries: list[Entry] = []
    progress("model, figures 13-16, tolerance")
    entries += _model_entries(folder)
    entries += _run_entries(folder, seed, progress)
    entries += _optional_entries(folder, seed, progress)
    elapsed = time.perf_counter() - start
    (folder / "index.md").write_text(_markdown(entries, elapsed), encoding="utf-8")
    index = folder / "index.html"
    index.write_text(_html(entries, elapsed), encoding="utf-8")
    return index


def _cmd_paper(args: argparse.Namespace) -> int:
    from des_robot.errors import DesRobotError

    def say(step: str) -> None:
        if sys.stderr.isatty():
            print(f"  {step} ...", file=sys.stderr)

    try:
        index = build(args.out, seed=args.seed, progress=say)
    except (DesRobotError, ValueError, OSError) as exc:
        from des_robot.cli import error

        return error(exc)
    print(f"report: {index} (and {index.with_suffix('.md')})")
    return 0


def register(sub: Any) -> None:
    """Add ``paper`` to the top-level parser."""
    p = sub.add_parser(
        "paper", help="regenerate the paper's figures, tables and experiments into a report",
        description="Regenerate everything the paper shows (Figure 13's state diagram, "
                    "Figure 14's sensor groups, Table 1 and its cases, the experiments' "
                    "trajectories, the tolerance analysis, the timing comparison) into "
                    "DIR/index.html and DIR/index.md, naming for each the paper's section.",
        epilog="example:\n  des-robot paper --out out/paper",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="out/paper", help="output directory (default: out/paper)")
    p.add_argument("--seed", type=int, default=0, help="seed of every run (default: 0)")
    p.set_defaults(func=_cmd_paper)
