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

__all__ = ["CLAIM", "claim_lines", "compare", "verdict"]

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


def _stat(entry: dict[str, Any] | None, metric: str, stat: str) -> tuple[float, float] | None:
    if entry is None:
        return None
    s = entry[metric][stat]
    if s["mean"] is None:
        return None
    return float(s["mean"]), float(s["ci95"] or 0.0)


def verdict(central: tuple[float, float], distributed: tuple[float, float]) -> str:
    """``"lower"``, ``"higher"`` (the distributed mean, intervals apart) or ``"overlap"``.

    Examples
    --------
    >>> verdict((0.75, 0.01), (0.72, 0.02)), verdict((0.36, 0.01), (0.21, 0.0))
    ('overlap', 'lower')
    """
    (a, ha), (b, hb) = central, distributed
    if b + hb < a - ha:
        return "lower"
    if a + ha < b - hb:
        return "higher"
    return "overlap"


_WORDS = {"lower": "distributed lower, the intervals apart",
          "higher": "distributed higher, the intervals apart",
          "overlap": "the intervals overlap"}


def compare(entries: Sequence[dict[str, Any]], metric: str, stat: str, n: int, *,
            names: tuple[str, str] = ("centralized", "distributed"), **fixed: Any) -> str:
    """``centralized a ± b s, distributed c ± d s (verdict)`` at ``n`` transducers.

    ``names`` are the two schemes' names in the entries (central first).
    """
    c = _stat(_pick(entries, scheme=names[0], sensors=n, **fixed), metric, stat)
    d = _stat(_pick(entries, scheme=names[1], sensors=n, **fixed), metric, stat)
    if c is None or d is None:
        return "not measured"
    return (f"centralized {c[0]:.3f} ± {c[1]:.3f} s, distributed {d[0]:.3f} ± {d[1]:.3f} s "
            f"({_WORDS[verdict(c, d)]})")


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
        c_lo, c_hi, d_lo, d_hi, r_c, r_d = cast("list[tuple[float, float]]", found)
        grows = (c_hi[0] - c_lo[0]) > (d_hi[0] - d_lo[0])
        a = grows and verdict(c_hi, d_hi) == "lower"
        b = verdict(r_c, r_d)
        lines.append(
            f"{_hardware(fixed)}: (a) {'holds' if a else 'does not hold'}: response time "
            f"from N = {lo} to {hi} centralized {c_lo[0]:.3f} -> {c_hi[0]:.3f} s, "
            f"distributed {d_lo[0]:.3f} -> {d_hi[0]:.3f} s; (b) "
            f"{'holds' if b == 'lower' else 'does not hold'}: reaction latency at N = {hi} "
            f"centralized {r_c[0]:.3f} ± {r_c[1]:.3f} s, distributed {r_d[0]:.3f} ± "
            f"{r_d[1]:.3f} s ({_WORDS[b]}).")
    return lines
