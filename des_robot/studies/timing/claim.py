"""The paper's timing claim, stated precisely, and whether a sweep's numbers bear it out.

The claim (paper, Section 1): a central controller "may become a bottleneck when the number
of sensors increases which may lead to longer response time" (the time between two
consecutive commands), while "the response time for avoiding obstacles is critical". We
test it in two parts, at each combination of the sweep's other parameters:

(a) *bottleneck*: from the fewest to the most transducers, the central controller's mean
    response time grows more than the distributed scheme's, and at the most transducers it
    is higher with the two 95 % intervals apart;
(b) *obstacle response*: at the most transducers the distributed scheme's mean reaction
    latency is lower than the central controller's, the two 95 % intervals apart.

Equal hardware means one processor for both (``processors = 1``); with more, only the
distributed scheme can use them.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any, cast

__all__ = ["CLAIM", "NO_INTERVAL", "claim_lines", "compare", "verdict"]

CLAIM = ("The paper's claim (Section 1): a central controller \"may become a bottleneck when "
         "the number of sensors increases which may lead to longer response time\" (the time "
         "between two consecutive commands), while \"the response time for avoiding "
         "obstacles is critical\". Tested as (a) the central controller's mean response time "
         "grows more with N than the distributed scheme's and is higher at the largest N, and "
         "(b) the distributed scheme's mean reaction latency is lower at the largest N; both "
         "with the 95 % intervals apart.")
"""The claim and how it is tested, in one paragraph."""


def _pick(entries: Sequence[dict[str, Any]], **params: Any) -> dict[str, Any] | None:
    return next((e for e in entries
                 if all(e["params"].get(k) == v for k, v in params.items())), None)


Stat = tuple[float, float | None]
"""A mean and the half-width of its interval (``None``: fewer than two runs measured it)."""

NO_INTERVAL = ("no verdict: an interval needs two or more runs per point "
               "(--replications 2 or more)")
"""What the claim says where a mean has no interval."""


def _stat(entry: dict[str, Any] | None, metric: str, stat: str) -> Stat | None:
    if entry is None:
        return None
    s = entry[metric][stat]
    if s["mean"] is None:
        return None
    return float(s["mean"]), None if s["ci95"] is None else float(s["ci95"])


def _shown(value: Stat) -> str:
    """``a ± b s``, or ``a s`` without an interval."""
    return f"{value[0]:.3f} s" if value[1] is None else f"{value[0]:.3f} ± {value[1]:.3f} s"


def verdict(central: Stat, distributed: Stat) -> str:
    """How the distributed mean compares with the central one, intervals and all.

    ``"lower"``, ``"higher"`` (the distributed mean, intervals apart), ``"overlap"``, or
    ``"untested"`` when either mean has no interval (one run).

    Examples
    --------
    >>> verdict((0.75, 0.01), (0.72, 0.02)), verdict((0.36, 0.01), (0.21, 0.0))
    ('overlap', 'lower')
    >>> verdict((0.36, None), (0.21, None))
    'untested'
    """
    (a, ha), (b, hb) = central, distributed
    if ha is None or hb is None:
        return "untested"
    if b + hb < a - ha:
        return "lower"
    if a + ha < b - hb:
        return "higher"
    return "overlap"


_WORDS = {"lower": "distributed lower, the intervals apart",
          "higher": "distributed higher, the intervals apart",
          "overlap": "the intervals overlap", "untested": NO_INTERVAL}


def compare(entries: Sequence[dict[str, Any]], metric: str, stat: str, n: int, *,
            names: tuple[str, str] = ("centralized", "distributed"), **fixed: Any) -> str:
    """``centralized a ± b s, distributed c ± d s (verdict)`` at ``n`` transducers.

    ``names`` are the two schemes' names in the entries (central first).
    """
    c = _stat(_pick(entries, scheme=names[0], sensors=n, **fixed), metric, stat)
    d = _stat(_pick(entries, scheme=names[1], sensors=n, **fixed), metric, stat)
    if c is None or d is None:
        return "not measured"
    return f"centralized {_shown(c)}, distributed {_shown(d)} ({_WORDS[verdict(c, d)]})"


def _hardware(fixed: dict[str, Any]) -> str:
    k = fixed.get("processors")
    rest = ", ".join(f"{key} = {v}" for key, v in fixed.items() if key != "processors")
    if k == 1:
        hw = "equal hardware (one processor each)"
    elif k == 0:
        hw = "one processor per process (six for the distributed scheme, one central)"
    elif k is None:
        hw = "the scenario's processors"
    else:
        hw = f"{k} processors, which only the distributed scheme can use"
    return hw + (f", {rest}" if rest else "")


def claim_lines(entries: Sequence[dict[str, Any]], axes: dict[str, list[Any]]) -> list[str]:
    """One line per combination of the other varied parameters: whether (a) and (b) hold.

    Empty unless the sweep has both built-in schemes and at least two numbers of sensors.
    Where a mean has no interval (one replication), the line gives the means and no
    verdict (:data:`NO_INTERVAL`).

    Examples
    --------
    >>> claim_lines([], {"scheme": ["centralized"], "sensors": [8, 48]})
    []
    """
    schemes = axes.get("scheme", [])
    sensors = sorted(axes.get("sensors", []))
    if not {"centralized", "distributed"} <= set(schemes) or len(sensors) < 2:
        return []
    lo, hi = sensors[0], sensors[-1]
    others = [k for k in axes if k not in ("scheme", "sensors")]
    lines = []
    for combo in itertools.product(*(axes[k] for k in others)):
        fixed = dict(zip(others, combo, strict=True))
        found = [_stat(_pick(entries, scheme=s, sensors=n, **fixed), metric, "mean")
                 for metric, s, n in (("response_time", "centralized", lo),
                                      ("response_time", "centralized", hi),
                                      ("response_time", "distributed", lo),
                                      ("response_time", "distributed", hi),
                                      ("reaction_latency", "centralized", hi),
                                      ("reaction_latency", "distributed", hi))]
        if any(v is None for v in found):
            continue
        c_lo, c_hi, d_lo, d_hi, r_c, r_d = cast("list[Stat]", found)
        if any(v[1] is None for v in found if v is not None):
            lines.append(
                f"{_hardware(fixed)}: response time from N = {lo} to {hi} centralized "
                f"{c_lo[0]:.3f} -> {c_hi[0]:.3f} s, distributed {d_lo[0]:.3f} -> "
                f"{d_hi[0]:.3f} s; reaction latency at N = {hi} centralized {_shown(r_c)}, "
                f"distributed {_shown(r_d)}; {NO_INTERVAL}.")
            continue
        grows = (c_hi[0] - c_lo[0]) > (d_hi[0] - d_lo[0])
        a = grows and verdict(c_hi, d_hi) == "lower"
        b = verdict(r_c, r_d)
        lines.append(
            f"{_hardware(fixed)}: (a) {'holds' if a else 'does not hold'}: response time "
            f"from N = {lo} to {hi} centralized {c_lo[0]:.3f} -> {c_hi[0]:.3f} s, "
            f"distributed {d_lo[0]:.3f} -> {d_hi[0]:.3f} s; (b) "
            f"{'holds' if b == 'lower' else 'does not hold'}: reaction latency at N = {hi} "
            f"centralized {_shown(r_c)}, distributed {_shown(r_d)} ({_WORDS[b]}).")
    return lines
