"""``des-robot live``: the same client code in the simulator and in its own process, faults
(a client process killed, a client that hangs), a clean stop on SIGTERM with no process left,
and the measured message latencies within the budget docs/live.md states.

The live runs are slow (processes start, import numpy and shapely, and run in wall-clock
time): they carry the slow mark. Each runs over MPI when mpirun and mpi4py are there, else
over the local transport.
"""

from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import SilentTransport, assert_one_line_error, replay_data

from des_robot.cli import main
from des_robot.core.commands import Command
from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.experiments.build import prepare
from des_robot.experiments.run import run_scenario
from des_robot.experiments.scenario import load_scenario
from des_robot.live import wire
from des_robot.live.clock import stats
from des_robot.live.context import LiveContext
from des_robot.live.outcome import LiveOutcome
from des_robot.live.outputs import merge, write_outputs
from des_robot.live.roles import (
    ClientProcess,
    LiveOptions,
    Node,
    RobotProcess,
    ServerProcess,
    Setup,
    Stop,
    await_go,
)
from des_robot.runtime.context import Context
from des_robot.runtime.guard import guard
from des_robot.runtime.messages import LockMsg, Reject, command_msg
from des_robot.trace import read_trace
from des_robot.trace.distribution import distribution
from des_robot.trace.metrics import broadcast_intervals, scan_to_broadcast

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "models" / "labmate.py"
EXPERIMENT1 = ROOT / "sim" / "experiment1.py"
HAVE_MPI = shutil.which("mpirun") is not None and \
    subprocess.run([sys.executable, "-c", "import mpi4py"], check=False).returncode == 0
TRANSPORT = "mpi" if HAVE_MPI else "local"

MEDIAN_BUDGET_MS = 20.0
"""docs/live.md: the median latency of every channel stays below 20 ms on this machine."""

PROBE = '''
import math
from des_robot import Scenario, collision_avoidance, custom, navigator
from des_robot.core.sensors import ClientKind
from des_robot.runtime.context import Context
from des_robot.runtime.messages import command_msg


def probe(ctx):
    """A user's own client: every look at the interface the stock clients use."""
    sensor = sorted(ctx.sensors)[0]
    while True:
        yield ctx.next_scan()
        ring = ctx.ring()
        events = ctx.events({"front": "LS-FRWD"})
        yield ctx.decide()
        pos = yield from ctx.ask("GET-POSITION")
        ctx.trace.emit(ctx.env.now, "probe", client=ctx.name, proto=isinstance(ctx, Context),
                       n=len(ring), read=ctx.read(sensor), front=events["front"],
                       x=None if pos is None else pos.x, state=ctx.state)
        yield from ctx.pause(2.0)
{hang}

scenario = Scenario(
    name="probe", model={model!r}, world="lab",
    clients=[collision_avoidance(), navigator(period=0.7),
             custom("probe", probe, priority=5){more}],
    until=30.0, seed=0)
'''

HANGER = '''

def hanger(ctx):
    yield ctx.env.timeout(3.0)
    while True:  # a bug: never yields again
        math.sqrt(2.0)
'''


def probe_scenario(tmp_path: Path, *, hang: bool = False) -> Path:
    path = tmp_path / "probe.py"
    text = PROBE.replace("{model!r}", repr(str(MODEL))).replace(
        "{hang}", HANGER if hang else "").replace(
        "{more}", ', custom("hanger", hanger, priority=7)' if hang else "")
    path.write_text(text, encoding="utf-8")
    return path


def live(args: list[str], *, timeout: float = 240.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "des_robot.cli", "live", *args],
                          capture_output=True, text=True, timeout=timeout, check=False)


def records(out: Path) -> list[dict]:
    return list(read_trace(out / "trace.jsonl"))


def processes_of(token: str) -> list[int]:
    """Pids of processes whose command line names ``token`` (a run's output folder)."""
    pids = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if token.encode() in cmd and b"des_robot.cli" in cmd:
            pids.append(int(pid))
    return pids


def wait_started(out: Path, launcher: subprocess.Popen, *, then: float = 4.0,
                 timeout: float = 180.0) -> dict[str, int]:
    """Until rank 0 has given the start (``ranks.json``), then ``then`` s; pid per name."""
    deadline = time.monotonic() + timeout
    path = out / "ranks.json"
    while time.monotonic() < deadline and launcher.poll() is None:
        if path.exists():
            try:
                ranks = json.loads(path.read_text())["ranks"]
            except ValueError:  # being written
                time.sleep(0.1)
                continue
            time.sleep(then)
            return {r["name"]: r["pid"] for r in ranks}
        time.sleep(0.1)
    raise AssertionError(f"the run in {out} did not start")


# -- fast: the interface, the measures -----------------------------------------------------
class FakeTransport(SilentTransport):
    """Rank 3 of 4, keeping what it is asked to send."""

    def __init__(self, rank: int = 3, size: int = 4) -> None:
        super().__init__(rank, size)

    def messages(self, kind: type, *dests: int) -> list:
        """The messages of class ``kind`` sent to any of ``dests``, oldest first."""
        return [m for dest, data in self.sent if dest in dests
                and type(m := wire.unpack(data).message) is kind]  # type: ignore[arg-type]


def at(src: int, message: wire.Message) -> tuple[int, object]:
    """``message`` as rank ``src`` sends it now: the arguments of a process's ``handle``."""
    return src, wire.pack(message, time.time())


def test_both_contexts_implement_the_client_interface() -> None:
    sim = prepare(load_scenario(EXPERIMENT1)).sim
    assert all(isinstance(ctx, Context) for ctx in sim.contexts.values())
    opts = LiveOptions(str(EXPERIMENT1), "unused", transport="local")
    tx = FakeTransport()
    client = ClientProcess(Node(tx, Setup.load(opts), opts))
    assert isinstance(client.ctx, LiveContext)
    assert isinstance(client.ctx, Context)
    # the navigator, unchanged, sends its command to rank 0 through the live context
    client.node.env.process(guard(client.node.env, "navigator", client.process(client.ctx),
                                  client._fail))
    client.node.env.run(until=1.0)
    cmds = [m.message for m in tx.messages(wire.ToServer, 0)]
    assert [c.command.name for c in cmds] == ["GO-FRWD", "GO-FRWD"]
    assert cmds[0].sender.name == "navigator"


class ServerSide(FakeTransport):
    def __init__(self) -> None:
        super().__init__(0, 4)


def test_server_process_follows_the_robot_and_ignores_a_stale_done() -> None:
    """The server's controller over the RemoteDriver: drive messages, done, bumpers."""
    opts = LiveOptions(str(EXPERIMENT1), "unused", transport="local")
    tx = ServerSide()
    srv = ServerProcess(Node(tx, Setup.load(opts), opts))
    env = srv.node.env
    ctl = srv.controller
    nav = srv.outboxes[3]
    nav.send(command_msg(ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 9),
                         srv.node.setup.model.commands.make("GO-FRWD", 20), 0.0, 1))
    env.run(until=0.1)
    assert tx.messages(wire.Drive, 1) == [wire.Drive(1, "go", (pytest.approx(0.508), 1))]
    assert ctl.state == "FORWARD"
    # the robot reports its segment: the position follows it exactly
    srv.handle(*at(1, wire.SegmentMsg(0.1, 0.8, 5.0, 0.0, 0.3, 0.0)))
    assert srv.driver.get_position().x == pytest.approx(0.8 + 0.3 * (env.now - 0.1))
    srv.handle(*at(1, wire.Done(0)))  # a done of an older command: not this one's
    assert ctl.state == "FORWARD"
    srv.handle(*at(1, wire.Done(1)))
    assert ctl.state == "IDLE"
    nav.send(command_msg(ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 9),
                         srv.node.setup.model.commands.make("GO-FRWD", 0), env.now, 2))
    env.run(until=0.3)
    srv.handle(*at(1, wire.Contact(2, "front", 0.0, 0.8, 5.0, 0.0, None)))
    assert ctl.state == "FAULT"
    env.run(until=0.4)
    told = [m.message for m in tx.messages(wire.ToClient, 2, 3)]
    assert any(getattr(b, "state", None) == "FAULT" for b in told)
    assert tx.messages(wire.Drive, 1)[-1].action == "stop"
    kinds = [r["kind"] for r in srv.node.trace.records]
    assert kinds[0] == "start"
    assert "emergency" in kinds
    assert "motion" in kinds


def test_user_client_runs_in_the_simulator(tmp_path: Path) -> None:
    """The very client file the live tests run, in the simulator: every call answers."""
    result = run_scenario(probe_scenario(tmp_path), tmp_path / "out", plots=False)
    probes = [r for r in records(tmp_path / "out") if r["kind"] == "probe"]
    assert len(probes) >= 5
    assert all(p["proto"] and p["n"] == 24 for p in probes)
    assert all(p["front"] in ("c", "f") for p in probes)
    assert any(p["x"] is not None for p in probes)
    assert result.summary["commands_sent"]["navigator"] > 10


def test_reaction_latency_and_response_time_from_a_trace() -> None:
    recs = [{"t": 0.0, "kind": "scan"},
            {"t": 0.25, "kind": "scan"},
            {"t": 0.3, "kind": "command", "client": "ca", "command": "TURN-LEFT", "arg": 20.0},
            {"t": 0.35, "kind": "broadcast", "sender": "nav", "command": "GO-FRWD",
             "arg": 0.0},
            {"t": 0.7, "kind": "broadcast", "sender": "ca", "command": "TURN-LEFT",
             "arg": 20.0},
            {"t": 0.9, "kind": "broadcast", "sender": "robot", "command": "DONE", "arg": None},
            {"t": 1.0, "kind": "broadcast", "sender": "ca", "command": "STOP", "arg": None}]
    assert scan_to_broadcast(recs, "ca") == [pytest.approx(0.45)]  # from the scan at 0.25
    assert broadcast_intervals(recs) == [pytest.approx(0.35), pytest.approx(0.3)]
    d = distribution([0.001, 0.002, 0.003, 0.004])
    assert d["n"] == 4
    assert d["median"] == pytest.approx(2.5)
    assert d["max"] == pytest.approx(4.0)
    assert stats([])["median"] is None
    assert stats([0.5])["p99"] == pytest.approx(500.0)


NAVIGATOR = ClientSpec("navigator", ClientKind.GENERAL_CONTROLLER, 9)
ONE_OF_EACH = [wire.Ready(2, "host", 123), wire.Ping(1.5), wire.Pong(1.5), wire.Go(1e9),
               wire.Stop(), wire.Records([{"t": 0.0, "kind": "start"}]),
               wire.Bye({"rank": 2, "latency": {}}), wire.Drive(4, "turn", (0.3, -1)),
               wire.Done(4), wire.SegmentMsg(0.1, 0.8, 5.0, 0.0, 0.3, 0.0),
               wire.ScanMsg(0.25, [1.0] * 24), wire.Contact(4, "front", 0.0, 0.8, 5.0, 0.0, None),
               wire.ToServer(LockMsg(NAVIGATOR, "steer", True, 0.5)),
               wire.ToClient(Reject(Command("GO-FRWD", 20.0), "FAULT", "not in FAULT")),
               wire.Failed("navigator", "exception", "client 'navigator' raised"),
               wire.GoalMsg(12.0), wire.Alive(), wire.Behind("robot", 1.5)]


def test_every_wire_message_crosses_a_pickling_transport_unchanged() -> None:
    assert {type(m) for m in ONE_OF_EACH} == set(wire.KINDS)
    for m in ONE_OF_EACH:
        data = pickle.dumps(wire.pack(m, 7.25), protocol=pickle.HIGHEST_PROTOCOL)
        assert b"des_robot.live" not in data  # plain values on the wire: cheap to pickle
        assert wire.unpack(pickle.loads(data)) == wire.Envelope(m, 7.25)


def test_latency_is_noted_per_channel_but_not_for_the_set_up_and_the_records() -> None:
    opts = LiveOptions(str(EXPERIMENT1), "unused", transport="local")
    node = Node(ServerSide(), Setup.load(opts), opts)
    assert node.received(*at(1, wire.Done(1))) == wire.Done(1)
    node.received(*at(3, wire.ToServer(LockMsg(NAVIGATOR, "steer", True, 0.5))))
    for m in (wire.Ready(1, "h", 1), wire.Pong(0.0), wire.Records([]), wire.Bye({})):
        node.received(*at(1, m))
    assert sorted(node.latency) == ["navigator->server", "robot->server"]
    assert len(node.latency["robot->server"]) == 1
    assert 0.0 <= node.latency["robot->server"][0] < 1.0


def test_client_process_takes_the_scans_and_the_server_messages() -> None:
    opts = LiveOptions(str(EXPERIMENT1), "unused", transport="local")
    client = ClientProcess(Node(FakeTransport(), Setup.load(opts), opts))
    client.handle(*at(1, wire.ScanMsg(0.25, [2.5] * 24)))
    assert client.bus.scan_time == 0.25
    assert list(client.bus.current()) == [2.5] * 24
    reject = Reject(Command("GO-FRWD", 20.0), "FAULT", "not in FAULT")
    client.handle(*at(0, wire.ToClient(reject)))
    assert client.ctx._log[-1][1] == reject


class RobotSide(FakeTransport):
    def __init__(self) -> None:
        super().__init__(1, 4)


def test_robot_process_applies_the_drive_calls_and_reports_its_segments() -> None:
    opts = LiveOptions(str(EXPERIMENT1), "unused", transport="local")
    tx = RobotSide()
    robot = RobotProcess(Node(tx, Setup.load(opts), opts))
    robot.handle(*at(0, wire.Drive(1, "go", (0.5, 1))))
    assert robot.seq == 1
    assert robot.driver.moving
    robot.handle(*at(0, wire.Drive(2, "turn", (0.3, -1))))
    assert robot.driver.segment.motion.w < 0
    robot.handle(*at(0, wire.Drive(3, "stop", ())))
    assert robot.seq == 3
    assert not robot.driver.moving
    segments = tx.messages(wire.SegmentMsg, 0)
    assert [(m.v > 0, m.w < 0) for m in segments] == [(True, False), (False, True),
                                                      (False, False)]


def test_outputs_of_a_live_outcome(tmp_path: Path) -> None:
    """write_outputs from a LiveOutcome: a simulated run's records, measurements by hand."""
    run_scenario(EXPERIMENT1, tmp_path / "sim", until=5.0, plots=False)
    recs = records(tmp_path / "sim")
    opts = LiveOptions(str(EXPERIMENT1), "unused", transport="local")
    lat = {"n": 1, "median": 0.5, "p99": 0.5, "max": 0.5}
    byes = {r: {"rank": r, "name": n, "host": f"h{r % 2}", "slip": lat, "passes": 3,
                "cpu": 1.23456, "latency": {f"x->{n}": lat}}
            for r, n in enumerate(["server", "robot", "collision-avoidance", "navigator"])}
    outcome = LiveOutcome(list(reversed(recs)), byes, [1e-5, 3e-5], "client-failed",
                          Setup.load(opts), {3: "lost"}, 5.0, "client 'navigator' sent nothing",
                          "local", 2.0, wall=7.5)
    summary = write_outputs(outcome, tmp_path / "live", plots=False)
    assert summary["stopped"] == "client-failed"
    assert summary["until"] == 5.0
    live = summary["live"]
    assert live["hosts"] == outcome.hosts == ["h0", "h1"]
    assert live["failed"] == {"navigator": "lost"}
    assert live["transport_one_way"]["median"] == pytest.approx(0.02)
    assert (live["transport"], live["speed"], live["wall_seconds"]) == ("local", 2.0, 7.5)
    assert sorted(live["latency"]) == ["x->collision-avoidance", "x->navigator", "x->robot",
                                       "x->server"]
    assert live["processes"]["robot"] == {"rank": 1, "host": "h1", "slip": lat, "passes": 3,
                                          "cpu_seconds": 1.235}
    merged = records(tmp_path / "live")
    assert [r["t"] for r in merged] == sorted(r["t"] for r in recs)
    assert sorted(r["kind"] for r in merged) == sorted(r["kind"] for r in recs)
    assert merged[-1]["kind"] == "end"


class Scripted(RobotSide):
    """Rank 1, receiving ``script`` (one list of messages per poll) and then nothing."""

    def __init__(self, script: list[list[wire.Message]]) -> None:
        super().__init__()
        self.script = script
        self.until = time.monotonic() + 2.0

    def poll(self) -> list:
        assert time.monotonic() < self.until, "still waiting after the script"
        return [at(0, m) for m in self.script.pop(0)] if self.script else []


@pytest.mark.parametrize("then", [[wire.Go(123.5)], [wire.Stop()]])
def test_a_rank_answers_the_pings_then_takes_the_start_or_the_stop(then: list) -> None:
    """Right after a ping too: the stop of a run that ends before the start is not lost."""
    opts = LiveOptions(str(EXPERIMENT1), "unused", transport="local")
    tx = Scripted([[wire.Ping(1.0)], [wire.Ping(2.0)], then])
    node = Node(tx, Setup.load(opts), opts)
    if isinstance(then[0], wire.Go):
        assert await_go(node) == 123.5
    else:
        with pytest.raises(Stop, match="stopped before the start"):
            await_go(node)
    assert tx.messages(wire.Pong, 0) == [wire.Pong(1.0), wire.Pong(2.0)]
    assert type(wire.unpack(tx.sent[0][1]).message) is wire.Ready  # type: ignore[arg-type]


def test_merge_orders_by_time_and_ends_with_the_end_record() -> None:
    recs = [{"t": 1.0, "kind": "a"}, {"t": 2.0, "kind": "end"}, {"t": 0.5, "kind": "b"},
            {"t": 2.5, "kind": "late"}, {"t": 2.0, "kind": "c"}]
    merged, late = merge(recs)
    assert [r["kind"] for r in merged] == ["b", "a", "c", "end"]
    assert late == 1


def test_mpi_transport_without_mpirun_is_one_error_line(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture) -> None:
    for var in ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))  # no mpirun on it
    code = main(["live", str(EXPERIMENT1), "--transport", "mpi", "--out", str(tmp_path)])
    assert code == 2
    assert_one_line_error(capsys.readouterr().err, r"--transport mpi: .*mpirun")


def test_bad_scenario_is_one_error_line(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    code = main(["live", str(tmp_path / "missing.py"), "--transport", "local"])
    assert code == 2
    assert_one_line_error(capsys.readouterr().err, r"missing\.py")


# -- slow: live runs -------------------------------------------------------------------------
@pytest.mark.slow
def test_same_client_code_live(tmp_path: Path) -> None:
    """The stock clients and the user's probe, unchanged, each in its own process."""
    out = tmp_path / "out"
    run = live([str(probe_scenario(tmp_path)), "--transport", TRANSPORT, "--until", "20",
                "--speed", "4", "--out", str(out)])
    assert run.returncode == 0, run.stderr
    recs = records(out)
    times = [r["t"] for r in recs]
    assert times == sorted(times)
    assert recs[0]["kind"] == "start"
    assert recs[-1]["kind"] == "end"
    probes = [r for r in recs if r["kind"] == "probe"]
    assert len(probes) >= 3
    assert all(p["proto"] and p["n"] == 24 and p["front"] in ("c", "f") for p in probes)
    assert any(p["x"] is not None for p in probes)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["live"]["ranks"] == 5
    assert set(summary["live"]["processes"]) == {"server", "robot", "collision-avoidance",
                                                 "navigator", "probe"}
    assert summary["commands_sent"]["navigator"] >= 5
    assert summary["collisions"] == 0
    for name in ("server.log", "trajectory.png", "trajectory.svg", "view.html"):
        assert (out / name).stat().st_size > 0
    # the replay page holds the live trace's own motion (docs/view.md)
    _, page = replay_data(out / "view.html")
    (robot,) = page["robots"]
    assert robot["seg"]["t"] == [round(r["t"], 6) for r in recs
                                 if r["kind"] in ("motion", "end")]


@pytest.mark.slow
def test_killed_and_hung_clients_are_isolated(tmp_path: Path) -> None:
    """SIGKILL of the navigator's process, SIGSTOP of collision avoidance's, and a client
    stuck in a loop: the others go on, and no process is left (the stopped one included)."""
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "des_robot.cli", "live",
                             str(probe_scenario(tmp_path, hang=True)), "--transport", TRANSPORT,
                             "--until", "60", "--speed", "3", "--on-client-error", "isolate",
                             "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        pids = wait_started(out, proc)
        os.kill(pids["navigator"], signal.SIGKILL)
        os.kill(pids["collision-avoidance"], signal.SIGSTOP)  # alive, but silent for good
        _stdout, stderr = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    recs = records(out)
    failed = {r["client"]: r for r in recs if r["kind"] == "client_failed"}
    assert failed["navigator"]["error"] == "lost"
    assert failed["collision-avoidance"]["error"] == "lost"
    assert failed["hanger"]["error"] == "watchdog"
    t_lost = failed["navigator"]["t"]
    later = [r for r in recs if r["kind"] == "probe" and r["t"] > t_lost]
    assert later, "the probe client went on after the navigator died"
    assert not [r for r in recs if r["kind"] == "select" and r["client"] == "navigator"
                and r["t"] > t_lost]
    assert recs[-1]["kind"] == "end"
    assert recs[-1]["t"] == pytest.approx(60.0, abs=0.5)
    assert not processes_of(str(out))


@pytest.mark.slow
def test_sigterm_stops_every_process_and_closes_the_trace(tmp_path: Path) -> None:
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "des_robot.cli", "live", str(EXPERIMENT1),
                             "--transport", TRANSPORT, "--until", "300", "--speed", "2",
                             "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        pids = wait_started(out, proc)
        assert set(pids) == {"server", "robot", "collision-avoidance", "navigator"}
        assert processes_of(str(out))
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143
    recs = records(out)
    assert recs[-1]["kind"] == "end"
    assert recs[-1]["reason"] == "SIGTERM"
    assert recs[-1]["t"] < 300
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stopped"] == "SIGTERM"
    time.sleep(0.5)
    assert not processes_of(str(out)), "processes left behind"


@pytest.mark.slow
def test_latency_within_the_documented_budget(tmp_path: Path) -> None:
    out = tmp_path / "out"
    run = live([str(EXPERIMENT1), "--transport", TRANSPORT, "--until", "30", "--speed", "5",
                "--out", str(out)])
    assert run.returncode == 0, run.stderr
    summary = json.loads((out / "summary.json").read_text())
    lat = summary["live"]["latency"]
    assert {"navigator->server", "server->navigator", "server->robot", "robot->server",
            "robot->collision-avoidance"} <= set(lat)
    for channel, st in lat.items():
        assert st["n"] > 0
        assert st["median"] < MEDIAN_BUDGET_MS, (channel, st)
    assert summary["collisions"] == 0
    assert summary["live"]["processes"]["robot"]["slip"]["median"] < MEDIAN_BUDGET_MS
