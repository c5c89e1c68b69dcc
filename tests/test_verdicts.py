"""No silent wrong verdict (issue 25): monitor per robot, fleets and supervisors, stopped
fleets' outputs, refusals counted, start-pose draws that give up."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from des_robot.cli import main

ROOT = Path(__file__).resolve().parent.parent
SPEC = f"{ROOT / 'models' / 'labmate.py'}:at-most-two-turns"


def _write(path: Path, records: list[dict], tail: str = "") -> Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in records) + tail, encoding="utf-8")
    return path


def _turns(robot: str | None, t0: float) -> list[dict]:
    """Two right turns in a row: within at-most-two-turns for one robot."""
    who = {} if robot is None else {"robot": robot}
    return [{"t": t0, "kind": "state", **who, "from": "IDLE", "to": "RIGHT",
             "cause": "TURN-RIGHT"},
            {"t": t0 + 1.0, "kind": "state", **who, "from": "RIGHT", "to": "RIGHT",
             "cause": "TURN-RIGHT"}]


def _fleet_trace(tmp_path: Path) -> Path:
    a, b = _turns("a", 1.0), _turns("b", 1.0)
    recs = [{"t": 0.0, "kind": "start", "robot": n} for n in ("a", "b")]
    return _write(tmp_path / "trace.jsonl", [*recs, a[0], b[0], a[1], b[1]])


# -- finding 8: monitor ---------------------------------------------------------------------
def test_monitor_gives_each_robot_of_a_fleet_its_own_verdict(tmp_path, capsys):
    # each robot turns twice (allowed); read as one string, four turns would be a violation
    trace = _fleet_trace(tmp_path)
    assert main(["monitor", str(trace), "--spec", SPEC]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [f"{trace}: robot a: 2 events of 'at-most-two-turns', none leaves its "
                   f"language",
                   f"{trace}: robot b: 2 events of 'at-most-two-turns', none leaves its "
                   f"language"]


def test_monitor_finds_one_robot_s_violation_and_names_the_robot(tmp_path, capsys):
    a, b = _turns("a", 1.0), _turns("b", 1.5)
    third = {**a[1], "t": 3.0}
    trace = _write(tmp_path / "trace.jsonl", [a[0], b[0], a[1], b[1], third])
    assert main(["monitor", str(trace), "--spec", SPEC]) == 1
    out = capsys.readouterr().out
    assert f"{trace}: robot a: violation of 'at-most-two-turns' at t=3.0" in out
    assert f"{trace}: robot b: 2 events" in out
    assert main(["monitor", str(trace), "--spec", SPEC, "--robot", "b"]) == 0
    assert "robot a" not in capsys.readouterr().out


def test_monitor_refuses_a_robot_the_trace_does_not_name(tmp_path, capsys):
    trace = _fleet_trace(tmp_path)
    assert main(["monitor", str(trace), "--spec", SPEC, "--robot", "c"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f"error: --robot 'c': {trace} names no such robot (it names ['a', 'b'])"]


def test_trace_events_will_not_read_a_fleet_as_one_string():
    from des_robot.analysis.supervisory.supervisor import trace_events
    from des_robot.errors import SupervisoryError

    with pytest.raises(SupervisoryError, match="record 0 names robot 'a'"):
        list(trace_events(_turns("a", 0.0), ["TURN-RIGHT"]))
    assert [e for _, _, e in trace_events(_turns("a", 0.0) + _turns("b", 5.0),
                                          ["TURN-RIGHT"], robot="b")] == ["TURN-RIGHT"] * 2


@pytest.mark.parametrize(("records", "why"), [
    ([], "the trace holds no records"),
    ([{"t": 0.0, "kind": "start"}, {"t": 1.0, "cause": "GO-FRWD"}],
     "line 2: not a trace record"),
    ([{"t": 0.0, "kind": "start"}, {"kind": "state", "cause": "GO-FRWD"}],
     "line 2: record has no time"),
    ([*_turns(None, 5.0), *_turns(None, 1.0)], "line 3: time goes backwards"),
    ([{"t": 0.0, "kind": "start"}, {"t": 1.0, "kind": "end", "state": "IDLE"}],
     "shows none of the"),
])
def test_monitor_refuses_a_trace_it_cannot_judge(tmp_path, capsys, records, why):
    trace = _write(tmp_path / "trace.jsonl", records)
    assert main(["monitor", str(trace), "--spec", SPEC]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1
    assert err[0].startswith(f"error: {trace}")
    assert why in err[0]


def test_monitor_reads_a_trace_whose_last_line_was_cut(tmp_path, capsys):
    full = json.dumps({"t": 9.0, "kind": "state", "from": "IDLE", "to": "RIGHT",
                       "cause": "TURN-RIGHT"})
    trace = _write(tmp_path / "trace.jsonl", _turns(None, 1.0), tail=full[:25])
    assert main(["monitor", str(trace), "--spec", SPEC]) == 0
    captured = capsys.readouterr()
    assert captured.err.splitlines() == [
        f"warning: {trace}: line 3, the last, is cut short (a run stopped while writing "
        f"it); read the 2 records before it"]
    assert "2 events" in captured.out
    # a bad line that is not the last, or a whole last line that is bad, is still refused
    _write(trace, _turns(None, 1.0), tail=full[:25] + "\n")
    assert main(["monitor", str(trace), "--spec", SPEC]) == 2
    assert "line 3" in capsys.readouterr().err


# -- finding 7: fleets enforce supervisors --------------------------------------------------
STILL_MODEL = '''\
"""The LABMATE with a supervisor that allows no motion at all."""
import dataclasses

from des_robot import Automaton
from des_robot.core.loader import load_file
from des_robot.supervisory import Supervisor

_lab = load_file({labmate!r})
_plant = _lab.model.automaton
_moves = [e for e in _plant.events.values() if e.controllable
          and any(x != y for x, n, y in _plant.transitions() if n == e.name)]
_still = Automaton("still", states={{"S": {{"initial": True, "marked": True}}}},
                   events=_moves, transitions=[])
model = dataclasses.replace(_lab.model, supervisors={{
    "still": Supervisor("still", _plant, _still, "no command that moves the robot")}})
'''

FLEET = '''\
from des_robot import Scenario
from des_robot.experiments.fleet import lab_fleet
from des_robot.experiments.scenario import load_scenario
from des_robot.geometry import load_world

E1 = load_scenario({e1!r})
world, members = lab_fleet(load_world({lab!r}), 3, per_lab=3, seed=0)
scenario = Scenario(name="still-fleet", model="still.py", world=world,
                    clients=E1.clients, noise=E1.noise, timing=E1.timing, robots=members,
                    until=8.0, seed=0, supervisors={sups!r})
'''


def _still_fleet(tmp_path: Path, sups: list[str]) -> Path:
    (tmp_path / "still.py").write_text(
        STILL_MODEL.format(labmate=str(ROOT / "models" / "labmate.py")), encoding="utf-8")
    path = tmp_path / "fleet.py"
    path.write_text(FLEET.format(e1=str(ROOT / "sim" / "experiment1.py"),
                                 lab=str(ROOT / "sim" / "worlds" / "lab.json"), sups=sups),
                    encoding="utf-8")
    return path


def _robots_moved(out: Path) -> dict[str, float]:
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    return {n: s["distance"] for n, s in summary["per_robot"].items()}


@pytest.mark.parametrize("how", ["scenario", "--supervise"])
def test_a_supervisor_that_allows_no_motion_keeps_every_robot_of_a_fleet_still(
        tmp_path, capsys, how):
    scenario = _still_fleet(tmp_path, ["still"] if how == "scenario" else [])
    extra = ["--supervise", "still"] if how == "--supervise" else []
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out), *extra]) == 0
    moved = _robots_moved(out)
    assert len(moved) == 3
    assert moved == dict.fromkeys(moved, 0.0)
    recs = [json.loads(line) for line in
            (out / "trace.jsonl").read_text(encoding="utf-8").splitlines()]
    refused = {r["robot"] for r in recs if r["kind"] == "disabled"}
    assert refused == set(moved)
    # and without it the same fleet drives
    free = tmp_path / "free"
    assert main(["run", str(_still_fleet(tmp_path, [])), "--out", str(free)]) == 0
    assert all(d > 0.5 for d in _robots_moved(free).values())


def test_a_fleet_refuses_a_supervisor_its_model_does_not_declare(tmp_path, capsys):
    scenario = _still_fleet(tmp_path, [])
    assert main(["run", str(scenario), "--out", str(tmp_path / "o"),
                 "--supervise", "nowhere"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1
    assert "supervisor 'nowhere'" in err[0]
    assert "fleet.py" in err[0]
    _still_fleet(tmp_path, ["nowhere"])
    assert main(["run", str(scenario), "--out", str(tmp_path / "p")]) == 2
    assert "supervisor 'nowhere'" in capsys.readouterr().err


# -- finding 11: refusals counted per client, and a client refused everything said so -------
SINGLE = '''\
from des_robot import Scenario
from des_robot.experiments.scenario import load_scenario

E1 = load_scenario({e1!r})
scenario = Scenario(name="still-one", model="still.py", world={lab!r}, start="start",
                    clients=E1.clients, noise=E1.noise, timing=E1.timing, until=6.0,
                    seed=0, supervisors=["still"])
'''


def test_a_client_whose_every_command_is_disabled_is_named_in_summary_and_log(
        tmp_path, capsys):
    _still_fleet(tmp_path, [])  # writes still.py
    path = tmp_path / "one.py"
    path.write_text(SINGLE.format(e1=str(ROOT / "sim" / "experiment1.py"),
                                  lab=str(ROOT / "sim" / "worlds" / "lab.json")),
                    encoding="utf-8")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    recs = [json.loads(line) for line in
            (out / "trace.jsonl").read_text(encoding="utf-8").splitlines()]
    by_client: dict[str, int] = {}
    for r in recs:
        if r["kind"] == "disabled":
            by_client[r["client"]] = by_client.get(r["client"], 0) + 1
    assert by_client  # the supervisor did refuse
    assert {n: d["disabled"] for n, d in summary["clients"].items() if d["disabled"]} \
        == by_client
    assert summary["disabled"] == sum(by_client.values())
    assert summary["distance"] == 0.0
    everything = [n for n, d in summary["clients"].items() if d["sent"] == d["disabled"] > 0]
    assert everything
    assert summary["all_disabled"] == everything
    log = (out / "server.log").read_text(encoding="utf-8")
    for name in everything:
        sent = summary["clients"][name]["sent"]
        assert f"every command {name} sent was disabled by a supervisor ({sent} of {sent})" \
            in log
    assert "DISABLED " in log
    assert f"disabled {by_client[everything[0]]}" in log


def test_a_fleet_summary_counts_each_robot_s_refusals(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(_still_fleet(tmp_path, ["still"])), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    per = summary["per_robot"]
    assert all(p["disabled"] > 0 and p["all_disabled"] for p in per.values())
    assert summary["disabled"] == sum(p["disabled"] for p in per.values())


# -- finding 9: a fleet that did not finish says so -----------------------------------------
FAILING = FLEET.replace("clients=E1.clients",
                        "clients=[*E1.clients, custom('flaky', flaky, priority=4)]"
                        ).replace("from des_robot import Scenario", '''\
from des_robot import Scenario, custom


def flaky(ctx):
    yield ctx.env.timeout(2.0)
    raise RuntimeError("sensor unplugged")
''')


def test_a_fleet_whose_client_fails_writes_a_stopped_summary_and_no_plots(tmp_path, capsys):
    _still_fleet(tmp_path, [])  # still.py
    path = tmp_path / "failing.py"
    path.write_text(FAILING.format(e1=str(ROOT / "sim" / "experiment1.py"),
                                   lab=str(ROOT / "sim" / "worlds" / "lab.json"), sups=[]),
                    encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    (out / "trajectory.png").write_bytes(b"an earlier run's plot")
    assert main(["run", str(path), "--out", str(out)]) == 1
    assert "sensor unplugged" in capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["stopped"] == "error"
    assert "sensor unplugged" in summary["why"]
    assert summary["robots"] == 3
    assert not (out / "trajectory.png").exists()
    assert not (out / "trajectory.svg").exists()


def test_sigterm_during_a_fleet_s_build_leaves_an_end_record_and_a_summary(
        tmp_path, capsys, monkeypatch):
    import des_robot.experiments.fleet as fleet_run
    from des_robot.errors import StopSignal

    built = fleet_run.build_simulation
    calls = []

    def build(*args, **kwargs):
        calls.append(1)
        sim = built(*args, **kwargs)
        if len(calls) == 3:  # the signal's handler raises this where the build is
            raise StopSignal("SIGTERM", "stopped by SIGTERM")  # robot 3 half built
        return sim

    monkeypatch.setattr(fleet_run, "build_simulation", build)
    out = tmp_path / "out"
    assert main(["run", str(_still_fleet(tmp_path, [])), "--out", str(out)]) == 143
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1
    assert err[0].startswith("error: run stopped at t=0.000 s: stopped by SIGTERM")
    recs = [json.loads(line) for line in
            (out / "trace.jsonl").read_text(encoding="utf-8").splitlines()]
    ends = [r for r in recs if r["kind"] == "end"]
    assert sorted((r["robot"], r["reason"]) for r in ends) == [
        ("r0000", "SIGTERM"), ("r0001", "SIGTERM"), ("r0002", "SIGTERM")]
    assert {r["robot"] for r in recs if r["kind"] == "start"} == {"r0000", "r0001", "r0002"}
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert (summary["stopped"], summary["robots"]) == ("SIGTERM", 2)
    assert summary["why"] == "stopped by SIGTERM"
    assert not (out / "trajectory.png").exists()


def test_sigterm_before_a_fleet_s_first_robot_still_ends_the_trace(
        tmp_path, capsys, monkeypatch):
    import des_robot.experiments.fleet as fleet_run
    from des_robot.errors import StopSignal

    def build(*args, **kwargs):
        raise StopSignal("SIGINT", "interrupted (SIGINT)")

    monkeypatch.setattr(fleet_run, "build_simulation", build)
    out = tmp_path / "out"
    assert main(["run", str(_still_fleet(tmp_path, [])), "--out", str(out)]) == 130
    recs = [json.loads(line) for line in
            (out / "trace.jsonl").read_text(encoding="utf-8").splitlines()]
    assert recs[-1] == {"t": 0.0, "kind": "end", "reason": "SIGINT"}
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert (summary["stopped"], summary["robots"]) == ("SIGINT", 0)


# -- finding 6: a crowded lab's start draws give up and say how many fit -------------------
def test_a_lab_with_no_room_for_per_lab_robots_says_how_many_fit(monkeypatch):
    import re

    import des_robot.experiments.fleet as fleet_run
    from des_robot.geometry import load_world

    monkeypatch.setattr(fleet_run, "START_DRAWS", 300)  # the limit itself, made quick
    lab = load_world(ROOT / "sim" / "worlds" / "lab.json")
    with pytest.raises(ValueError, match=r"per_lab=20: only \d+ robots fit in lab 0") as err:
        fleet_run.lab_fleet(lab, 20, per_lab=20, seed=0)
    fit = int(re.search(r"use per_lab <= (\d+)", str(err.value)).group(1))
    assert 2 <= fit < 20
    _, members = fleet_run.lab_fleet(lab, fit, per_lab=fit, seed=0)  # and that many do
    assert len(members) == fit


def test_des_robot_run_refuses_a_crowded_lab_in_one_line(tmp_path, capsys, monkeypatch):
    import des_robot.experiments.fleet as fleet_run

    monkeypatch.setattr(fleet_run, "START_DRAWS", 300)
    code = main(["run", str(ROOT / "sim" / "fleet.py"), "--set", "robots=20", "--set",
                 "per_lab=20", "--until", "1", "--out", str(tmp_path / "o")])
    assert code == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1
    assert "sim/fleet.py" in err[0]
    assert "robots fit in lab 0" in err[0]
