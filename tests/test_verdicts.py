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
