"""The one summary of a distribution of times: count, mean, median, percentiles and maximum.

Every summary of the package's JSON outputs is made here: live's reaction latencies and
clock slips (milliseconds, nearest-rank percentiles) and the timing study's response times
and reaction latencies (seconds, interpolated percentiles). Each output keeps its own keys:
the caller names the statistics it reports, in the order they are written.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from des_robot.errors import one_of

__all__ = ["PERCENTILES", "SAMPLE_STATS", "distribution"]

PERCENTILES = ("rank", "linear")
"""How a percentile ``pNN`` is taken: the nearest rank (a value of the sample), or numpy's
linear interpolation between the two nearest ranks."""

SAMPLE_STATS = ("n", "mean", "p50", "p95", "max")
"""The statistics of the timing study's summaries (with ``percentile="linear"``, seconds)."""


def distribution(values: Sequence[float],
                 stats: Sequence[str] = ("n", "median", "p90", "p99", "max"), *,
                 percentile: str = "rank", unit: float = 1000.0,
                 digits: int = 3) -> dict[str, Any]:
    """Summarise a sample: the statistics named in ``stats``, each rounded.

    Parameters
    ----------
    values : sequence of float
        The sample (seconds, say).
    stats : sequence of str
        The statistics, in the order of the result's keys: ``"n"`` (the count), ``"mean"``,
        ``"median"`` (the middle value, or the mean of the two middle ones), ``"max"``, and
        ``"pNN"`` for the NN-th percentile (``"p50"``, ``"p95"``, ``"p99"``).
    percentile : {"rank", "linear"}
        How ``pNN`` is taken (:data:`PERCENTILES`).
    unit : float
        What each value is multiplied by (the default 1000 gives milliseconds from seconds).
    digits : int
        Decimals each statistic but ``n`` is rounded to.

    Returns
    -------
    dict
        One key per statistic; for an empty sample ``n`` is 0 and the others are ``None``.

    Examples
    --------
    >>> distribution([0.001, 0.002, 0.003, 0.004])
    {'n': 4, 'median': 2.5, 'p90': 4.0, 'p99': 4.0, 'max': 4.0}
    >>> distribution([1.0, 2.0, 3.0, 4.0], SAMPLE_STATS, percentile="linear", unit=1.0,
    ...              digits=9)
    {'n': 4, 'mean': 2.5, 'p50': 2.5, 'p95': 3.85, 'max': 4.0}
    >>> distribution([], ("n", "max"))
    {'n': 0, 'max': None}
    """
    if percentile not in PERCENTILES:
        raise ValueError(one_of("percentile", percentile, PERCENTILES))
    for k in stats:
        if k not in _NAMED:
            _percent(k)
    if not values:
        return {k: 0 if k == "n" else None for k in stats}
    if percentile == "linear":
        return _linear(np.asarray([float(v) for v in values], dtype=float), stats, unit,
                       digits)
    s = sorted(values)
    n = len(s)
    out: dict[str, Any] = {}
    for k in stats:
        if k == "n":
            out[k] = n
        elif k == "mean":
            out[k] = round(unit * float(np.mean(s)), digits)
        elif k == "median":
            mid = s[(n - 1) // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])
            out[k] = round(unit * mid, digits)
        elif k == "max":
            out[k] = round(unit * s[-1], digits)
        else:
            p = _percent(k) / 100
            out[k] = round(unit * s[min(n - 1, max(0, int(p * n + 0.999999) - 1))], digits)
    return out


def _linear(xs: np.ndarray, stats: Sequence[str], unit: float, digits: int) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k in stats:
        if k == "n":
            out[k] = len(xs)
        elif k == "mean":
            out[k] = round(unit * float(xs.mean()), digits)
        elif k == "median":
            out[k] = round(unit * float(np.median(xs)), digits)
        elif k == "max":
            out[k] = round(unit * float(xs.max()), digits)
        else:
            out[k] = round(unit * float(np.percentile(xs, _percent(k))), digits)
    return out


_NAMED = ("n", "mean", "median", "max")


def _percent(key: str) -> float:
    """``"p95"`` -> 95.0; anything else is not a statistic."""
    digits = key[1:]
    if key.startswith("p") and digits.isdigit() and 0 <= int(digits) <= 100:
        return float(int(digits))
    raise ValueError(one_of("statistic", key, _NAMED, alternative="'pNN' (a percentile)"))
