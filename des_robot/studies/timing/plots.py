"""Plots of a sweep: response time and reaction latency against the varied parameter.

One panel per combination of the other varied parameters (e.g. per number of processors),
one line per scheme with 95 % confidence intervals over the replications as error bars;
grid points where some run collided are ringed and labelled with how many runs of how many;
the confidence level and the assumptions are written below the panels. matplotlib is
imported only here.
"""

from __future__ import annotations

import itertools
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from des_robot.studies.timing.stats import CONFIDENCE
from des_robot.trace.figures import new_figure

__all__ = ["plot_metric", "x_axis"]

COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")
LABELS = {"sensors": "number of transducers N", "processors": "processors K",
          "read_time": "read time per transducer (s)",
          "interpret_time": "interpretation time per transducer (s)"}


def x_axis(axes: dict[str, list[Any]]) -> str:
    """The parameter to plot against.

    The number of sensors if it varies, else the first varied number, else the number of
    sensors.

    Examples
    --------
    >>> x_axis({"scheme": ["a", "b"], "processors": [1, 2], "sensors": [24]})
    'processors'
    """
    numeric = [k for k, v in axes.items() if k not in ("scheme", "world", "io") and len(v) > 1]
    if "sensors" in numeric:
        return "sensors"
    return numeric[0] if numeric else "sensors"


def plot_metric(entries: Sequence[dict[str, Any]], axes: dict[str, list[Any]], metric: str,
                path: Path, *, title: str, notes: Sequence[str] = ()) -> Path:
    """Draw ``metric`` (``response_time`` or ``reaction_latency``) of a summary into ``path``.

    Solid lines are the mean over replications of each run's mean, with 95 % confidence
    intervals; dashed lines each run's 95th percentile (averaged); for the reaction latency,
    dotted lines are the worst run's maximum and dash-dotted ones the analytic bound. A grid
    point where some run collided is ringed in the scheme's colour and labelled
    ``runs collided / runs``.
    """
    x = x_axis(axes)
    reps = sorted({int(e["replications"]) for e in entries})
    notes = [f"Error bars: {CONFIDENCE * 100:g} % confidence intervals of the mean over "
             f"{'-'.join(str(r) for r in (reps[:1] + reps[-1:] if len(reps) > 1 else reps))} "
             f"replications (Student's t, two-sided). Ringed points: some run there collided "
             f"(label: runs that collided / runs).", *notes]
    schemes = list(axes.get("scheme", []))
    panel_keys = [k for k, v in axes.items() if k not in (x, "scheme") and len(v) > 1]
    panels = [dict(zip(panel_keys, c, strict=True))
              for c in itertools.product(*(axes[k] for k in panel_keys))] or [{}]
    width = 4.2 * len(panels) + 1.0
    wrapped = [line for n in notes for line in textwrap.wrap(n, int(width * 15))]
    text_h = 0.13 * len(wrapped) + 0.1  # inches of notes below the panels
    height = 3.4 + 1.1 + 0.7 + text_h  # panels, title and legend, axis labels, notes
    fig = new_figure(width, height)
    grid = fig.add_gridspec(1, len(panels), left=0.8 / width, right=1 - 0.2 / width,
                            top=1 - 1.1 / height, bottom=(text_h + 0.7) / height, wspace=0.25)
    share = None
    for n, fixed in enumerate(panels):
        ax = fig.add_subplot(grid[0, n], sharey=share)
        share = share or ax
        for i, scheme in enumerate(schemes):
            colour = COLOURS[i % len(COLOURS)]
            pts = sorted(((e["params"][x], e) for e in entries
                          if e["params"].get("scheme") == scheme
                          and all(e["params"].get(k) == v for k, v in fixed.items())),
                         key=lambda p: p[0])
            if not pts:
                continue
            xs = [p for p, _ in pts]
            stats = [e[metric] for _, e in pts]
            mean = [s["mean"]["mean"] for s in stats]
            err = [s["mean"]["ci95"] or 0.0 for s in stats]
            ax.errorbar(xs, _nan(mean), yerr=err, color=colour, marker="o", capsize=3,
                        label=f"{scheme}: mean")
            hit = [(px, m, e) for px, m, (_, e) in zip(xs, mean, pts, strict=True)
                   if e.get("runs_with_collisions") and m is not None]
            if hit:
                # one ring size and label row per scheme, so that two rings on one point
                # stay apart
                ax.scatter([h[0] for h in hit], [h[1] for h in hit], s=130 + 90 * i,
                           facecolors="none", edgecolors=colour, linewidths=1.4, zorder=5,
                           label=f"{scheme}: collided")
                for px, m, e in hit:
                    ax.annotate(f"{e['runs_with_collisions']}/{e['replications']} collided",
                                (px, m), textcoords="offset points", xytext=(8, -14 - 9 * i),
                                fontsize=6.5, color=colour)
            ax.plot(xs, _nan([s["p95"]["mean"] for s in stats]), color=colour, ls="--",
                    alpha=0.7, label=f"{scheme}: p95")
            if metric == "reaction_latency":
                ax.plot(xs, _nan([s["max"]["worst"] for s in stats]), color=colour, ls=":",
                        marker=".", label=f"{scheme}: worst max")
                bounds = [e["bound"] for _, e in pts]
                if any(b is not None for b in bounds):
                    ax.plot(xs, _nan(bounds), color=colour, ls="-.", alpha=0.6,
                            label=f"{scheme}: bound")
        ax.set_xlabel(LABELS.get(x, x))
        if x == "sensors":
            ax.set_xticks(sorted(axes[x]))
        ax.set_title(", ".join(f"{k} = {v}" for k, v in fixed.items()) or title, fontsize=9)
        ax.grid(alpha=0.3)
        if n == 0:
            ax.set_ylabel(f"{metric.replace('_', ' ')} (s)")
        ax.set_ylim(bottom=0)
    handles: list[Any] = []
    labels: list[str] = []
    for ax in fig.axes:  # a kind of line may be drawn in some panels only (collisions)
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    kinds = ("mean", "p95", "worst max", "bound", "collided")
    # column by column: one row per scheme, one column per kind of line
    ranked = sorted(zip(labels, handles, strict=True), key=lambda lh: (
        kinds.index(lh[0].split(": ")[1]), schemes.index(lh[0].split(": ")[0])))
    fig.legend([h for _, h in ranked], [lab for lab, _ in ranked], loc="upper center",
               bbox_to_anchor=(0.5, 1 - 0.4 / height),
               ncol=max(1, len({lab.split(": ")[1] for lab in labels})), fontsize=7,
               frameon=False)
    fig.suptitle(title, fontsize=11, y=1 - 0.1 / height)
    fig.text(0.01, 0.01, "\n".join(wrapped), fontsize=7, va="bottom", ha="left",
             family="monospace")
    fig.savefig(path)
    return path


def _nan(values: Sequence[float | None]) -> list[float]:
    return [float("nan") if v is None else float(v) for v in values]
