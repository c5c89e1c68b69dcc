"""``des-robot run``: the files it writes, the summary, and one-line errors for bad input."""

from __future__ import annotations

import gc
import itertools
import json
import math
import warnings
from collections import Counter
from pathlib import Path

import pytest
from helpers import assert_one_line_error

from des_robot.cli import main
from des_robot.errors import SimulationError
from des_robot.experiments.run import run_scenario
from des_robot.trace import read_trace

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "models" / "labmate.py"
EXPERIMENT1 = ROOT / "sim" / "experiment1.py"
EXPERIMENT2 = ROOT / "sim" / "experiment2.py"
OUTPUTS = ("trace.jsonl", "server.log", "summary.json", "trajectory.png", "trajectory.svg")

BOX = {"name": "box", "units": "m", "boundary": [[0, 0], [10, 0], [10, 10], [0, 10]],
       "obstacles": [{"name": "block", "polygon": [[2, 2], [4, 2], [4, 4], [2, 4]]}],
       "poses": {"start": [7, 7, 0]}}


def write_scenario(tmp_path: Path, body: str = "", *, world: dict | str | None = None,
                   clients: str = "navigator()", extra: str = "") -> Path:
    """A scenario file in ``tmp_path``: ``body`` is code before it, ``extra`` more fields."""
    if world is None:
        world = BOX
    if isinstance(world, dict):
        path = tmp_path / "world.json"
        path.write_text(json.dumps(world), encoding="utf-8")
        world = str(path)
    text = (f"from des_robot import Scenario, custom, goal_directed, navigator\n"
            f"{body}\n"
            f"scenario = Scenario(name='probe', model={str(MODEL)!r}, world={world!r},\n"
            f"                    clients=[{clients}], until=5.0{extra})\n")
    path = tmp_path / "probe.py"
    path.write_text(text, encoding="utf-8")
    return path


def run_to(path: Path, out: Path, **kwargs) -> dict:
    """Run a scenario with ``run_scenario`` and return the ``summary.json`` it wrote."""
    run_scenario(path, out, plots=False, **kwargs)
    return json.loads((out / "summary.json").read_text(encoding="utf-8"))


def run_cli(capsys, *args) -> tuple[int, str, str]:
    code = main(["run", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


# -- a normal run ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def hallway_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "e1"
    code = main(["run", str(EXPERIMENT1), "--world", "hallway", "--seed", "3", "--until", "30",
                 "--out", str(out)])
    return code, out


def test_run_writes_every_output(hallway_run):
    code, out = hallway_run
    assert code == 0
    for name in OUTPUTS:
        assert (out / name).stat().st_size > 0, name
    assert (out / "trajectory.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (out / "trajectory.svg").read_bytes()[:2000]


def test_run_prints_a_summary_line(capsys, tmp_path):
    code, out, err = run_cli(capsys, EXPERIMENT1, "--world", "lab", "--until", "10", "--out",
                             tmp_path / "o")
    assert code == 0
    assert err == ""
    first, second = out.splitlines()[:2]
    assert first.startswith("experiment1 in lab: 10.0 s simulated in ")
    assert "goal not reached" in first
    assert second == f"outputs in {tmp_path / 'o'}/: {' '.join(OUTPUTS)} view.html"
    assert (tmp_path / "o" / "view.html").is_file()


def test_run_defaults_the_output_directory(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, _ = run_cli(capsys, EXPERIMENT1, "--world", "hallway", "--until", "5")
    assert code == 0
    assert all((tmp_path / "out" / "experiment1-hallway" / n).is_file()
               for n in (*OUTPUTS, "view.html"))


def test_summary_fields_agree_with_the_trace(hallway_run):
    _, out = hallway_run
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    records = list(read_trace(out / "trace.jsonl"))
    kinds = Counter(r["kind"] for r in records)
    assert summary["scenario"] == "experiment1"
    assert (summary["seed"], summary["world"], summary["until"]) == (3, "hallway", 30.0)
    assert summary["simulated_time"] == records[-1]["t"] == 30.0
    assert summary["commands_sent"] == dict(Counter(r["client"] for r in records
                                                    if r["kind"] == "command"))
    assert summary["commands_selected"] == dict(Counter(r["client"] for r in records
                                                        if r["kind"] == "select"))
    assert set(summary["commands_sent"]) <= {"collision-avoidance", "navigator"}
    assert summary["selections"] == kinds["select"] > 0
    assert summary["notices"] == kinds["notice"]
    assert summary["rejects"] == kinds["reject"]
    assert summary["collisions"] == kinds["collision"]
    assert summary["deadlocks"] == kinds["deadlock"]
    assert summary["faults"] == sum(r["kind"] == "state" and r["to"] == "FAULT"
                                    for r in records)
    assert summary["final_state"] == records[-1]["state"]
    assert summary["goal_reached"] is False
    assert summary["goal_time"] is None
    assert summary["min_clearance"] >= 0
    if summary["collisions"] == 0:
        assert summary["min_clearance"] > 0
    moves = [r for r in records if r["kind"] == "motion"] + [records[-1]]  # end: final pose
    walked = sum(math.hypot(b["x"] - a["x"], b["y"] - a["y"]) for a, b in itertools.pairwise(moves))
    assert summary["distance"] == pytest.approx(walked, abs=1e-6)
    assert 0 <= summary["distance"] <= 0.3 * 30.0  # never faster than v_r


def test_server_log_has_one_line_per_decision(hallway_run):
    _, out = hallway_run
    records = list(read_trace(out / "trace.jsonl"))
    text = (out / "server.log").read_text(encoding="utf-8")
    lines, diagnostics = text.split("\n\n")  # the decisions, then the per-client lines
    lines = lines.splitlines()
    assert lines[0].split() == ["time", "(s)", "selected", "sender", "prio", "losers"]
    decisions = [r for r in records if r["kind"] in ("select", "held", "reject", "emergency",
                                                     "collision", "stuck")]
    assert len(lines) == 1 + len(decisions)
    clients = [x.split()[0] for x in diagnostics.splitlines()[1:]]
    assert clients == ["collision-avoidance", "navigator"]
    for line, r in zip(lines[1:], decisions, strict=True):
        assert line.split()[0] == f"{r['t']:.3f}"
        if r["kind"] == "held":  # the running command, and the commands it held off
            assert line.split()[1:3] == ["(running)", r["command"]]
        if r["kind"] == "select":
            assert line.split()[1:4] == [r["command"], f"{r['arg']:g}", r["client"]] \
                if r["arg"] is not None else line.split()[1:3] == [r["command"], r["client"]]


def test_experiment2_summary_agrees_with_its_goal_records(tmp_path):
    summary = run_to(EXPERIMENT2, tmp_path, world="lab", until=60.0)
    goals = [r for r in read_trace(tmp_path / "trace.jsonl") if r["kind"] == "goal"]
    assert summary["goal_reached"] == bool(goals)
    assert summary["goal_time"] == (goals[0]["t"] if goals else None)
    assert set(summary["commands_sent"]) <= {"collision-avoidance", "goal-directed",
                                             "navigator"}


NEAR_GOAL = {"clients": "goal_directed(priority=5)", "extra": ", start=(7, 7, 0), goal=(7.3, 7)"}


def test_a_reached_goal_is_in_the_summary(tmp_path):
    summary = run_to(write_scenario(tmp_path, **NEAR_GOAL), tmp_path / "o")
    records = list(read_trace(tmp_path / "o" / "trace.jsonl"))
    (goal,) = [r for r in records if r["kind"] == "goal"]
    assert summary["goal_reached"] is True
    assert summary["goal_time"] == goal["t"]
    # the first answer to GET-POSITION, after the first scan, already says "arrived"
    assert 0 < goal["t"] < 1.0
    assert (goal["x"], goal["y"]) == (7.0, 7.0)


def test_the_run_ends_when_the_goal_is_reached(tmp_path):
    summary = run_to(write_scenario(tmp_path, **NEAR_GOAL), tmp_path / "o")
    records = list(read_trace(tmp_path / "o" / "trace.jsonl"))
    assert records[-1]["kind"] == "end"
    assert summary["goal_time"] <= summary["simulated_time"] < summary["goal_time"] + 1.0


DRIVE = '''
def drive(ctx):
    yield ctx.env.timeout(0.5)
    ctx.send("GO-FRWD", 0)
'''


def test_distance_counts_the_last_stretch_of_motion(tmp_path):
    path = write_scenario(tmp_path, DRIVE, clients="custom('driver', drive, priority=5)",
                          extra=", start=(2, 7, 0)")
    summary = run_to(path, tmp_path / "o")
    start = next(r["t"] for r in read_trace(tmp_path / "o" / "trace.jsonl")
                 if r["kind"] == "motion" and r["v"] > 0)
    assert summary["final_state"] == "FORWARD"
    assert summary["distance"] == pytest.approx(0.3 * (5.0 - start), abs=1e-6)


# -- bad input: one line, exit 2, no traceback ----------------------------------------------

SELF_INTERSECTING = {**BOX, "obstacles": [
    {"name": "bowtie", "polygon": [[2, 2], [4, 4], [4, 2], [2, 4]]}]}
IDLE_CLIENT = "def idle(ctx):\n    yield ctx.env.timeout(1.0)\n"

BAD_INPUTS = {
    "self-intersecting obstacle": (
        {"world": SELF_INTERSECTING},
        r"invalid world in '.*world\.json': obstacle 'bowtie' is invalid: Self-intersection"),
    "start inside an obstacle": (
        {"extra": ", start=(3, 3, 0)"},
        r"the robot starts inside an obstacle or outside world 'box' at \(3, 3\)"),
    "start touching an obstacle": (
        {"extra": ", start=(4.3, 3, 0)"},
        r"the robot starts inside an obstacle or outside world 'box' at \(4\.3, 3\)"),
    "start outside the world": (
        {"extra": ", start=(20, 20)"},
        r"the robot starts inside an obstacle or outside world 'box' at \(20, 20\)"),
    "unknown start pose": (
        {"extra": ", start='dock'"},
        r"start 'dock' is not a pose of world 'box'; it has \['start'\]"),
    "goal inside an obstacle": (
        {"extra": ", goal=(3, 3)"},
        r"goal \(3, 3\) is inside an obstacle or outside world 'box'"),
    "goal outside the world": (
        {"extra": ", goal=(30, 3)"},
        r"goal \(30, 3\) is inside an obstacle or outside world 'box'"),
    "unknown world name": (
        {"world": "atlantis"}, r"unknown world 'atlantis'; known worlds: "),
    "missing world file": (
        {"world": "/nonexistent/w.json"}, r"world file '/nonexistent/w\.json' does not exist"),
    "priority 11": (
        {"body": IDLE_CLIENT, "clients": "custom('mine', idle, priority=11)"},
        r"client 'mine': priority 11 is outside 1\.\.10"),
    "priority 0": (
        {"body": IDLE_CLIENT, "clients": "custom('mine', idle, priority=0)"},
        r"client 'mine': priority 0 is outside 1\.\.10"),
    "priority not an int": (
        {"body": IDLE_CLIENT, "clients": "custom('mine', idle, priority=2.5)"},
        r"client 'mine': priority must be an int in 1\.\.10"),
    "negative latency": (
        {"extra": ", timing={'message_latency': -1}"},
        r"timing parameters must be finite numbers >= 0: \['message_latency'\]"),
    "negative speed": (
        {"extra": ", timing={'v_r': -0.3}"},
        r"timing parameters must be finite numbers >= 0: \['v_r'\]"),
    "negative turning speed": (
        {"extra": ", timing={'w_r': -1.0}"}, r"\['w_r'\]"),
    "zero speed": (
        {"extra": ", timing={'v_r': 0}"}, r"timing parameters must be > 0.*\['v_r'\]"),
    "unknown timing parameter": (
        {"extra": ", timing={'latency': 0.1}"}, r"unknown timing parameters \['latency'\]"),
    "no goal for goal-directed": (
        {"clients": "goal_directed(priority=5)"},
        r"client 'goal-directed' needs a goal: give the scenario goal="),
}


@pytest.mark.parametrize("case", BAD_INPUTS.values(), ids=BAD_INPUTS.keys())
def test_bad_scenario_gets_one_error_line_and_exit_2(capsys, tmp_path, case):
    kwargs, pattern = case
    code, out, err = run_cli(capsys, write_scenario(tmp_path, **kwargs), "--out", tmp_path / "o")
    assert code == 2
    assert out == ""
    assert_one_line_error(err, pattern)


@pytest.mark.parametrize(("args", "pattern"), [
    (["--world", "atlantis"], r"unknown world 'atlantis'; known worlds: \[.*'hallway'.*'lab'"),
    (["--until", "0"], r"until must be a positive number of seconds, got 0"),
    (["--until", "-5"], r"until must be a positive number of seconds, got -5"),
    (["--until", "inf"], r"until must be a positive number of seconds, got inf"),
])
def test_bad_options_get_one_error_line_and_exit_2(capsys, tmp_path, args, pattern):
    with warnings.catch_warnings():
        # keep a leaked file's ResourceWarning (there should be none, see the next test)
        # from surfacing in whichever test runs next
        warnings.simplefilter("ignore", ResourceWarning)
        code, _, err = run_cli(capsys, EXPERIMENT1, *args, "--out", tmp_path / "o")
        gc.collect()
    assert code == 2
    assert_one_line_error(err, pattern)


def test_a_refused_until_leaves_no_open_trace_file(capsys, tmp_path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code, _, _ = run_cli(capsys, EXPERIMENT1, "--until", "0", "--out", tmp_path / "o")
        gc.collect()
    assert code == 2
    assert [w for w in caught if issubclass(w.category, ResourceWarning)] == []


def test_a_missing_scenario_file_gets_one_error_line(capsys, tmp_path):
    code, _, err = run_cli(capsys, tmp_path / "nope.py", "--out", tmp_path / "o")
    assert code == 2
    assert_one_line_error(err, r"nope\.py: no such file")


def test_a_file_without_a_scenario_gets_one_error_line(capsys, tmp_path):
    path = tmp_path / "empty.py"
    path.write_text("x = 1\n", encoding="utf-8")
    code, _, err = run_cli(capsys, path, "--out", tmp_path / "o")
    assert code == 2
    assert_one_line_error(err, r"empty\.py: defines no `scenario = Scenario\(\.\.\.\)`")


# -- a client that raises --------------------------------------------------------------------

RAISES = '''
def flaky(ctx):
    yield ctx.env.timeout(1.5)
    ctx.send("GET-POSITION")
    yield ctx.env.timeout(1.0)
    raise RuntimeError("sensor unplugged")
'''
FLAKY = {"body": RAISES, "clients": "navigator(), custom('flaky', flaky, priority=4)"}


def raise_line(path: Path) -> int:
    lines = path.read_text(encoding="utf-8").splitlines()
    return next(i for i, x in enumerate(lines, 1) if "raise RuntimeError" in x)


def test_a_client_that_raises_names_itself_and_its_line_and_keeps_the_trace(tmp_path):
    path = write_scenario(tmp_path, **FLAKY)
    out = tmp_path / "o"
    with pytest.raises(SimulationError) as info:
        run_scenario(path, out, plots=False)
    message = str(info.value)
    assert message == (f"client 'flaky' raised RuntimeError: sensor unplugged "
                       f"({path}:{raise_line(path)})")
    records = list(read_trace(out / "trace.jsonl"))
    assert records[0]["kind"] == "start"
    assert all(r["t"] <= 2.5 for r in records)
    assert records[-1]["t"] > 2.0  # written right up to the failure at 2.5 s
    assert "end" not in {r["kind"] for r in records}
    asked = [r for r in records if r["kind"] == "command" and r["client"] == "flaky"]
    assert [(r["t"], r["command"]) for r in asked] == [(1.5, "GET-POSITION")]
    assert (out / "server.log").is_file()


def test_cli_client_that_raises_exits_1_with_one_line(capsys, tmp_path):
    path = write_scenario(tmp_path, **FLAKY)
    code, _, err = run_cli(capsys, path, "--out", tmp_path / "o")
    assert code == 1
    assert_one_line_error(err, rf"^error: run stopped at t=2\.500 s: client 'flaky' raised "
                               rf"RuntimeError: sensor unplugged \({path}:{raise_line(path)}\)")
    assert (tmp_path / "o" / "trace.jsonl").is_file()


SPAWNS = {"body": ("def helper(ctx):\n    yield ctx.env.timeout(1.5)\n"
                   "    raise RuntimeError('sensor unplugged')\n\n\n"
                   "def spawner(ctx):\n    ctx.env.process(helper(ctx))\n"
                   "    while True:\n        yield ctx.next_scan()\n"),
          "clients": "navigator(), custom('spawner', spawner, priority=4)"}


def test_a_process_a_client_started_that_raises_is_one_line_with_its_code(capsys, tmp_path):
    # not the client's own generator, so not its guard: the run still names the code
    path = write_scenario(tmp_path, **SPAWNS)
    code, _, err = run_cli(capsys, path, "--out", tmp_path / "o")
    assert code == 1
    assert_one_line_error(err, rf"^error: run stopped at t=1\.500 s: a process raised "
                               rf"RuntimeError: sensor unplugged \(in helper, "
                               rf"{path}:{raise_line(path)}\)")
    records = list(read_trace(tmp_path / "o" / "trace.jsonl"))
    assert records[-1]["t"] > 1.2
    assert "end" not in {r["kind"] for r in records}


MISBEHAVING = {
    "plain function that raises": (
        "def flaky(ctx):\n    raise RuntimeError('sensor unplugged')\n",
        "system.py Simulation.add_client calls the client function outside _guard, so a "
        "plain (non-generator) function that raises escapes prepare() as a bare "
        "RuntimeError: traceback from des-robot run"),
    "yields a number": (
        "def flaky(ctx):\n    yield 1.0\n",
        "SimPy raises 'Invalid yield value' as a RuntimeError from Process._resume, outside "
        "system.py _guard, so it is not turned into a SimulationError: traceback, and the "
        "frame SimPy describes is _guard's 'yield from gen', not the user's line"),
    "returns a value instead of yielding": (
        "def flaky(ctx):\n    return 3\n",
        "_guard's `yield from 3` fails with TypeError, reported at "
        "des_robot/runtime/system.py:136 instead of the user's file (and the CLI then "
        "crashes on exc.t=None, see above)"),
    "raises a des-robot error": (
        "from des_robot.errors import DeclarationError\n\n\n"
        "def flaky(ctx):\n    yield ctx.env.timeout(1.0)\n"
        "    raise DeclarationError(['state X is declared twice'])\n",
        "system.py _guard re-raises a DesRobotError as it is (no client name, no file:line), "
        "and SimPy's copy of it is rebuilt from its message alone, so a _ProblemList error "
        "comes out as 'error: 46 invalid declaration:   - i   - n   - v ...' (one problem per "
        "character)"),
}


@pytest.mark.parametrize("case", MISBEHAVING.values(), ids=MISBEHAVING.keys())
def test_a_misbehaving_client_gets_one_error_line_naming_it(capsys, tmp_path, case):
    body, _bug_it_guards_against = case
    path = write_scenario(tmp_path, body, clients="custom('flaky', flaky, priority=4)")
    code, _, err = run_cli(capsys, path, "--out", tmp_path / "o")
    assert code != 0
    assert_one_line_error(err, rf"client 'flaky'.*\({path}:\d+\)")
