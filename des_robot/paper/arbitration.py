"""Who beat whom in the server's windows, over seeds: the report's arbitration matrices.

The rows of :func:`des_robot.experiments.seeds.run_seeds` carry ``wins`` and
``held_wins`` (:func:`des_robot.trace.metrics.window_wins`, keyed ``"winner>loser"``);
:func:`wins_markdown` sums them over the seeds into one client-by-client table, beside the
seed tables of experiments 1 and 2. docs/ablations.md ("Arbitration") reads them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["total_wins", "wins_markdown"]


def total_wins(rows: Sequence[Mapping[str, Any]], key: str = "wins"
               ) -> dict[tuple[str, str], int]:
    """``{(winner, loser): windows}`` summed over ``rows`` (``key``: ``wins`` or ``held_wins``).

    Examples
    --------
    >>> total_wins([{"wins": {"a>b": 2}}, {"wins": {"a>b": 1, "b>a": 4}}])
    {('a', 'b'): 3, ('b', 'a'): 4}
    """
    out: dict[tuple[str, str], int] = {}
    for row in rows:
        for pair, n in row[key].items():
            winner, loser = pair.split(">", 1)
            out[(winner, loser)] = out.get((winner, loser), 0) + n
    return out


def wins_markdown(rows: Sequence[Mapping[str, Any]], clients: Sequence[str]) -> str:
    r"""A client-by-client table: in how many windows the row's client beat the column's.

    Each cell gives the windows won by selection, then ``+ h held`` for the windows in which
    the server cleared the column's commands because the row's running motion outranked
    them; summed over ``rows`` (one per seed).

    Examples
    --------
    >>> rows = [{"wins": {"ca>nav": 2}, "held_wins": {"ca>nav": 5}}]
    >>> print(wins_markdown(rows, ["ca", "nav"]))
    | winner \ loser | ca | nav |
    |---|---|---|
    | ca | - | 2 + 5 held |
    | nav | 0 | - |
    <BLANKLINE>
    """
    won, held = total_wins(rows), total_wins(rows, "held_wins")
    out = ["| winner \\ loser | " + " | ".join(clients) + " |",
           "|---|" + "---|" * len(clients)]
    for a in clients:
        cells = []
        for b in clients:
            if a == b:
                cells.append("-")
                continue
            n, h = won.get((a, b), 0), held.get((a, b), 0)
            cells.append(f"{n} + {h} held" if h else str(n))
        out.append(f"| {a} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"
