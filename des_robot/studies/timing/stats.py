"""Small statistics for the timing study: a distribution's summary and confidence intervals."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from des_robot.trace.distribution import SAMPLE_STATS, distribution

__all__ = ["CONFIDENCE", "describe", "mean_ci", "t_quantile"]

CONFIDENCE = 0.95
"""The level of every confidence interval of the timing study (two-sided, Student's t)."""

# two-sided 95 % quantiles of Student's t, by degrees of freedom
_T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
         9: 2.262, 10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131,
         16: 2.120, 17: 2.110, 18: 2.101, 19: 2.093, 20: 2.086, 21: 2.080, 22: 2.074,
         23: 2.069, 24: 2.064, 25: 2.060, 26: 2.056, 27: 2.052, 28: 2.048, 29: 2.045,
         30: 2.042, 40: 2.021, 60: 2.000, 120: 1.980}


def t_quantile(df: int) -> float:
    """The 97.5 % quantile of Student's t with ``df`` degrees of freedom (a table, 1.96 beyond).

    Examples
    --------
    >>> t_quantile(2), t_quantile(50), t_quantile(1000)
    (4.303, 2.021, 1.96)
    """
    if df < 1:
        raise ValueError(f"degrees of freedom must be >= 1, got {df}")
    if df > max(_T975):
        return 1.96
    return _T975[max(k for k in _T975 if k <= df)]  # the next smaller df errs on the wide side


def mean_ci(values: Sequence[float]) -> tuple[float | None, float | None]:
    """The mean and the half-width of its 95 % confidence interval (Student's t).

    ``None`` for the mean of nothing; the half-width is ``None`` for fewer than two values.

    Examples
    --------
    >>> mean_ci([1.0, 2.0, 3.0])
    (2.0, 2.484338208)
    >>> mean_ci([5.0])
    (5.0, None)
    """
    xs = [float(v) for v in values if v is not None and math.isfinite(v)]
    if not xs:
        return None, None
    m = float(np.mean(xs))
    if len(xs) < 2:
        return m, None
    half = t_quantile(len(xs) - 1) * float(np.std(xs, ddof=1)) / math.sqrt(len(xs))
    return m, round(half, 9)


def describe(values: Sequence[float]) -> dict[str, float | int | None]:
    """Count, mean, median, 95th percentile and maximum of a sample (``None`` if empty).

    The study's summary: :func:`des_robot.trace.distribution.distribution` of
    :data:`~des_robot.trace.distribution.SAMPLE_STATS` in seconds, percentiles interpolated.

    Examples
    --------
    >>> describe([1.0, 2.0, 3.0, 4.0])
    {'n': 4, 'mean': 2.5, 'p50': 2.5, 'p95': 3.85, 'max': 4.0}
    """
    return distribution(values, SAMPLE_STATS, percentile="linear", unit=1.0, digits=9)
