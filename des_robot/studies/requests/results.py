"""Request results from the trace: each answer's true error beside what the planner promised."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

__all__ = ["binomial_floor", "promise_markdown", "promise_rows", "promise_summary"]


def promise_rows(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per request, from its ``measure`` or ``request_failed`` record.

    Rows hold the strategy, the outcome of the case analysis, the requested and promised
    tolerance (full widths, m), the width actually claimed, the true error (m, estimate to
    the true point) against half the promised tolerance, whether the true point lies in the
    claimed region, and the predicted against the simulated time.
    """
    rows: list[dict[str, Any]] = []
    for r in records:
        if r["kind"] == "measure":
            half = r["promised_tolerance"] / 2
            rows.append({
                "request": r["request"], "status": "measured", "strategy": r["strategy"],
                "outcome": r["outcome"], "requested_tolerance": r["requested_tolerance"],
                "deadline": r["deadline"], "promised_tolerance": r["promised_tolerance"],
                "promised_probability": r["promised_probability"],
                "claimed_width": r["region"]["span"], "error": r["error"],
                "within_promise": None if r["error"] is None else r["error"] <= half + 1e-9,
                "in_region": r["within"], "met": r["met"],
                "predicted_time": r["predicted_time"], "time": r["time"],
                "plan_time": r["plan_time"], "attempts": r["attempt"] + 1, "t": r["t"],
            })
        elif r["kind"] == "request_failed":
            rows.append({"request": r["request"], "status": "failed", "reason": r["reason"],
                         "attempts": r["attempt"] + 1, "t": r["t"]})
    return rows


def binomial_floor(p: float, n: int, z: float = 3.0) -> float:
    """Lowest success count still consistent with a success probability ``p`` over ``n`` trials.

    ``n p - z sqrt(n p (1 - p))``: with ``z = 3`` a fair process falls below it with odds of
    about 1 in 700 (one-sided normal approximation).

    Examples
    --------
    >>> round(binomial_floor(0.5, 40), 2)
    10.51
    >>> binomial_floor(1.0, 40)
    40.0
    """
    return n * p - z * math.sqrt(n * p * (1 - p))


def promise_summary(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Counts over the rows: measured, failed, in region, met, and the worst error ratio."""
    done = [r for r in rows if r["status"] == "measured"]
    known = [r for r in done if r["error"] is not None]
    ratio = max((r["error"] / (r["promised_tolerance"] / 2) for r in known), default=None)
    return {
        "requests": len(rows), "measured": len(done),
        "failed": len(rows) - len(done),
        "in_region": sum(1 for r in known if r["in_region"]),
        "within_promise": sum(1 for r in known if r["within_promise"]),
        "met": sum(1 for r in known if r["met"]),
        "worst_error_over_half_tolerance": ratio,
    }


def _f(value: Any, fmt: str = ".3f") -> str:
    return "-" if value is None else format(value, fmt)


def promise_markdown(rows: Sequence[dict[str, Any]], summary: dict[str, Any]) -> str:
    """A Markdown table of the rows and the summary line."""
    lines = ["# Logical-sensor requests: true error against the promise", "",
             "Tolerances are full widths (m); a promise holds when the true error is at most "
             "half the promised tolerance.", "",
             "| request | strategy | outcome | asked (m) | promised (m) | p | claimed (m) | "
             "error (m) | in region | met | predicted (s) | simulated (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["status"] != "measured":
            lines.append(f"| {r['request']} | - | failed: {r['reason']} | | | | | | | | | |")
            continue
        asked = _f(r["requested_tolerance"]) if r["requested_tolerance"] is not None \
            else f"{r['deadline']:g} s"
        lines.append(
            f"| {r['request']} | {r['strategy']} | {r['outcome']} | {asked} | "
            f"{_f(r['promised_tolerance'])} | {_f(r['promised_probability'], '.2f')} | "
            f"{_f(r['claimed_width'])} | {_f(r['error'])} | {r['in_region']} | {r['met']} | "
            f"{_f(r['predicted_time'], '.2f')} | {_f(r['time'], '.2f')} |")
    s = summary
    lines += ["", f"{s['measured']} of {s['requests']} requests answered, {s['failed']} failed; "
              f"true point in the claimed region {s['in_region']} times, error within half the "
              f"promised tolerance {s['within_promise']} times, request met {s['met']} times.",
              ""]
    return "\n".join(lines)
