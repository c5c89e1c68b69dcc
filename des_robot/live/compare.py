"""Live's former names of the trace metrics, kept only for ``live/outputs.py`` for now.

The metrics live in :mod:`des_robot.trace.metrics`, under names that say what they measure:
:func:`~des_robot.trace.metrics.scan_to_broadcast` (here ``reaction_latencies``) and
:func:`~des_robot.trace.metrics.broadcast_intervals` (here ``response_times``); the summary
is :func:`des_robot.trace.distribution.distribution`. ``live/outputs.py`` is being rewritten
with the run pipeline (issue 20); once it imports those, this module goes.
"""

from __future__ import annotations

from des_robot.trace.distribution import distribution
from des_robot.trace.metrics import broadcast_intervals, scan_to_broadcast

__all__ = ["distribution", "reaction_latencies", "response_times"]

reaction_latencies = scan_to_broadcast
"""Transitional: :func:`des_robot.trace.metrics.scan_to_broadcast`."""
response_times = broadcast_intervals
"""Transitional: :func:`des_robot.trace.metrics.broadcast_intervals`."""
