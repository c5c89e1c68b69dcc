"""Assertions shared by the CLI tests (plain functions, imported by the test modules)."""

import re


def assert_one_line_error(err: str, pattern: str) -> None:
    """The CLI wrote exactly one ``error: ...`` line matching ``pattern``, no traceback."""
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert re.search(pattern, lines[0]), (pattern, lines[0])
