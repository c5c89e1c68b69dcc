"""What every subcommand shares: exit codes, the one-line error, tables, the progress bar."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

__all__ = ["EXIT_BAD_INPUT", "EXIT_FAILED", "EXIT_OK", "error", "format_table", "progress_bar"]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def format_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """Plain-text table with aligned columns (cells may hold several lines)."""
    cells = [[str(c) for c in headers]] + [[str(c) for c in r] for r in rows]
    widths = [max(max(len(x) for x in row[i].split("\n")) for row in cells)
              for i in range(len(headers))]
    out = []
    for n, row in enumerate(cells):
        out.append("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
        if n == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)


def error(problem: str | BaseException, code: int = EXIT_BAD_INPUT) -> int:
    """Print ``problem`` as one ``error: ...`` line on stderr and return ``code``.

    Every subcommand reports bad input this way; an error that lists several problems is
    printed on one line.
    """
    one = getattr(problem, "one_line", None)
    text = one() if callable(one) else str(problem)
    print(f"error: {text}".replace("\n", " "), file=sys.stderr)
    return code


@contextmanager
def progress_bar(label: str, *, enabled: bool
                 ) -> Iterator[Callable[[float, float], None] | None]:
    """A rich progress bar, ``bar(done, total)``, on a terminal; ``None`` otherwise."""
    if not enabled:
        yield None
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn(label), BarColumn(),
                   TextColumn("{task.completed:.0f}/{task.total:.0f} s"), TimeRemainingColumn(),
                   transient=True)
    task = bar.add_task(label, total=None)

    def update(done: float, total: float) -> None:
        bar.update(task, completed=done, total=total)

    bar.start()
    try:
        yield update
    finally:
        bar.stop()
