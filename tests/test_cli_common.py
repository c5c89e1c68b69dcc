"""The command line's error boundary (``des_robot.cli.common``) and the bad-input corpus.

Every case of ``tests/bad_inputs/manifest.toml`` goes through the real command line:
``main()`` in this process, and a sample through the installed ``des-robot`` script in a
fresh process too. Each must end in exactly one ``error:`` line naming the file or option, with
the documented exit code and no traceback.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import pytest

from des_robot.cli import main
from des_robot.cli.common import guarded

ROOT = Path(__file__).resolve().parent.parent
HERE = ROOT / "tests" / "bad_inputs"
CASES: list[dict[str, Any]] = tomllib.loads(
    (HERE / "manifest.toml").read_text(encoding="utf-8"))["case"]
IN_A_FRESH_PROCESS = ("model sys.exit(0) at import does not pass",
                      "model KeyboardInterrupt is Ctrl-C", "--seed abc",
                      "run --out naming a file", "clients = ['navigator', 42]")


def _prepare(case: dict[str, Any], tmp: Path) -> tuple[list[str], str]:
    """The case's command line and the text its error must name, after its set-up."""
    setup = case.get("setup", "")
    kind, _, name = setup.partition(":")
    if kind == "file":
        (tmp / name).write_text("", encoding="utf-8")
    elif kind == "foreign":
        (tmp / name).mkdir()
        row = {"key": json.dumps({"config": "0123456789abcdef"}), "config": "0123456789abcdef"}
        (tmp / name / "results.jsonl").write_text(json.dumps(row) + "\n", encoding="utf-8")
    elif kind == "unreadable":
        (tmp / name).write_text("X = 1\n", encoding="utf-8")
        (tmp / name).chmod(0)
    # a sweep folder whose results file is not a file
    elif kind in ("fifo-results", "device-results"):
        (tmp / name).mkdir()
        if kind == "fifo-results" and hasattr(os, "mkfifo"):
            os.mkfifo(tmp / name / "results.jsonl")
        elif kind == "device-results" and Path("/dev/full").exists():
            (tmp / name / "results.jsonl").symlink_to("/dev/full")
        else:
            pytest.skip(f"no {kind} on this system")
    elif kind == "fifo":
        if not hasattr(os, "mkfifo"):
            pytest.skip("no FIFOs here")
        os.mkfifo(tmp / name)
    elif kind == "full":
        if not Path("/dev/full").exists():
            pytest.skip("no /dev/full here")
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp / name).symlink_to("/dev/full")
    elif setup:
        raise AssertionError(f"unknown setup {setup!r}")

    def fill(text: str) -> str:
        return text.replace("{here}", str(HERE)).replace("{tmp}", str(tmp))

    args = [fill(a) for a in case["args"]]
    if "names" in case:
        names = fill(case["names"])
    else:
        names = next((a for a in args if a.startswith(str(HERE))), "")
        names = Path(names).name if names else ""
    return args, names


def _skip_if_needed(case: dict[str, Any]) -> None:
    if case.get("posix_user") and (not hasattr(os, "geteuid") or os.geteuid() == 0):
        pytest.skip("root reads every file")


def _assert_answer(case: dict[str, Any], names: str, code: int, out: str, err: str) -> None:
    assert "Traceback" not in out + err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: "), lines[0]
    assert case["error"] in lines[0], (case["error"], lines[0])
    assert names in lines[0], (names, lines[0])
    assert code == case["exit"], (code, lines[0])


def test_the_corpus_covers_every_class_and_each_file_is_used():
    used = {Path(a).name for c in CASES for a in c["args"]} | {"world_not_json.json"}
    files = {p.name for p in HERE.iterdir() if p.name != "manifest.toml"}
    assert files <= used, files - used
    assert len({c["id"] for c in CASES}) == len(CASES)
    assert {c["exit"] for c in CASES} == {2, 130}


@pytest.mark.parametrize("case", CASES, ids=[c["id"] for c in CASES])
def test_bad_input_gets_one_error_line(case, tmp_path, capsys, monkeypatch):
    _skip_if_needed(case)
    for name, value in case.get("env", {}).items():
        monkeypatch.setenv(name, value)
    args, names = _prepare(case, tmp_path)
    code = main(args)
    out, err = capsys.readouterr()
    _assert_answer(case, names, code, out, err)


@pytest.mark.parametrize("case", [c for c in CASES if c["id"] in IN_A_FRESH_PROCESS],
                         ids=lambda c: c["id"])
def test_bad_input_through_the_installed_entry_point(case, tmp_path):
    args, names = _prepare(case, tmp_path)
    entry = Path(sys.executable).with_name("des-robot")  # the console script pip installed
    if not entry.exists():
        pytest.skip("the des-robot script is not beside this Python")
    done = subprocess.run([str(entry), *args], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300,
                          env={k: v for k, v in os.environ.items() if k != "DES_ROBOT_DEBUG"})
    _assert_answer(case, names, done.returncode, done.stdout, done.stderr)


# -- the boundary itself ---------------------------------------------------------------------


def test_debug_shows_the_traceback_and_still_one_error_line(capsys, monkeypatch):
    monkeypatch.delenv("DES_ROBOT_DEBUG", raising=False)
    path = str(HERE / "model_zero_division.py")
    assert main(["check", path]) == 2
    assert "Traceback" not in capsys.readouterr().err
    for argv, env in ((["--debug", "check", path], None), (["check", path, "--debug"], None),
                      (["check", path], "1")):
        if env is not None:
            monkeypatch.setenv("DES_ROBOT_DEBUG", env)
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "Traceback (most recent call last)" in err
        assert "ZeroDivisionError" in err
        assert [ln for ln in err.splitlines() if ln.startswith("error: ")] == [
            f"error: {path}:2: ZeroDivisionError: division by zero"]


def _namespace() -> Any:
    import argparse

    return argparse.Namespace()


@pytest.mark.parametrize(("raised", "code", "fragment"), [
    (KeyboardInterrupt(), 130, "error: interrupted (Ctrl-C)"),
    (SystemExit(0), 2, f"error: {__file__}:{{line}}: sys.exit(0) was called while des-robot "
                       f"ran user code"),
    (PermissionError(13, "Permission denied", "out/trace.jsonl"), 2,
     "error: out/trace.jsonl: permission denied"),
    (LookupError("no row"), 2, f"error: {__file__}:{{line}}: LookupError: no row (run with "
                               f"--debug"),
])
def test_whatever_a_subcommand_raises_is_one_line(capsys, raised, code, fragment):
    def command(args: Any) -> int:
        raise raised  # the user code (for the file and line in the message)

    assert guarded(command, _namespace()) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    line = command.__code__.co_firstlineno + 1
    assert err.startswith(fragment.format(line=line)), err


def test_a_subcommand_return_code_passes_through(capsys):
    assert guarded(lambda args: 1, _namespace()) == 1
    assert capsys.readouterr().err == ""


def test_a_client_that_exits_during_the_run_is_named(tmp_path, capsys):
    scenario = tmp_path / "exits.py"
    scenario.write_text(
        "import sys\n"
        "from des_robot import Scenario, custom\n"
        "def quits(ctx):\n"
        "    yield ctx.env.timeout(0.5)\n"
        "    sys.exit(0)\n"
        f"scenario = Scenario(name='exits', model={str(ROOT / 'models' / 'labmate.py')!r},\n"
        f"    world={str(ROOT / 'sim' / 'worlds' / 'lab.json')!r},\n"
        "    clients=[custom('quits', quits, priority=5)], until=2.0)\n", encoding="utf-8")
    assert main(["run", str(scenario), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith(f"error: {scenario}:5: sys.exit(0) was called")


def test_ctrl_c_during_a_run_is_one_line_and_exit_130(tmp_path):
    import signal
    import time

    entry = Path(sys.executable).with_name("des-robot")
    if not entry.exists() or sys.platform == "win32":
        pytest.skip("needs the des-robot script and POSIX signals")
    with subprocess.Popen([str(entry), "run", str(ROOT / "sim" / "experiment1.py"), "--until",
                           "1e7", "--out", str(tmp_path / "o")], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True,
                          preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)
                          ) as proc:
        deadline = time.monotonic() + 60
        trace = tmp_path / "o" / "trace.jsonl"
        while time.monotonic() < deadline and not (trace.exists() and trace.stat().st_size):
            time.sleep(0.2)  # the run is under way once records arrive
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in out + err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert "interrupt" in lines[0].lower() or "sigint" in lines[0].lower()


def test_an_unreadable_model_or_world_file_is_named(tmp_path, capsys, monkeypatch):
    # as root every file is readable, so the refusal of the system is played by Path.open
    import builtins

    model = tmp_path / "locked.py"
    model.write_text("X = 1\n", encoding="utf-8")
    world = tmp_path / "locked.json"
    world.write_text((ROOT / "sim" / "worlds" / "lab.json").read_text(encoding="utf-8"),
                     encoding="utf-8")
    real_path_open, real_open = Path.open, builtins.open

    def refuse(target: Any) -> None:
        if Path(target).name.startswith("locked."):
            raise PermissionError(13, "Permission denied", str(target))

    def path_open(self: Path, *args: Any, **kwargs: Any) -> Any:
        refuse(self)
        return real_path_open(self, *args, **kwargs)

    def plain_open(file: Any, *args: Any, **kwargs: Any) -> Any:
        if isinstance(file, (str, Path)):
            refuse(file)
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr(Path, "open", path_open)
    monkeypatch.setattr(builtins, "open", plain_open)
    assert main(["check", str(model)]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {model}: cannot be read: Permission denied\n"
    code = main(["run", str(ROOT / "sim" / "experiment1.py"), "--world", str(world),
                 "--until", "1", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert err.startswith("error: ")
    assert str(world) in err
    assert "permission denied" in err.lower()
