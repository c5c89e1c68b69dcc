"""The trace and what is computed from it: records, reading, summaries, the server log, plots.

Every message, selection, notice, broadcast, state change and reading of a run is one JSON
record (``records``: :class:`Trace` writes them as they happen, :func:`read_trace` reads a
``trace.jsonl`` back). Summaries and the server log (``summary``), trajectory and timeline
plots (``trajectory``, ``timeline``, on the matplotlib helpers of ``figures``) are computed
from the records alone, never from bookkeeping of their own. The runtime writes here, so this
layer sits below it; matplotlib is imported only when a plot is drawn.
"""

from des_robot.trace.records import Trace, read_trace
from des_robot.trace.summary import min_clearance, server_log, summarize
from des_robot.trace.timeline import plot_timeline
from des_robot.trace.trajectory import path_segments, plot_trajectory

__all__ = [
    "Trace",
    "min_clearance",
    "path_segments",
    "plot_timeline",
    "plot_trajectory",
    "read_trace",
    "server_log",
    "summarize",
]
