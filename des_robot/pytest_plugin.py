"""The pytest plugin: model files collected as test items, and assertion helpers.

Registered through the ``pytest11`` entry point. ``pytest models/`` turns each check a model
file declares (its objects' validation and its ``checks=[...]``) into one test item, which
fails with the witness path in its message; each query of a timed spec
(:class:`~des_robot.analysis.timed.spec.TimedSpec`) is one more, skipped when the timed
checker is not installed. Which files count as model files: ``*.py`` files
that mention ``des_robot`` and sit in a folder named ``models``, or match one of the globs of
the ini option ``des_robot_models``.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from des_robot.analysis.checks import Check, assert_check
from des_robot.errors import CheckFailed, ModelLoadError

__all__ = ["ModelCheckItem", "ModelFile", "assert_check"]


def pytest_addoption(parser: pytest.Parser) -> None:
    """Declare the ``des_robot_models`` ini option."""
    parser.addini("des_robot_models", type="args", default=[],
                  help="glob patterns of des-robot model files to collect (besides models/*.py)")


def _is_model_file(path: Path, config: pytest.Config) -> bool:
    if path.suffix != ".py" or path.name == "conftest.py":
        return False
    python_files = config.getini("python_files")
    if any(fnmatch.fnmatch(path.name, pat) for pat in python_files):
        return False  # an ordinary test module: the python plugin collects it
    globs = config.getini("des_robot_models")
    if path.parent.name != "models" and not any(fnmatch.fnmatch(str(path), g) for g in globs):
        return False
    try:
        return "des_robot" in path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return False


def pytest_collect_file(file_path: Path, parent: pytest.Collector) -> ModelFile | None:
    """Collect des-robot model files."""
    if _is_model_file(file_path, parent.config):
        return ModelFile.from_parent(parent, path=file_path)
    return None


class ModelFile(pytest.File):
    """A model file: one test item per declared check."""

    def collect(self) -> Iterator[ModelCheckItem]:
        """Load the file and yield its checks."""
        from des_robot.analysis.timed.spec import timed_specs
        from des_robot.core.loader import checks_in, load_file

        try:
            module = load_file(self.path)
            timed = [c for spec in timed_specs(vars(module)) for c in spec.checks()]
            found = checks_in(module, self.path, timed)
        except ModelLoadError as exc:
            raise self.CollectError(str(exc)) from None
        seen: dict[str, int] = {}
        for check in found:
            name = f"{check.subject_name}: {check.name}"
            seen[name] = seen.get(name, 0) + 1
            if seen[name] > 1:
                name = f"{name} [{seen[name]}]"
            yield ModelCheckItem.from_parent(self, name=name, check=check)


class ModelCheckItem(pytest.Item):
    """One declared check of a model file."""

    def __init__(self, *, check: Check, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.check = check

    def runtest(self) -> None:
        """Run the check; a failing property raises :class:`CheckFailed` with its witness.

        A timed spec's query is skipped, not passed, when the timed checker is not installed.
        """
        from des_robot.analysis.timed.spec import CheckerUnavailable

        try:
            assert_check(self.check)
        except CheckerUnavailable as exc:
            pytest.skip(str(exc))

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException],
                     style: Any = None) -> str:
        """Show the check's message and witness instead of a traceback."""
        if isinstance(excinfo.value, CheckFailed):
            witness = excinfo.value.witness
            text = str(excinfo.value)
            schedule = _schedule(self.check.subject, witness)
            if schedule:
                return f"{text}\nwitness schedule:\n{schedule}"
            if witness is not None and str(witness) not in text:
                text += f"\nwitness: {witness}"
            return text
        return str(super().repr_failure(excinfo))

    def reportinfo(self) -> tuple[Path, int, str]:
        """Where the item comes from."""
        return self.path, 0, f"model check: {self.name}"


def _schedule(subject: Any, witness: Any) -> str:
    """A timed spec's witness schedule as aligned text, or ``""`` for other checks."""
    from des_robot.analysis.timed.query import Answer
    from des_robot.analysis.timed.spec import TimedSpec, schedule_rows

    if not (isinstance(subject, TimedSpec) and isinstance(witness, Answer) and witness.witness):
        return ""
    rows = [("time", "edges", "locations", "variables", "clocks"),
            *schedule_rows(subject.network, witness.witness)]
    widths = [max(len(r[k]) for r in rows) for k in range(5)]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
                     for r in rows)
