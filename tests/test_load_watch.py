"""Loading and inputs: the load watch, non-regular files, bounded ``.gen`` ranges, monitor's
streaming of a trace and outputs that name their file on a full disk (issue 25)."""

from __future__ import annotations

import errno
import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import pytest

from des_robot.analysis.supervisory import from_gen
from des_robot.analysis.supervisory.gen import MAX_STATES, parse_gen
from des_robot.analysis.supervisory.supervisor import monitor, trace_events
from des_robot.cli import main
from des_robot.cli import monitor as monitor_cli
from des_robot.core.loader import (
    LOAD_FLOOR,
    LOAD_LIMIT_ENV,
    load_file,
    load_model,
    regular_file,
)
from des_robot.errors import GenFormatError, ModelLoadError, writing
from des_robot.trace.records import Trace

ROOT = Path(__file__).resolve().parent.parent
LABMATE = ROOT / "models" / "labmate.py"
POSIX = pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="needs POSIX timers")


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_error(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: "), err
    assert "Traceback" not in err
    return lines[0]


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


# -- the load watch --------------------------------------------------------------------------


def _cli_with(argv: tuple[str, ...] | list[str], env: dict[str, str]
              ) -> subprocess.CompletedProcess[str]:
    """The command line in a fresh process: a read that blocks fails by the timeout."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), **env}
    env.pop("DES_ROBOT_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "des_robot.cli", *argv], cwd=ROOT,
                          capture_output=True, text=True, timeout=120, env=env)


def _in_child(code: str, limit: str = "0.3") -> subprocess.CompletedProcess[str]:
    """Run ``code`` in a fresh Python with the load limit set; a load that is never stopped
    fails the test by the timeout instead of hanging the suite."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), LOAD_LIMIT_ENV: limit}
    env.pop("DES_ROBOT_DEBUG", None)
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=ROOT,
                          capture_output=True, text=True, timeout=60, env=env)


_LOAD = """\
    import signal, sys
    from des_robot.errors import ModelLoadError
    from des_robot.core.loader import load_file
    from des_robot.experiments.scenario import load_scenario
    try:
        {call}({path!r})
    except ModelLoadError as exc:
        print(exc)
    # disarmed, the handler put back
    print(signal.getsignal(signal.SIGALRM) is signal.SIG_DFL,
          signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0))
    """


@POSIX
def test_check_of_a_model_that_loops_at_import_stops_naming_its_line(tmp_path):
    path = write(tmp_path, "loops.py", """\
        x = 1
        while True:
            x += 1
        """)
    done = _cli_with(("check", str(path)), {LOAD_LIMIT_ENV: "0.3"})
    line = one_error(done.stderr)
    assert done.returncode == 2
    # the loop's test or its body, as the interpreter reports the line it was interrupted at
    assert any(f"{path}:{n}: still loading after 0.3 s" in line for n in (2, 3)), line
    assert LOAD_LIMIT_ENV in line


@POSIX
def test_run_wall_limit_bounds_the_loading_too(tmp_path):
    # the load watch's own limit is far off (60 s): --wall-limit stops the load, exit 124
    path = write(tmp_path, "loops.py", """\
        x = 1
        while True:
            x += 1
        """)
    done = _cli_with(("run", str(path), "--wall-limit", "0.5", "--out", str(tmp_path / "o")),
                     {})
    line = one_error(done.stderr)
    assert done.returncode == 124
    # a limit below the floor leaves the loads the floor
    assert any(f"{path}:{n}: still loading after {LOAD_FLOOR:g} s (stopped by --wall-limit; "
               f"loading gets at least {LOAD_FLOOR:g} s)" in line for n in (2, 3)), line
    # and one above it is the load's limit
    done = _cli_with(("run", str(path), "--wall-limit", "5.5", "--out", str(tmp_path / "o")),
                     {})
    assert done.returncode == 124
    assert "still loading after 5.5 s (stopped by --wall-limit" in one_error(done.stderr)


@POSIX
def test_a_stopped_load_leaves_no_timer_and_the_old_handler(tmp_path):
    path = write(tmp_path, "loops.py", "while True:\n    pass\n")
    done = _in_child(_LOAD.format(call="load_file", path=str(path)))
    assert done.stdout.splitlines()[-1] == "True True", done.stdout + done.stderr
    assert "loops.py:" in done.stdout


@POSIX
def test_a_normal_load_is_not_stopped_and_leaves_no_timer(monkeypatch):
    monkeypatch.setenv(LOAD_LIMIT_ENV, "30")
    assert load_model(LABMATE).name
    assert signal.getsignal(signal.SIGALRM) is signal.SIG_DFL
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


@POSIX
def test_a_load_that_swallows_the_stop_is_stopped_again(tmp_path):
    path = write(tmp_path, "stubborn.py", """\
        try:
            while True:
                pass
        except BaseException:
            pass
        while True:
            pass
        """)
    done = _in_child(_LOAD.format(call="load_file", path=str(path)), limit="0.2")
    assert re.search(r"stubborn\.py:[67]: still loading", done.stdout), done.stdout


@POSIX
def test_a_loop_in_a_module_the_file_imports_names_both_lines(tmp_path):
    write(tmp_path, "helper_loop.py", "def spin():\n    while True:\n        pass\n")
    path = write(tmp_path, "uses_helper.py", f"""\
        import sys
        sys.path.insert(0, {str(tmp_path)!r})
        import helper_loop
        helper_loop.spin()
        """)
    done = _in_child(_LOAD.format(call="load_file", path=str(path)), limit="0.2")
    assert re.search(r"uses_helper\.py:4 \(in \S*helper_loop\.py:[23]\): still loading "
                     r"after 0\.2 s", done.stdout), done.stdout


@POSIX
def test_a_scenario_function_that_never_returns_is_stopped(tmp_path):
    path = write(tmp_path, "draws.py", """\
        def scenario(n: int = 1):
            while True:
                n += 1
        """)
    done = _in_child(_LOAD.format(call="load_scenario", path=str(path)), limit="0.2")
    assert re.search(r"draws\.py:[23]: still running scenario\(\) after 0\.2 s",
                     done.stdout), done.stdout


@POSIX
def test_the_watch_leaves_another_s_alarm_handler_alone(tmp_path, monkeypatch):
    monkeypatch.setenv(LOAD_LIMIT_ENV, "0.1")
    path = write(tmp_path, "slow.py", "import time\ntime.sleep(0.3)\nX = 1\n")

    def theirs(_sig, _frame):  # a run's watch, say: it covers the load itself
        pass

    old = signal.signal(signal.SIGALRM, theirs)
    try:
        assert load_file(path).X == 1  # not stopped: the watch was not armed
        assert signal.getsignal(signal.SIGALRM) is theirs
    finally:
        signal.signal(signal.SIGALRM, old)


def test_a_load_in_a_worker_thread_is_not_watched(tmp_path, monkeypatch):
    monkeypatch.setenv(LOAD_LIMIT_ENV, "0.05")
    path = write(tmp_path, "slow.py", "import time\ntime.sleep(0.3)\nX = 2\n")
    got: list[object] = []
    worker = threading.Thread(target=lambda: got.append(load_file(path).X))
    worker.start()
    worker.join(30)
    assert got == [2]  # signals only reach the main thread: a watch there would have failed


def test_a_bad_load_limit_names_the_variable(tmp_path, monkeypatch):
    monkeypatch.setenv(LOAD_LIMIT_ENV, "soon")
    with pytest.raises(ModelLoadError, match=rf"{LOAD_LIMIT_ENV}='soon' must be a number"):
        load_file(write(tmp_path, "m.py", "X = 1\n"))
    monkeypatch.setenv(LOAD_LIMIT_ENV, "off")
    assert load_file(write(tmp_path, "m2.py", "X = 1\n")).X == 1


# -- non-regular files -----------------------------------------------------------------------


@pytest.fixture
def fifo(tmp_path):
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs here")
    path = tmp_path / "pipe"
    os.mkfifo(path)
    return path




@pytest.mark.parametrize("command", ["check", "monitor", "gen", "world", "view"])
def test_every_reader_refuses_a_fifo_instead_of_blocking(tmp_path, fifo, command):
    named = fifo.with_suffix({"check": ".py", "gen": ".gen", "world": ".json"}.get(command, ""))
    if named != fifo:
        fifo.rename(named)
    argv = {"check": ["check", str(named)],
            "monitor": ["monitor", str(named), "--spec", f"{LABMATE}:at-most-two-turns"],
            "gen": ["monitor", str(ROOT / "tests" / "bad_inputs" / "trace_no_kind.jsonl"),
                    "--spec", str(named)],
            "world": ["run", str(ROOT / "sim" / "experiment2.py"), "--world", str(named),
                      "--out", str(tmp_path / "o")],
            "view": ["view", str(named)]}[command]
    done = _cli_with(argv, {})
    line = one_error(done.stderr)
    assert done.returncode == 2
    assert f"{named}: a FIFO, not a" in line, line


def test_regular_file_names_what_a_path_is():
    assert regular_file(LABMATE) == LABMATE
    with pytest.raises(ModelLoadError, match="a folder, not a trace file"):
        regular_file(ROOT, "trace file")
    with pytest.raises(GenFormatError, match=r"nope\.gen: no such file"):
        regular_file(ROOT / "nope.gen", error=GenFormatError)
    if Path("/dev/zero").exists():  # read for ever, were it opened
        with pytest.raises(ModelLoadError, match="/dev/zero: a character device, not a file"):
            regular_file("/dev/zero")


# -- bounded .gen ranges ---------------------------------------------------------------------

GEN = """<Generator name="big">
<Alphabet>
"a" +C+
</Alphabet>
<States>
<Consecutive> 1 {hi} </Consecutive>
</States>
<TransRel>
</TransRel>
<InitStates> 1 </InitStates>
<MarkedStates> </MarkedStates>
</Generator>
"""


def test_a_gen_range_of_ten_billion_states_is_refused_naming_the_line(tmp_path):
    path = tmp_path / "big.gen"
    path.write_text(GEN.format(hi=9999999999), encoding="utf-8")
    with pytest.raises(GenFormatError, match=rf"big\.gen:6: States: <Consecutive> 1 "
                                             rf"9999999999 names 9999999999 states; des-robot "
                                             rf"reads at most {MAX_STATES} states"):
        from_gen(path)


def test_ranges_are_bounded_together_and_a_small_one_still_reads():
    two = GEN.format(hi=MAX_STATES // 2).replace(
        "</States>", f"<Consecutive> {MAX_STATES} {MAX_STATES * 2} </Consecutive>\n</States>")
    with pytest.raises(GenFormatError, match="reads at most"):
        parse_gen(two)
    assert parse_gen(GEN.format(hi=5)).n == 5


# -- monitor streams the trace ---------------------------------------------------------------


def _fleet_trace(tmp_path: Path, robots: int) -> tuple[Path, list[dict]]:
    """A fleet's trace: every robot drives, some reverse after a bump (a violation)."""
    records: list[dict] = []
    for k in range(40):
        t = float(k)
        for n in range(robots):
            name = f"r{n}"
            if k == 0:
                records.append({"t": t, "kind": "start", "robot": name})
            elif k == 10 and n % 2:
                records.append({"t": t, "kind": "state", "from": "FORWARD", "to": "FAULT",
                                "cause": "BUMP", "robot": name})
            elif k == 20 and n % 2:
                records.append({"t": t, "kind": "state", "from": "FAULT", "to": "IDLE",
                                "cause": "RESET", "robot": name})
            elif k == 30 and n % 4 == 1:
                records.append({"t": t, "kind": "state", "from": "IDLE", "to": "BACKWARD",
                                "cause": "GO-BKWD", "robot": name})
            elif k == 1:
                records.append({"t": t, "kind": "state", "from": "IDLE", "to": "FORWARD",
                                "cause": "GO-FRWD", "robot": name})
            else:
                records.append({"t": t, "kind": "scan", "robot": name, "ranges": [1.0] * 3})
    path = tmp_path / "trace.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    return path, records


@pytest.mark.parametrize("group", [2, 64])
def test_monitor_s_streamed_verdicts_are_each_robot_s_own(tmp_path, capsys, monkeypatch,
                                                          group):
    # more robots than one reading's group, and chunks smaller than a robot's records: the
    # verdicts are those of the library run over each robot's whole record list
    monkeypatch.setattr(monitor_cli, "GROUP", group)
    monkeypatch.setattr(monitor_cli, "_CHUNK", 3)
    monkeypatch.setattr(monitor_cli, "_QUEUED", 2)
    path, records = _fleet_trace(tmp_path, 7)
    spec = monitor_cli.resolve_spec(f"{LABMATE}:no-back-after-bump")
    code, out, err = run(capsys, "monitor", path, "--spec", f"{LABMATE}:no-back-after-bump")
    assert err == ""
    assert code == 1
    for n in range(7):
        events = list(trace_events(records, spec.events, robot=f"r{n}"))
        verdict = monitor(spec, (e for _, _, e in events))
        if verdict is None:
            assert f"robot r{n}: {len(events)} events of 'no-back-after-bump', none leaves" \
                   in out
        else:
            record = events[verdict.index][1]
            assert f"robot r{n}: violation of 'no-back-after-bump' at t={record['t']}: " \
                   f"{verdict.event} is not allowed in state {verdict.state}" in out
    assert out.count("violation of") == 2  # r1 and r5
    assert [line.split(":")[1] for line in out.splitlines() if "robot r" in line] == \
           [f" robot r{n}" for n in range(7)]  # in the order of their first record


def test_monitor_still_refuses_a_bad_line_after_a_violation(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(monitor_cli, "_CHUNK", 2)
    path, _ = _fleet_trace(tmp_path, 2)
    with path.open("a", encoding="utf-8") as fh:
        fh.write('{"t": 99.0}\n{"t": 100.0, "kind": "end"}\n')  # a record with no kind
    code, out, err = run(capsys, "monitor", path, "--spec", f"{LABMATE}:no-back-after-bump")
    assert code == 2
    assert out == ""
    assert "not a trace record" in one_error(err)


# -- outputs on a full disk ------------------------------------------------------------------


def test_a_full_disk_under_the_trace_names_the_trace(tmp_path):
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full here")
    link = tmp_path / "trace.jsonl"
    link.symlink_to("/dev/full")
    trace = Trace(link)
    trace.emit(0.0, "start")
    with pytest.raises(OSError, match="No space left on device") as exc:
        trace.emit(1.0, "end")  # an end record flushes
    assert exc.value.filename == str(link)
    with pytest.raises(OSError):
        trace.close()


def test_render_on_a_full_disk_is_one_line_naming_the_file(tmp_path, capsys, monkeypatch):
    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Path, "write_text", full)
    code, _, err = run(capsys, "render", LABMATE, "--out", tmp_path / "r", "--format", "dot")
    line = one_error(err)
    assert code == 2
    assert f"{tmp_path / 'r'}" in line, line
    assert ".dot: no space left on device" in line, line


def test_writing_keeps_a_name_the_error_has():
    with pytest.raises(OSError) as exc, writing("b"):
        raise FileNotFoundError(errno.ENOENT, "gone", "a")
    assert exc.value.filename == "a"
