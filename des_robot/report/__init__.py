"""Reports computed from traces: summaries, the server log, trajectory plots."""
