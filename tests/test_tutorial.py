"""The tutorial (docs/tutorial.md) runs: every command it shows, in order, with its exit code.

The docs build runs the same commands (``command-output``) and fails on another exit code;
this test runs them without Sphinx, so that the tutorial cannot rot when the site is not
built. Each command runs in a copy of ``docs/tutorial/`` with a ``_build`` folder beside it,
as in the checkout.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "tutorial.md"
DIRECTIVE = re.compile(r"```\{command-output\} (?P<cmd>[^\n]+)\n(?P<opts>(?::[a-z]+:[^\n]*\n)*)```")


def commands() -> list[tuple[str, int]]:
    """Each ``command-output`` of the page: the command and the exit code it declares."""
    found = []
    for m in DIRECTIVE.finditer(PAGE.read_text(encoding="utf-8")):
        opts = dict(re.findall(r":([a-z]+):\s*([^\n]*)", m["opts"]))
        assert opts.get("cwd") == "tutorial", f"{m['cmd']}: every command runs in docs/tutorial"
        found.append((m["cmd"], int(opts.get("returncode", 0))))
    return found


def test_the_page_shows_every_step_and_two_mistakes():
    cmds = commands()
    words = [shlex.split(c)[1] for c, _ in cmds]
    for step in ("check", "render", "run", "monitor", "timing"):
        assert step in words, f"the tutorial has no des-robot {step}"
    assert any("--supervise" in c for c, _ in cmds)
    assert sum(rc != 0 for _, rc in cmds) >= 3  # the empty file and the two mistakes
    for inc in re.findall(r"```\{literalinclude\} (\S+)", PAGE.read_text(encoding="utf-8")):
        assert (PAGE.parent / inc).is_file(), inc


def test_every_command_of_the_tutorial(tmp_path):
    work = tmp_path / "tutorial"
    shutil.copytree(ROOT / "docs" / "tutorial", work,
                    ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "_build").mkdir()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    for cmd, expected in commands():
        argv = shlex.split(cmd)
        assert argv[0] == "des-robot"
        done = subprocess.run([sys.executable, "-m", "des_robot.cli", *argv[1:]], cwd=work,
                              env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == expected, (cmd, done.stdout[-2000:], done.stderr[-2000:])
        if expected == 2:  # a mistake: one error line naming the file or the option
            lines = done.stderr.strip().splitlines()
            assert len(lines) == 1, (cmd, done.stderr)
            assert lines[0].startswith("error: "), (cmd, done.stderr)
            named = [a for a in argv[2:] if a.endswith(".py") or a.startswith("--")]
            assert any(a.split("=")[0] in lines[0] for a in named[:2]), (cmd, lines[0])
        else:
            assert done.stdout.strip(), cmd
            assert "Traceback" not in done.stderr, (cmd, done.stderr)


def test_the_trikes_declared_checks_all_pass():
    from des_robot import assert_check
    from des_robot.core.loader import load_file

    model = load_file(ROOT / "docs" / "tutorial" / "trike.py").model
    assert model.robot.drive.start_time == pytest.approx(0.3)  # the start delay it is about
    assert len(model.checks) == 3
    for check in model.checks:
        assert_check(check)
