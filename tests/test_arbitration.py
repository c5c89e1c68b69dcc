"""Who beat whom in the server's windows (issue 23, item 4): the client-by-client matrix.

:func:`des_robot.trace.metrics.window_wins` reads a trace's ``select`` and ``held`` records;
the seed rows carry it and the report's seed tables sum it (:mod:`des_robot.paper.arbitration`).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from des_robot.experiments.seeds import run_seeds
from des_robot.paper.arbitration import total_wins, wins_markdown
from des_robot.trace.metrics import window_wins

ROOT = Path(__file__).resolve().parent.parent


def _sel(winner, *losers, kind="select"):
    return {"t": 0.0, "kind": kind, "client": winner, "priority": 1, "command": "X",
            "losers": [{"client": c, "priority": 9, "command": "Y"} for c in losers]}


TRACE = [
    {"t": 0.0, "kind": "start"},
    _sel("ca", "nav"), _sel("ca", "nav", "nav", "goal"), _sel("goal", "nav"),
    _sel("nav"), _sel("goal", "goal"),  # uncontested; a client's own second command
    _sel("ca", "goal", kind="held"), _sel("goal", "nav", kind="held"),
    _sel("goal", "nav", kind="held"),
    {"t": 1.0, "kind": "command", "client": "nav", "losers": [{"client": "ca"}]},
]


def test_a_window_counts_once_per_pair_and_never_against_oneself():
    assert window_wins(TRACE) == {("ca", "nav"): 2, ("ca", "goal"): 1, ("goal", "nav"): 1}


def test_held_windows_are_counted_apart():
    assert window_wins(TRACE, "held") == {("ca", "goal"): 1, ("goal", "nav"): 2}


def test_an_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="kind 'command' must be one of"):
        window_wins(TRACE, "command")


def test_the_matrix_sums_the_seeds():
    rows = [{"wins": {f"{w}>{lo}": n for (w, lo), n in window_wins(TRACE).items()},
             "held_wins": {f"{w}>{lo}": n for (w, lo), n in window_wins(TRACE, "held").items()}}
            ] * 2
    assert total_wins(rows)[("ca", "nav")] == 4
    table = wins_markdown(rows, ["ca", "goal", "nav"]).splitlines()
    assert table[2] == "| ca | - | 2 + 2 held | 4 |"
    assert table[3] == "| goal | 0 | - | 2 + 4 held |"
    assert table[4] == "| nav | 0 | 0 | - |"


def test_a_runs_row_carries_its_windows():
    row = run_seeds(ROOT / "sim" / "experiment1.py", "lab", [0], until=60.0)[0]
    # experiment 1 in the lab contests windows in its first minute (priorities 1 and 9)
    assert row["wins"].get("collision-avoidance>navigator", 0) >= 1
    assert "navigator>collision-avoidance" not in row["wins"]  # 9 never beats 1
    assert sum(row["held_wins"].values()) == row["held_windows"]
