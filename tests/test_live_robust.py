"""Live runs watched like simulated ones (issue 25, findings 1-4, and the live lines of 13).

1. A lost robot process stops the run (exit 1, one line naming it) and the server stops
   commanding it; a lost server stops the robot and the clients.
2. Rank 0 streams the trace to disk as the batches arrive: a killed run keeps it.
3. A stop at any moment, set-up included, writes the outputs with an ``end`` record.
4. A process that falls behind the wall clock by more than ``--slack`` stops the run.
13. One error line for a live run, not one per process; fleets say they do not run live.

The fast tests build a rank's objects with a transport that sends nowhere; the end-to-end
ones start real live runs over the local transport (a run takes some 10 s to start on a
busy machine: those carry the slow mark, except the stops during the set-up, which are
short).
"""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import simpy
from helpers import SilentTransport, assert_one_line_error

from des_robot.cli import main
from des_robot.live import wire
from des_robot.live.clock import RealTime
from des_robot.live.roles import (
    HOLD,
    LiveOptions,
    Node,
    RobotProcess,
    ServerProcess,
    Setup,
)
from des_robot.trace import read_trace

ROOT = Path(__file__).resolve().parent.parent
EXPERIMENT1 = ROOT / "sim" / "experiment1.py"


def _server(silence: float = 2.0, **kw: object) -> tuple[ServerProcess, SilentTransport]:
    kw.setdefault("on_client_error", "isolate")
    opts = LiveOptions(str(EXPERIMENT1), "unused", transport="local", silence=silence,
                       **kw)  # type: ignore[arg-type]
    setup = Setup.load(opts)
    tx = SilentTransport(0, len(setup.names))
    return ServerProcess(Node(tx, setup, opts)), tx


def _sent(tx: SilentTransport, kind: type, dest: int) -> list:
    return [m for d, data in tx.sent if d == dest
            and type(m := wire.unpack(data).message) is kind]


def at(src: int, message: wire.Message) -> tuple[int, object]:
    return src, wire.pack(message, time.time())


class Deadline(SilentTransport):
    """Sends nowhere, hears nothing, and fails the test if waited on for ``limit`` s."""

    def __init__(self, rank: int, size: int, limit: float) -> None:
        super().__init__(rank, size)
        self.until = time.monotonic() + limit

    def wait(self, timeout: float) -> None:
        if time.monotonic() > self.until:
            raise TimeoutError("the loop did not stop")
        time.sleep(min(timeout, 0.01))


# -- finding 1: the robot and the server are watched -----------------------------------------
def test_a_silent_robot_stops_the_run_and_is_no_longer_commanded() -> None:
    srv, tx = _server(silence=0.3)
    srv.driver.go(5.0, 1)  # a motion under way when the robot goes silent
    srv.handle(*at(1, wire.SegmentMsg(0.0, 1.0, 1.0, 0.0, 0.5, 0.0)))
    began = time.monotonic()
    reason = srv.run(time.time(), 30.0)  # the clients go silent too, and are isolated
    assert reason == "robot-lost"
    assert time.monotonic() - began < 3.0
    assert srv.stop_reason is not None
    assert "robot process" in srv.stop_reason
    assert "0.3 s" in srv.stop_reason
    assert srv.failed[1] == "lost"
    drives = len(_sent(tx, wire.Drive, 1))
    srv.driver.stop()
    srv.driver.go(1.0, 1)
    assert len(_sent(tx, wire.Drive, 1)) == drives, "the server still commands a lost robot"
    assert not srv.driver.moving  # its pose is held where it was last heard of, not driven on


def test_the_robot_stops_when_the_server_goes_silent() -> None:
    opts = LiveOptions(str(EXPERIMENT1), "unused", transport="local", silence=0.3)
    setup = Setup.load(opts)
    node = Node(Deadline(1, len(setup.names), 5.0), setup, opts)
    robot = RobotProcess(node)
    robot.run(time.time())
    assert node.clock is not None
    assert node.clock.stopped == "server-lost"
    assert node.server_lost


def test_the_server_tells_every_rank_it_is_there() -> None:
    srv, tx = _server(silence=0.3)
    srv.handle(*at(1, wire.Records([])))
    srv.node.start_clock(time.time(), srv.handle)
    # a run of 0.6 s, every rank talking: the server's signs of life reach each of them
    assert srv.node.clock is not None
    srv.node.clock.ticks.append(lambda: [srv.heard.update({r: time.monotonic()})
                                         for r in range(1, 4)])
    srv.run(time.time(), 0.6)
    for rank in range(1, 4):
        assert _sent(tx, wire.Alive, rank), rank


# -- finding 2: the trace streamed by rank 0 ------------------------------------------------
def test_rank_0_streams_the_trace_in_time_order_as_batches_arrive(tmp_path: Path) -> None:
    from des_robot.live.outputs import TraceStream

    srv, _tx = _server()
    srv.stream = TraceStream(tmp_path / "trace.jsonl")
    speed = srv.node.opts.speed
    srv.node.start_clock(time.time() - 10.0 / speed, srv.handle)  # 10 simulated s in
    srv.handle(*at(1, wire.Records([{"t": 4.0, "kind": "scan", "ranges": [1.0]},
                                    {"t": 9.5, "kind": "scan", "ranges": [2.0]}])))
    srv.handle(*at(2, wire.Records([{"t": 3.0, "kind": "probe", "client": "c"}])))
    srv._stream()
    on_disk = list(read_trace(tmp_path / "trace.jsonl"))
    times = [r["t"] for r in on_disk]
    assert times == sorted(times)
    assert times[0] == 0.0
    assert on_disk[0]["kind"] == "start"
    assert {3.0, 4.0} <= set(times)
    assert max(times) <= 10.0 - HOLD * speed + 0.05  # the newest are held back
    srv.stream.close()


# -- finding 4: a run that does not keep up stops --------------------------------------------
def test_a_clock_that_falls_behind_by_more_than_the_slack_stops() -> None:
    env = simpy.Environment()
    env.timeout(1.0)
    clock = RealTime(env, SilentTransport(0, 2), lambda _s, _m: None,  # type: ignore[arg-type]
                     time.time() - 0.01, 1000.0, slack=1.0)  # 10 simulated s already
    clock.step()
    assert clock.stopped == "behind"
    assert clock.behind == pytest.approx(9.0, abs=1.0)


def test_within_the_slack_the_clock_goes_on() -> None:
    env = simpy.Environment()
    env.timeout(1.0)
    clock = RealTime(env, SilentTransport(0, 2), lambda _s, _m: None,  # type: ignore[arg-type]
                     time.time() - 1.2, 1.0, slack=1.0)  # 0.2 s late
    clock.step()
    assert clock.stopped is None
    assert clock.behind is None


def test_a_rank_that_falls_behind_stops_the_run_with_a_message() -> None:
    srv, _tx = _server(speed=50.0)
    clock = srv.node.start_clock(time.time(), srv.handle)
    srv.handle(*at(1, wire.Behind("robot", 3.5)))
    assert clock.stopped == "behind"
    assert srv.stop_reason is not None
    assert "robot process fell 3.50 simulated s behind" in srv.stop_reason
    assert "--speed 50" in srv.stop_reason
    assert "--slack 1" in srv.stop_reason


def test_slack_must_be_positive(capsys: pytest.CaptureFixture) -> None:
    assert main(["live", str(EXPERIMENT1), "--transport", "local", "--slack", "0"]) == 2
    assert_one_line_error(capsys.readouterr().err, r"--slack: '0' must be a number > 0")


# -- finding 3: a stop during the set-up ----------------------------------------------------
def _catches(pid: int, sig: int) -> bool:
    """Whether process ``pid`` has a handler for ``sig`` (/proc/PID/status, SigCgt)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    mask = int(next(ln.split()[1] for ln in status.splitlines() if ln.startswith("SigCgt")),
               16)
    return bool(mask >> (sig - 1) & 1)


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(c) for c in text.split()]


def _gone(pids: list[int]) -> bool:
    return not [p for p in pids if Path(f"/proc/{p}").exists()
                and "zombie" not in Path(f"/proc/{p}/status").read_text()]


@pytest.mark.parametrize("moment", ["loading", "workers-starting"])
def test_a_stop_during_the_set_up_writes_the_outputs_with_an_end(tmp_path: Path,
                                                                 moment: str) -> None:
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "des_robot.cli", "live", str(EXPERIMENT1),
                             "--transport", "local", "--until", "30", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    children: list[int] = []
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and proc.poll() is None:
            if moment == "loading" and _catches(proc.pid, signal.SIGTERM):
                break
            if moment == "workers-starting" and len(_children(proc.pid)) >= 4:
                children = _children(proc.pid)
                break
            time.sleep(0.01)
        assert not (out / "ranks.json").exists(), "too late: the run had started"
        began = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        _stdout, stderr = proc.communicate(timeout=60)
        took = time.monotonic() - began
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, stderr
    assert took < 10.0, f"{took:.1f} s to stop"
    recs = list(read_trace(out / "trace.jsonl"))
    assert [r["kind"] for r in recs] == ["start", "end"]
    assert recs[-1]["t"] == 0.0
    assert recs[-1]["reason"] == "SIGTERM"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stopped"] == "SIGTERM"
    assert "Traceback" not in stderr
    time.sleep(0.3)
    assert _gone(children), "processes left behind"


# -- 13: the live messages ---------------------------------------------------------------
def test_a_fleet_scenario_live_says_fleets_do_not_run_live(capsys: pytest.CaptureFixture
                                                           ) -> None:
    code = main(["live", str(ROOT / "sim" / "fleet.py"), "--transport", "local"])
    assert code == 2
    assert_one_line_error(capsys.readouterr().err, r"fleet\.py.*fleets do not run live")


def test_under_an_mpirun_only_rank_0_says_what_is_wrong(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch,
                                                        capsys: pytest.CaptureFixture
                                                        ) -> None:
    bad = ROOT / "tests" / "bad_inputs" / "scenario_client_not_callable.py"
    monkeypatch.setenv("OMPI_COMM_WORLD_SIZE", "4")
    for rank in range(4):  # what each rank of `mpirun -n 4 des-robot live BAD.py` does
        monkeypatch.setenv("OMPI_COMM_WORLD_RANK", str(rank))
        assert main(["live", str(bad), "--out", str(tmp_path)]) == 2
    assert_one_line_error(capsys.readouterr().err,
                          r"scenario_client_not_callable\.py:7: TypeError")


# -- end to end: a robot or a server killed ------------------------------------------------
def _start(tmp_path: Path, *extra: str) -> tuple[subprocess.Popen[str], Path, dict[str, int]]:
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "des_robot.cli", "live", str(EXPERIMENT1),
                             "--transport", "local", "--until", "60", "--speed", "2",
                             "--out", str(out), *extra], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    deadline = time.monotonic() + 180.0
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            ranks = json.loads((out / "ranks.json").read_text())["ranks"]
        except (OSError, ValueError):
            time.sleep(0.1)
            continue
        return proc, out, {r["name"]: r["pid"] for r in ranks}
    proc.kill()
    raise AssertionError(f"the run did not start: {proc.communicate()[1]}")


@pytest.mark.slow
def test_a_killed_robot_process_stops_the_run_with_one_line(tmp_path: Path) -> None:
    proc, out, pids = _start(tmp_path)
    try:
        time.sleep(4.0)
        os.kill(pids["robot"], signal.SIGKILL)
        _stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1
    assert_one_line_error(stderr, r"robot process \(rank 1\) sent nothing for 2 s")
    recs = list(read_trace(out / "trace.jsonl"))
    assert recs[-1]["kind"] == "end"
    assert recs[-1]["reason"] == "robot-lost"
    assert recs[-1]["t"] < 30.0
    assert json.loads((out / "summary.json").read_text())["stopped"] == "robot-lost"


@pytest.mark.slow
def test_a_killed_server_keeps_the_streamed_trace(tmp_path: Path) -> None:
    proc, out, pids = _start(tmp_path)
    try:
        time.sleep(6.0)  # 12 simulated s
        t0 = json.loads((out / "ranks.json").read_text())["t0"]
        os.kill(pids["server"], signal.SIGKILL)
        killed_at = (time.time() - t0) * 2.0
        _stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1
    assert "Traceback" not in stderr
    assert_one_line_error(stderr, r"server process \(rank 0\) ended with signal 9 before "
                                  r"writing its outputs; the trace streamed until then is in")
    recs = list(read_trace(out / "trace.jsonl"))
    times = [r["t"] for r in recs]
    assert times == sorted(times)
    assert recs[0]["kind"] == "start"
    assert {"scan", "select", "motion"} <= {r["kind"] for r in recs}
    # all but the last second or so of wall time (HOLD, and a batch in flight)
    assert max(times) > killed_at - (HOLD + 1.0) * 2.0, (max(times), killed_at)


@pytest.mark.slow
def test_a_speed_the_machine_cannot_keep_up_with_stops_the_run(tmp_path: Path) -> None:
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "des_robot.cli", "live", str(EXPERIMENT1),
                          "--transport", "local", "--until", "60", "--speed", "1000",
                          "--out", str(out)], capture_output=True, text=True, timeout=180,
                         check=False)
    assert run.returncode == 1
    assert_one_line_error(run.stderr, r"behind the wall clock at --speed 1000")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stopped"] == "behind"
    assert "behind" in summary["stop_message"]


def test_live_options_carry_the_slack_to_the_workers() -> None:
    from des_robot.live.launch import _worker_argv

    argv = _worker_argv(dataclasses.replace(
        LiveOptions(str(EXPERIMENT1), "o", transport="local"), slack=0.5), "local")
    assert argv[argv.index("--slack") + 1] == "0.5"


USER_CODE = '''
def boom(*_args, **_kw):
    raise ValueError("a value the user's code refuses")
'''


def _user_boom(tmp_path: Path):
    import importlib.util

    path = tmp_path / "userbad.py"
    path.write_text(USER_CODE, encoding="utf-8")
    spec = importlib.util.spec_from_file_location("userbad", path)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.boom


def test_a_live_error_in_user_code_names_its_file_and_line(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture
                                                          ) -> None:
    boom = _user_boom(tmp_path)
    monkeypatch.setattr(Setup, "load", classmethod(lambda cls, opts: boom()))
    assert main(["live", str(EXPERIMENT1), "--transport", "local"]) == 2
    assert_one_line_error(capsys.readouterr().err,
                          r"userbad\.py:3: ValueError: a value the user's code refuses")


def test_a_server_failing_in_user_code_names_its_file_and_line(tmp_path: Path) -> None:
    srv, _tx = _server()
    srv._watch = _user_boom(tmp_path)  # type: ignore[method-assign]
    assert srv.run(time.time(), 5.0) == "error"
    assert srv.stop_reason is not None
    assert "ValueError: a value the user's code refuses (in boom, " in srv.stop_reason
    assert "userbad.py:3)" in srv.stop_reason


def test_a_full_disk_under_a_live_run_names_the_file_in_one_error_line(tmp_path: Path) -> None:
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full here")
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").symlink_to("/dev/full")  # a disk that fills at the summary
    run = subprocess.run([sys.executable, "-m", "des_robot.cli", "live", str(EXPERIMENT1),
                          "--transport", "local", "--until", "2", "--out", str(out)],
                         capture_output=True, text=True, timeout=180, check=False)
    assert run.returncode == 1
    errors = [ln for ln in run.stderr.splitlines() if ln.startswith("error:")]
    assert errors == [f"error: {out / 'summary.json'}: no space left on device"], run.stderr
    assert "Traceback" not in run.stderr
    assert (out / "trace.jsonl").stat().st_size > 0  # the streamed trace is kept
