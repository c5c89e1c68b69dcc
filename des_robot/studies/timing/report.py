"""The report of a sweep: its summary tables, headed by its assumptions, and its two plots."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from des_robot.studies.timing.assumptions import assumptions
from des_robot.studies.timing.grid import Grid
from des_robot.studies.timing.plots import plot_metric
from des_robot.studies.timing.runner import Study
from des_robot.studies.timing.summary import summarize, write_summary

__all__ = ["write_report"]


def write_report(study: Study, grid: Grid, rows: list[dict[str, Any]], out: Path) -> list[Path]:
    """Write a sweep's ``summary.md``, ``summary.json`` and its two plots into ``out``.

    The summary is headed by the sweep's stated assumptions; returns the paths written.
    """
    entries = summarize(rows, grid.axes)
    notes = assumptions(study, grid)
    header = "Assumptions:\n\n" + "\n".join(f"- {n}" for n in notes)
    paths = write_summary(entries, grid.axes, out, header=header)
    name = study.scenario.name
    paths.append(plot_metric(entries, grid.axes, "response_time", out / "response_time.png",
                             title=f"{name}: response time (time between executed commands)",
                             notes=notes))
    paths.append(plot_metric(entries, grid.axes, "reaction_latency",
                             out / "reaction_latency.png",
                             title=f"{name}: reaction latency (close onset ahead to avoiding "
                                   f"command)", notes=notes))
    return paths
