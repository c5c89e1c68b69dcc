"""The runtime fault suite: clients that hang or fail, signals, kills, and the server's
fault options (stale commands, isolation, locks, diagnostics, message faults)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from helpers import assert_one_line_error, client, of, sends, simulate

from des_robot.cli import main
from des_robot.errors import RunStopped
from des_robot.experiments.run import run_scenario
from des_robot.runtime import FaultOptions, Reject
from des_robot.trace import read_trace

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "models" / "labmate.py"
BOX = {"name": "box", "units": "m", "boundary": [[0, 0], [10, 0], [10, 10], [0, 10]],
       "obstacles": [], "poses": {"start": [5, 5, 0]}}


def scenario(tmp_path: Path, body: str, clients: str, *, until: float = 5.0,
             extra: str = "") -> Path:
    """A scenario file with ``body`` (client code) and ``clients`` in a 10 m box."""
    world = tmp_path / "box.json"
    world.write_text(json.dumps(BOX), encoding="utf-8")
    text = (f"import time, sys\n"
            f"from des_robot import Scenario, FaultOptions, custom, navigator, "
            f"collision_avoidance\n{body}\n"
            f"scenario = Scenario(name='faulty', model={str(MODEL)!r}, world={str(world)!r},\n"
            f"                    clients=[{clients}], until={until}{extra})\n")
    path = tmp_path / "faulty.py"
    path.write_text(text, encoding="utf-8")
    return path


def line_of(path: Path, text: str) -> int:
    return next(i for i, x in enumerate(path.read_text().splitlines(), 1) if text in x)


def run_cli(capsys, *args) -> tuple[int, str, str]:
    code = main(["run", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def records(out: Path) -> list[dict]:
    return list(read_trace(out / "trace.jsonl"))


def summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text(encoding="utf-8"))


SPIN = '''
def spin(ctx):
    yield ctx.env.timeout(1.0)
    while True:
        yield ctx.env.timeout(0)  # spins here
'''

BUSY = '''
def busy(ctx):
    yield ctx.env.timeout(1.0)
    while True:
        pass  # never yields
'''

RAISES = '''
def flaky(ctx):
    while True:
        yield ctx.env.timeout(0.5)
        ctx.send("GET-POSITION")
        if ctx.env.now >= 2.0:
            raise RuntimeError("sensor unplugged")


def steady(ctx):
    while True:
        yield ctx.env.timeout(0.5)
        ctx.send("GET-POSITION")
'''


# -- a client that keeps simulated time where it is -----------------------------------------

def test_a_client_yielding_timeout_zero_for_ever_is_stopped_by_the_watchdog(capsys, tmp_path):
    path = scenario(tmp_path, SPIN, "navigator(), custom('spin', spin, priority=4)")
    out = tmp_path / "o"
    code, _, err = run_cli(capsys, path, "--out", out)
    assert code == 1
    assert_one_line_error(err, rf"^error: run stopped at t=1\.000 s: watchdog: client 'spin' "
                               rf"was resumed 10000 times at t=1\.000 s without simulated time "
                               rf"advancing \({path}:{line_of(path, 'spins here')}\) "
                               rf"\(trace\.jsonl, server\.log and summary\.json in {out}\)$")
    recs = records(out)
    assert recs[-1]["kind"] == "end"
    assert recs[-1]["reason"] == "watchdog"
    assert recs[-1]["client"] == "spin"
    assert recs[-1]["t"] == 1.0
    assert summary(out)["stopped"] == "watchdog"
    assert (out / "server.log").is_file()


def test_the_watchdog_limit_is_an_option_and_isolates_when_asked(tmp_path):
    path = scenario(tmp_path, SPIN, "navigator(), custom('spin', spin, priority=4)",
                    extra=", faults=FaultOptions(watchdog_events=50, "
                          "on_client_error='isolate')")
    out = tmp_path / "o"
    run_scenario(path, out, plots=False)
    recs = records(out)
    failed = [r for r in recs if r["kind"] == "client_failed"]
    assert [(r["t"], r["client"], r["error"]) for r in failed] == [(1.0, "spin", "watchdog")]
    assert "resumed 50 times" in failed[0]["message"]
    assert recs[-1]["kind"] == "end"
    assert "reason" not in recs[-1]  # the run went on to its horizon
    assert recs[-1]["t"] == 5.0
    assert summary(out)["clients"]["spin"]["failed"] == 1.0


MAIN_THREAD = pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                                 reason="the wall-clock watch needs SIGALRM: main thread only")


@MAIN_THREAD
def test_a_client_that_never_yields_is_named_by_the_stall_watch(capsys, tmp_path):
    path = scenario(tmp_path, BUSY, "navigator(), custom('busy', busy, priority=4)")
    out = tmp_path / "o"
    started = time.monotonic()
    code, _, err = run_cli(capsys, path, "--out", out, "--stall", "0.5")
    assert time.monotonic() - started < 20
    assert code == 1
    assert_one_line_error(err, rf"^error: run stopped at t=1\.000 s: client 'busy' kept "
                               rf"simulated time at t=1\.000 s for 0\.5 s of wall-clock time "
                               rf"\({path}:{line_of(path, 'never yields') - 1}\)")
    recs = records(out)
    assert (recs[-1]["kind"], recs[-1]["reason"], recs[-1]["client"]) == \
        ("end", "stall", "busy")
    assert summary(out)["stopped"] == "stall"


@MAIN_THREAD
def test_the_wall_limit_stops_a_run_with_exit_124(capsys, tmp_path):
    path = scenario(tmp_path, BUSY, "navigator(), custom('busy', busy, priority=4)")
    out = tmp_path / "o"
    code, _, err = run_cli(capsys, path, "--out", out, "--stall", "off", "--wall-limit", "0.5")
    assert code == 124
    assert_one_line_error(err, r"^error: run stopped at t=1\.000 s: wall-clock limit of "
                               r"0\.5 s reached")
    assert records(out)[-1]["reason"] == "wall-limit"
    assert summary(out)["stopped"] == "wall-limit"


@pytest.mark.parametrize(("option", "value", "code", "reason"), [
    ("--wall-limit", "1e-9", 124, "wall-limit"), ("--wall-limit", "1e-4", 124, "wall-limit"),
    ("--stall", "1e-9", 1, "stall"), ("--stall", "1e-4", 1, "stall")])
def test_a_tiny_watch_period_stops_the_run_once_and_keeps_its_outputs(tmp_path, option, value,
                                                                       code, reason):
    """Issue 25, finding 5: the watch's timer fires once and is disarmed, and its period is at
    least a millisecond; it used to be armed at the tiny period and raise again on every tick
    while the run unwound, so SIGALRM killed the process (exit 142, an empty trace)."""
    out = tmp_path / "o"
    run = subprocess.run([sys.executable, "-m", "des_robot.cli", "run",
                          str(ROOT / "sim" / "experiment1.py"), "--until", "60", option, value,
                          "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert run.returncode == code, run.stderr
    assert_one_line_error(run.stderr, r"^error: run stopped at t=")
    assert records(out)[-1]["reason"] == reason
    assert summary(out)["stopped"] == reason


@pytest.mark.parametrize("value", ["0", "-1", "abc", "inf"])
def test_a_bad_wall_limit_is_refused(capsys, tmp_path, value):
    assert main(["run", str(tmp_path / "x.py"), "--wall-limit", value]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ")
    assert len(err.splitlines()) == 1
    assert "--wall-limit" in err


def test_the_library_raises_run_stopped_with_the_reason(tmp_path):
    path = scenario(tmp_path, SPIN, "custom('spin', spin, priority=4)")
    with pytest.raises(RunStopped) as info:
        run_scenario(path, tmp_path / "o", plots=False)
    assert (info.value.reason, info.value.client, info.value.t) == ("watchdog", "spin", 1.0)


# -- a client that raises, isolated ---------------------------------------------------------

def test_an_isolated_client_stops_and_the_others_go_on(capsys, tmp_path):
    path = scenario(tmp_path, RAISES, "custom('steady', steady, priority=6), "
                                      "custom('flaky', flaky, priority=4)",
                    extra=", faults=FaultOptions(on_client_error='isolate')")
    out = tmp_path / "o"
    code, _, err = run_cli(capsys, path, "--out", out)
    assert code == 0, err
    recs = records(out)
    failed = [r for r in recs if r["kind"] == "client_failed"]
    assert len(failed) == 1
    assert failed[0]["t"] == 2.0
    assert failed[0]["error"] == "RuntimeError"
    assert failed[0]["message"] == (f"client 'flaky' raised RuntimeError: sensor unplugged "
                                    f"({path}:{line_of(path, 'raise RuntimeError')})")
    flaky = [r["t"] for r in recs if r["kind"] == "command" and r["client"] == "flaky"]
    assert flaky == [0.5, 1.0, 1.5, 2.0]  # none after the failure
    later = [r for r in recs if r["t"] > 2.1 and r["kind"] in ("select", "notice")]
    assert all(r["client"] != "flaky" for r in later)
    # the other client goes on: its commands after the failure are all selected
    steady_after = [r["t"] for r in recs if r["kind"] == "select" and r["client"] == "steady"
                    and r["t"] > 2.1]
    assert steady_after == [2.527, 3.027, 3.527, 4.027, 4.527]
    assert recs[-1]["kind"] == "end"
    assert recs[-1]["t"] == 5.0
    diag = summary(out)["clients"]["flaky"]
    assert diag["failed"] == 2.0
    assert diag["sent"] == 4
    assert diag["last_seen"] == 2.0
    assert "CLIENT FAILED flaky: isolated" in (out / "server.log").read_text()


def test_by_default_a_client_that_raises_still_stops_the_run(capsys, tmp_path):
    path = scenario(tmp_path, RAISES, "navigator(), custom('flaky', flaky, priority=4)")
    code, _, err = run_cli(capsys, path, "--out", tmp_path / "o")
    assert code == 1
    assert_one_line_error(err, r"^error: run stopped at t=2\.000 s: client 'flaky' raised")
    assert "end" not in {r["kind"] for r in records(tmp_path / "o")}


# -- signals and kills, on a real subprocess -------------------------------------------------

SLOW = '''
def slow(ctx):
    while True:
        yield ctx.env.timeout(0.1)
        time.sleep(0.02)  # about 5 simulated seconds per wall second
        sys.stderr.write(f"t {ctx.env.now:.3f}\\n")
        sys.stderr.flush()
'''


def start_slow_run(tmp_path: Path) -> tuple[subprocess.Popen, Path]:
    path = scenario(tmp_path, SLOW, "navigator(), custom('slow', slow, priority=4)",
                    until=600.0)
    out = tmp_path / "o"
    proc = subprocess.Popen(
        [sys.executable, "-c", "import sys; from des_robot.cli import main; sys.exit(main())",
         "run", str(path), "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    assert proc.stderr is not None
    for line in proc.stderr:  # wait until the run is under way, past 3 simulated seconds
        if line.startswith("t ") and float(line.split()[1]) >= 3.0:
            break
    else:
        pytest.fail(f"the run did not start: {proc.wait()}")
    return proc, out


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_stops_a_run_cleanly(tmp_path, sig, code):
    proc, out = start_slow_run(tmp_path)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == code
    lines = [x for x in stderr.splitlines() if not x.startswith("t ")]
    assert "Traceback" not in stderr
    assert len(lines) == 1, stderr
    name = signal.Signals(sig).name
    assert lines[0].startswith("error: run stopped at t=")
    assert f"stopped by {name}" in lines[0]
    recs = records(out)
    assert recs[-1]["kind"] == "end"
    assert recs[-1]["reason"] == name
    assert recs[-1]["t"] >= 3.0
    assert summary(out)["stopped"] == name
    assert stdout == ""


def test_a_killed_run_keeps_its_trace_up_to_the_last_simulated_second(tmp_path):
    proc, out = start_slow_run(tmp_path)
    assert proc.stderr is not None
    seen = 0.0
    for line in proc.stderr:  # let it run on a little
        if line.startswith("t "):
            seen = float(line.split()[1])
            if seen >= 6.0:
                break
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=30)
    text = (out / "trace.jsonl").read_text(encoding="utf-8")
    complete = [json.loads(x) for x in text.splitlines() if x.endswith("}")]
    assert complete, "a killed run keeps nothing"
    # everything before the last second flush is on disk: at most one simulated second lost
    assert complete[-1]["t"] >= seen - 1.0 - 0.2


# -- stale commands ---------------------------------------------------------------------------

def test_a_command_older_than_max_age_when_its_window_closes_is_dropped(labmate):
    # sent at 1.0, it reaches the server at 1.005 and the window closes at 1.025: age 0.025
    log: dict = {}
    sim = simulate(labmate, [client("a", 5, sends([(1.0, "GO-FRWD", 0)], log))],
                   faults=FaultOptions(max_age=0.02))
    stale = of(sim, "stale")
    assert [(r["t"], r["client"], r["command"], r["age"]) for r in stale] == \
        [(1.025, "a", "GO-FRWD", 0.025)]
    assert of(sim, "select") == []
    reject = log["a"][0]
    assert isinstance(reject, Reject)
    assert reject.reason == "stale: sent 0.025 s ago, more than max_age 0.02 s"


def test_a_command_within_max_age_is_selected(labmate):
    sim = simulate(labmate, [client("a", 5, sends([(1.0, "GO-FRWD", 0)]))],
                   faults=FaultOptions(max_age=0.03))
    assert of(sim, "stale") == []
    assert [r["client"] for r in of(sim, "select")] == ["a"]


def test_max_age_drops_commands_that_waited_behind_a_long_decision(labmate):
    # b's command arrives while a's turn is stopping the robot (stop_time 0.3 s): it waits,
    # and is older than 0.1 s when its window closes
    sim = simulate(labmate, [client("a", 5, sends([(1.0, "GO-FRWD", 0), (2.0, "GO-BKWD", 0)])),
                             client("b", 6, sends([(2.03, "GET-POSITION", None)]))],
                   faults=FaultOptions(max_age=0.1))
    assert [r["client"] for r in of(sim, "stale")] == ["b"]
    assert of(sim, "stale")[0]["age"] > 0.1


# -- locks ----------------------------------------------------------------------------------

def estop(ctx):
    yield ctx.env.timeout(1.0)
    ctx.lock("e-stop")
    ctx.send("STOP")
    yield ctx.env.timeout(2.0)
    ctx.unlock("e-stop")


def test_a_held_lock_masks_every_lower_priority(labmate):
    log: dict = {}
    plan = [(0.5, "GO-FRWD", 0), (1.5, "GO-FRWD", 0), (2.5, "GO-FRWD", 0), (3.5, "GO-FRWD", 0)]
    sim = simulate(labmate, [client("estop", 2, estop), client("nav", 9, sends(plan, log))],
                   until=4.0, faults=FaultOptions(locks={"e-stop": 2}))
    locks = [(r["t"], r["client"], r["held"]) for r in of(sim, "lock")]
    assert locks == [(1.005, "estop", True), (3.005, "estop", False)]
    masked = [(r["t"], r["client"], r["lock"]) for r in of(sim, "masked")]
    assert masked == [(1.525, "nav", "e-stop"), (2.525, "nav", "e-stop")]
    selected = [(r["t"], r["client"], r["command"]) for r in of(sim, "select")]
    assert selected == [(0.527, "nav", "GO-FRWD"), (1.027, "estop", "STOP"),
                        (3.527, "nav", "GO-FRWD")]
    refusals = [m for m in log["nav"] if isinstance(m, Reject)]
    assert [m.reason for m in refusals] == ["masked by lock 'e-stop' held by 'estop'"] * 2


def test_a_lock_does_not_mask_a_higher_priority(labmate):
    sim = simulate(labmate, [client("estop", 2, estop),
                             client("avoid", 1, sends([(1.5, "STOP", None)]))],
                   until=2.0, faults=FaultOptions(locks={"e-stop": 2}))
    assert of(sim, "masked") == []
    assert [r["client"] for r in of(sim, "select")] == ["estop", "avoid"]


def test_an_undeclared_lock_is_refused_naming_the_declared_ones(labmate):
    def bad(ctx):
        yield ctx.env.timeout(0.5)
        ctx.lock("brake")

    with pytest.raises(Exception, match=r"client 'bad' raised ValueError: client 'bad': "
                                        r"unknown lock 'brake'; the server declares "
                                        r"\['e-stop'\]"):
        simulate(labmate, [client("bad", 3, bad)], faults=FaultOptions(locks={"e-stop": 2}))


# -- message faults -------------------------------------------------------------------------

def test_a_channel_that_loses_everything_drops_every_command(labmate):
    plan = [(0.5, "GO-FRWD", 0), (1.5, "STOP", None)]
    sim = simulate(labmate, [client("a", 5, sends(plan)), client("b", 6, sends(plan))],
                   faults=FaultOptions(channels={"a->server": (1.0, 0.0)}))
    dropped = of(sim, "dropped")
    assert [(r["channel"], r["message"]) for r in dropped] == [("a->server", "CommandMsg")] * 2
    assert {r["client"] for r in of(sim, "select")} == {"b"}


def test_message_faults_are_seeded_and_delay_within_the_jitter(labmate):
    plan = [(0.5 + 0.25 * k, "GET-POSITION", None) for k in range(8)]

    def run(seed):
        sim = simulate(labmate, [client("a", 5, sends(plan))], seed=seed,
                       faults=FaultOptions(loss=0.3, jitter=0.02))
        return sim.trace.records

    first, again, other = run(1), run(1), run(2)
    assert first == again
    assert first != other
    for recs in (first, other):
        drops = [r for r in recs if r["kind"] == "dropped"]
        assert 0 < len(drops) < 16  # some lost, not all (8 commands, 8 answers)
    sim = simulate(labmate, [client("a", 5, sends(plan))],
                   faults=FaultOptions(jitter=0.02))
    arrival = [r["t"] - s for r, (s, _, _) in zip(of(sim, "select"), plan, strict=True)]
    # sent at s: selected at s + c + jitter + W + L, with jitter in [0, 0.02]
    assert all(0.027 - 1e-9 <= a <= 0.047 + 1e-9 for a in arrival), arrival
    assert len({round(a, 6) for a in arrival}) > 1


# -- diagnostics ------------------------------------------------------------------------------

def test_summary_and_server_log_give_per_client_diagnostics(tmp_path):
    path = scenario(tmp_path, "", "collision_avoidance(), navigator()", until=30.0,
                    extra=", faults=FaultOptions(max_age=0.025)")
    out = tmp_path / "o"
    run_scenario(path, out, plots=False)
    recs = records(out)
    diag = summary(out)["clients"]
    nav = diag["navigator"]
    sent = [r for r in recs if r["kind"] == "command" and r["client"] == "navigator"]
    assert nav["sent"] == len(sent) > 0
    assert nav["last_seen"] == sent[-1]["t"]
    assert nav["won"] == sum(1 for r in recs if r["kind"] == "select"
                             and r["client"] == "navigator")
    assert nav["stale"] == sum(1 for r in recs if r["kind"] == "stale"
                               and r["client"] == "navigator")
    assert nav["won"] + nav["lost"] + nav["stale"] == nav["sent"]
    log = (out / "server.log").read_text()
    assert "  navigator " in log
    assert f"sent {nav['sent']}  won {nav['won']}" in log


def test_fault_options_are_checked():
    for kwargs, message in [({"max_age": 0}, "max_age must be > 0"),
                            ({"on_client_error": "ignore"}, "must be one of"),
                            ({"locks": {"e-stop": 11}}, "lock 'e-stop'"),
                            ({"loss": 1.5}, "loss must be a probability"),
                            ({"jitter": -1}, "jitter must be a finite number"),
                            ({"channels": {"a->server": 0.1}}, "give \\(loss, jitter\\)"),
                            ({"watchdog_events": 0}, "watchdog_events must be")]:
        with pytest.raises(ValueError, match=message):
            FaultOptions(**kwargs)


def test_the_state_is_re_broadcast_every_state_every_seconds(labmate):
    seen: list = []

    def listener(ctx):
        while True:
            msg = yield ctx.next_broadcast()
            seen.append((ctx.env.now, msg.sender, msg.command.name, msg.state))

    sim = simulate(labmate, [client("a", 5, sends([(0.7, "GO-FRWD", 0)])),
                             client("b", 6, listener)],
                   until=1.8, faults=FaultOptions(state_every=0.5))
    beats = [(r["t"], r["state"]) for r in of(sim, "broadcast") if r["sender"] == "server"]
    assert beats == [(0.5, "IDLE"), (1.0, "FORWARD"), (1.5, "FORWARD")]
    assert (1.005, "server", "STATE", "FORWARD") in seen
    assert (0.742, "a", "GO-FRWD", "FORWARD") in seen  # 0.7 + c + W + L + 2c + c
