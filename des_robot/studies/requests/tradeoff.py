"""Experiment 4's outputs: the table per (tolerance, strategy) and the time-accuracy plot."""

from __future__ import annotations

import statistics
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from des_robot.trace.figures import new_figure, save_figure

__all__ = ["plot_tradeoff", "table", "table_markdown"]

COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")


def _mean(values: Iterable[float]) -> float | None:
    got = list(values)
    return statistics.fmean(got) if got else None


def table(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Aggregate sweep rows per (tolerance, config), in the order they first appear.

    Each entry: counts (runs, answered, refused, failed), the strategies the planner chose,
    mean promised probability, mean predicted (planner), expected (planner plus this robot's
    worst-case overheads) and simulated time (s), outcome counts, how
    often the corner lay in the claimed region and how often the request was met, and the
    mean and largest distance from the estimate to the corner (m).
    """
    groups: dict[tuple[float, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["tolerance"], r["config"]), []).append(r)
    out = []
    for (tol, cfg), rs in groups.items():
        ok = [r for r in rs if r["status"] == "answered"]
        errors = [r["edge_error"] for r in ok]
        refused = [r for r in rs if r["status"] == "refused"]
        out.append({
            "tolerance": tol, "config": cfg, "runs": len(rs), "answered": len(ok),
            "refused": len(refused), "failed": sum(r["status"] == "failed" for r in rs),
            "refusal": refused[0]["reason"].split(": ", 1)[-1] if refused else None,
            "strategies": dict(Counter(r["strategy"] for r in ok)),
            "probability": _mean(r["promised_probability"] for r in ok),
            "predicted_time": _mean(r["predicted_time"] for r in ok),
            "expected_time": _mean(r["expected_time"] for r in ok),
            "time": _mean(r["time"] for r in ok),
            "outcomes": dict(Counter(r["outcome"] for r in ok)),
            "in_region": sum(bool(r["within"]) for r in ok),
            "met": sum(bool(r["met"]) for r in ok),
            "error_mean": _mean(errors), "error_max": max(errors) if errors else None,
            "claimed_width": _mean(r["claimed_width"] for r in ok),
        })
    return out


def _f(value: float | None, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def table_markdown(entries: Sequence[dict[str, Any]], *, title: str, notes: str = "") -> str:
    """The table as Markdown: one line per (tolerance, config)."""
    lines = [f"# {title}", ""]
    if notes:
        lines += [notes, ""]
    lines += ["| tolerance (m) | strategy | answered | p promised | predicted (s) | expected (s) "
              "| simulated (s) | same / farther / nearer | corner in region | met "
              "| error to edge, mean / max (m) |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in entries:
        o = e["outcomes"]
        name = e["config"]
        if e["strategies"] and set(e["strategies"]) != {name}:
            name += " (" + ", ".join(f"{k} {v}" for k, v in sorted(e["strategies"].items())) + ")"
        answered = f"{e['answered']}/{e['runs']}"
        if e["refused"]:
            answered += f", {e['refused']} refused"
        if e["failed"]:
            answered += f", {e['failed']} failed"
        if not e["answered"]:
            lines.append(f"| {e['tolerance']:g} | {name} | 0/{e['runs']}: {e['refusal']} "
                         f"| | | | | | | | |")
            continue
        lines.append(
            f"| {e['tolerance']:g} | {name} | {answered} | {_f(e['probability'], '.2f')} | "
            f"{_f(e['predicted_time'], '.2f')} | {_f(e['expected_time'], '.2f')} | "
            f"{_f(e['time'], '.2f')} | "
            f"{o.get('same', 0)} / {o.get('farther', 0)} / {o.get('nearer', 0)} | "
            f"{e['in_region']}/{e['answered']} | {e['met']}/{e['answered']} | "
            f"{_f(e['error_mean'], '.3f')} / {_f(e['error_max'], '.3f')} |")
    return "\n".join(lines) + "\n"


def plot_tradeoff(entries: Sequence[dict[str, Any]], paths: Iterable[Path], *,
                  title: str = "") -> list[Path]:
    """The time-accuracy trade-off: predicted (promise) and simulated (achieved) per strategy.

    Left: the planner's promise, predicted time against half the promised tolerance. Right:
    what the simulation achieved, mean simulated time against the mean distance from the
    estimate to the doorway's edge (bars from the mean to the largest). One colour per
    strategy, one point per requested tolerance.
    """
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    fig = new_figure(12, 5.4)
    left, right = fig.subplots(1, 2, sharey=True)
    configs = list(dict.fromkeys(e["config"] for e in entries))
    for k, cfg in enumerate(configs):
        colour = COLOURS[k % len(COLOURS)]
        mine = sorted((e for e in entries if e["config"] == cfg and e["answered"]),
                      key=lambda e: -e["tolerance"])
        if not mine:
            continue
        left.plot([e["predicted_time"] for e in mine], [e["tolerance"] / 2 for e in mine],
                  "o--", color=colour, mfc="none", label=cfg)
        t = [e["time"] for e in mine]
        err = [e["error_mean"] for e in mine]
        up = [e["error_max"] - e["error_mean"] for e in mine]
        right.errorbar(t, err, yerr=[[0.0] * len(up), up], fmt="o-", color=colour, capsize=2,
                       elinewidth=0.8, label=cfg)
    ticks = [0.1, 0.2, 0.5, 1, 2, 5, 10, 20]
    for ax, what in ((left, "predicted"), (right, "simulated (mean)")):
        ax.set_xscale("log")
        ax.xaxis.set_major_locator(FixedLocator(ticks))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel(f"{what} time to answer (s)")
        ax.grid(True, which="major", alpha=0.3)
    left.set_ylabel("error (m)")
    left.set_title("promised: half the tolerance, at the predicted time", fontsize=10)
    right.set_title("achieved: estimate to doorway edge (mean, bar to max)", fontsize=10)
    left.legend(fontsize=8, loc="upper right")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, paths)
