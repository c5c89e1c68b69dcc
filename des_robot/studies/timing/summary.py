"""The summary of a sweep: per scheme and grid point, statistics over the replications."""

from __future__ import annotations

import itertools
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from des_robot.studies.timing.claim import CLAIM, claim_lines
from des_robot.studies.timing.stats import CONFIDENCE, mean_ci

__all__ = ["ci_note", "summarize", "summary_markdown", "write_summary"]

STATS = ("mean", "p95", "max")


def _point_key(params: dict[str, Any]) -> str:
    return json.dumps(params, sort_keys=True)


def _over(rows: Sequence[dict[str, Any]], metric: str, stat: str) -> dict[str, Any]:
    values = [r[metric][stat] for r in rows if r[metric].get(stat) is not None]
    m, half = mean_ci(values)
    return {"mean": None if m is None else round(m, 9), "ci95": half,
            "worst": max(values) if values else None, "runs": len(values)}


def summarize(rows: Sequence[dict[str, Any]], axes: dict[str, list[Any]]
              ) -> list[dict[str, Any]]:
    """One entry per grid point, in the grid's order: each statistic over the replications.

    For the response time and the reaction latency, each run's mean, 95th percentile and
    maximum are averaged over the replications, with the half-width of a 95 % confidence
    interval (Student's t; ``None`` with one replication) and the worst run's value.
    """
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(_point_key(r["params"]), []).append(r)
    names = list(axes)
    order = {repr(list(combo)): i for i, combo in enumerate(itertools.product(*axes.values()))}
    out = []
    for runs in groups.values():
        params = runs[0]["params"]
        runs = sorted(runs, key=lambda r: r["replication"])
        rl = [r["reaction_latency"] for r in runs]
        bound = runs[0]["bound"]
        exposure = max(x["max_exposure"] for x in rl)
        shares: dict[str, float] = {}
        for r in runs:
            for client, s in r["server"]["selected_share"].items():
                shares[client] = shares.get(client, 0.0) + s / len(runs)
        entry = {
            "params": params,
            "replications": len(runs),
            "seeds": [r["seed"] for r in runs],
            "response_time": {s: _over(runs, "response_time", s) for s in STATS},
            "reaction_latency": {s: _over(runs, "reaction_latency", s) for s in STATS},
            "reactions": sum(x["n"] for x in rl),
            "onsets": sum(x["onsets"] for x in rl),
            "lapsed": sum(x["lapsed"] for x in rl),
            "max_exposure": exposure,
            "bound": None if bound is None else bound["total"],
            "bound_terms": None if bound is None else bound["terms"],
            "bound_holds": None if bound is None else exposure <= bound["total"] + 1e-9,
            "utilisation": mean_ci([r["server"]["utilisation"] for r in runs])[0],
            "queue_mean": mean_ci([r["server"]["queue_mean"] for r in runs
                                   if r["server"]["queue_mean"] is not None])[0],
            "queue_max": max(r["server"]["queue_max"] for r in runs),
            "cleared": mean_ci([r["server"]["cleared"] for r in runs])[0],
            "selected_share": {k: round(v, 6) for k, v in sorted(shares.items())},
            "collisions": sum(r["collisions"] for r in runs),
            "runs_with_collisions": sum(1 for r in runs if r["collisions"]),
        }
        out.append(entry)
    out.sort(key=lambda e: order.get(repr([e["params"].get(k) for k in names]), len(order)))
    return out


def ci_note(entries: Sequence[dict[str, Any]]) -> str:
    """One sentence stating the confidence level and over how many replications.

    Examples
    --------
    >>> ci_note([{"replications": 5}, {"replications": 5}])[:55]
    'a ± b: the mean over 5 replications and the half-width '
    >>> ci_note([{"replications": 1}])[:34]
    'a: the value of one run per point;'
    """
    reps = sorted({int(e["replications"]) for e in entries})
    if reps and reps[-1] < 2:
        return ("a: the value of one run per point; no confidence interval and no verdict on "
                "the claim (they need --replications 2 or more).")
    over = (f"{reps[0]}" if len(reps) == 1 else f"{reps[0]}-{reps[-1]}") if reps else "0"
    return (f"a ± b: the mean over {over} replications and the half-width of its "
            f"{CONFIDENCE * 100:g} % confidence interval (Student's t, two-sided).")


def _cell(stat: dict[str, Any]) -> str:
    if stat["mean"] is None:
        return "-"
    if stat["ci95"] is None:
        return f"{stat['mean']:.3f}"
    return f"{stat['mean']:.3f} ± {stat['ci95']:.3f}"


def summary_markdown(entries: Sequence[dict[str, Any]], axes: dict[str, list[Any]]) -> str:
    """The summary as a Markdown table (times in seconds).

    When the sweep compares the two built-in schemes over several numbers of sensors, the
    table is followed by the paper's claim and whether it holds at each combination of the
    other parameters (:func:`~des_robot.studies.timing.claim.claim_lines`).
    """
    names = ["scheme", *(k for k in axes if k != "scheme" and len(axes[k]) > 1)]
    head = [*names, "response mean", "response p95", "response max", "reaction mean",
            "reaction p95", "reaction max", "worst / bound", "reactions", "util.",
            "collisions (runs)"]
    lines = [ci_note(entries) + " Times in seconds; \"worst / bound\": the longest wait of "
             "any close onset against the analytic bound; collisions: in all replications, "
             "and in how many runs.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for e in entries:
        p = e["params"]
        rt, rl = e["response_time"], e["reaction_latency"]
        worst = "-" if e["bound"] is None else f"{e['max_exposure']:.3f} / {e['bound']:.3f}"
        util = "-" if e["utilisation"] is None else f"{e['utilisation']:.2f}"
        cells = [*(str(p.get(k, "")) for k in names), _cell(rt["mean"]), _cell(rt["p95"]),
                 _cell(rt["max"]), _cell(rl["mean"]), _cell(rl["p95"]), _cell(rl["max"]),
                 worst, str(e["reactions"]), util,
                 f"{e['collisions']} ({e.get('runs_with_collisions', 0)})"]
        lines.append("| " + " | ".join(cells) + " |")
    verdicts = claim_lines(entries, axes)
    if verdicts:
        lines += ["", CLAIM, "", *(f"- {v}" for v in verdicts)]
    return "\n".join(lines) + "\n"


def write_summary(entries: Sequence[dict[str, Any]], axes: dict[str, list[Any]], out: Path,
                  *, header: str = "") -> list[Path]:
    """Write ``summary.md`` and ``summary.json`` into ``out``; return their paths."""
    md, js = out / "summary.md", out / "summary.json"
    text = (header.rstrip() + "\n\n" if header else "") + summary_markdown(entries, axes)
    md.write_text(text, encoding="utf-8")
    js.write_text(json.dumps({"axes": axes, "points": list(entries)}, indent=2) + "\n",
                  encoding="utf-8")
    return [md, js]
