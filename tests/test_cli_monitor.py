"""``des-robot monitor`` and the supervisory bad input at the command line."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from des_robot.cli import main

ROOT = Path(__file__).resolve().parent.parent
LABMATE = str(ROOT / "models" / "labmate.py")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def trace(tmp_path, records, name="trace.jsonl"):
    path = tmp_path / name
    path.write_text("".join(json.dumps(r) + "\n" for r in records))
    return str(path)


def state(t, a, b, cause):
    return {"t": t, "kind": "state", "from": a, "to": b, "cause": cause}


def broadcast(t, cmd, st):
    return {"t": t, "kind": "broadcast", "command": cmd, "state": st, "sender": "c"}


BACK_AFTER_BUMP = [
    state(1.0, "IDLE", "FORWARD", "GO-FRWD"), broadcast(1.01, "GO-FRWD", "FORWARD"),
    state(2.0, "FORWARD", "FAULT", "BUMP"), broadcast(2.01, "BUMP", "FAULT"),
    state(3.0, "FAULT", "IDLE", "RESET"), broadcast(3.01, "RESET", "IDLE"),
    broadcast(3.5, "READ-SONAR", "IDLE"),
    state(4.0, "IDLE", "BACKWARD", "GO-BKWD"), broadcast(4.01, "GO-BKWD", "BACKWARD"),
]


def test_monitor_reports_the_first_violation(tmp_path, capsys):
    path = trace(tmp_path, BACK_AFTER_BUMP)
    code, out, _ = run(capsys, "monitor", path, "--spec", f"{LABMATE}:no-back-after-bump")
    assert code == 1
    assert "violation of 'no-back-after-bump' at t=4.0: GO-BKWD is not allowed in state " \
           "RESET" in out
    assert '"cause": "GO-BKWD"' in out
    assert "string so far (4 events): GO-FRWD BUMP RESET READ-SONAR" in out
    # the same trace is within the turn specification
    code, out, _ = run(capsys, "monitor", path, "--spec", f"{LABMATE}:at-most-two-turns")
    assert code == 0
    assert "none leaves its language" in out


def test_monitor_takes_a_gen_file(tmp_path, capsys):
    from des_robot.core.loader import load_model
    from des_robot.supervisory import to_gen

    spec = load_model(LABMATE).supervisors["no-back-after-bump"].spec
    gen = tmp_path / "spec.gen"
    to_gen(spec, gen)
    code, out, _ = run(capsys, "monitor", trace(tmp_path, BACK_AFTER_BUMP), "--spec", str(gen))
    assert code == 1
    assert "GO-BKWD is not allowed" in out


@pytest.mark.parametrize(("spec", "message"), [
    ("nocolon", "must be MODEL.py:NAME or a .gen file"),
    (f"{LABMATE}:nope", "no supervisor or automaton named 'nope'"),
    ("missing.py:x", "missing.py: no such file"),
    ("missing.gen", "missing.gen: no such file"),
])
def test_monitor_bad_spec(tmp_path, capsys, spec, message):
    code, _, err = run(capsys, "monitor", trace(tmp_path, BACK_AFTER_BUMP), "--spec", spec)
    assert code == 2
    assert err.startswith("error: ")
    assert message in err
    assert len(err.strip().splitlines()) == 1


def test_monitor_bad_trace_and_bad_gen(tmp_path, capsys):
    code, _, err = run(capsys, "monitor", str(tmp_path / "none.jsonl"), "--spec",
                       f"{LABMATE}:no-back-after-bump")
    assert code == 2
    assert "no such trace file" in err
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"t": 1}\nnot json\n')
    code, _, err = run(capsys, "monitor", str(bad), "--spec", f"{LABMATE}:no-back-after-bump")
    assert code == 2
    assert "line 1" in err or "line" in err
    gen = tmp_path / "bad.gen"
    gen.write_text('<Generator name="g">\n<Alphabet> a +Q+ </Alphabet>\n')
    code, _, err = run(capsys, "monitor", trace(tmp_path, BACK_AFTER_BUMP), "--spec", str(gen))
    assert code == 2
    assert err.strip() == f"error: {gen}:2: unknown event flags ['Q'] in '+Q+'"


MODEL = """
from des_robot import Automaton, Event
from des_robot.supervisory import {call}

a = Automaton("A", states={{"s": {{"initial": True, "marked": True}}}}, events=["go", "x"],
              transitions=[("s", "go", "s")])
b = Automaton("B", states={{"t": {{"initial": True, "marked": True}}}},
              events=[{b_events}], transitions=[])
result = {expr}
"""


@pytest.mark.parametrize(("call", "b_events", "expr", "message"), [
    ("parallel", 'Event("go", controllable=False)', "parallel(a, b)",
     "model.py:9: event 'go' is controllable in 'A' but uncontrollable in 'B'"),
    ("supcon", '"go", "z"', "supcon(a, b)",
     "model.py:9: specification 'B' uses events the plant 'A' lacks: ['z']"),
])
def test_check_reports_supervisory_bad_input_in_one_line(tmp_path, capsys, call, b_events,
                                                         expr, message):
    path = tmp_path / "model.py"
    path.write_text(textwrap.dedent(MODEL.format(call=call, b_events=b_events, expr=expr)))
    code, _, err = run(capsys, "check", str(path))
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert err.startswith("error: ")
    assert message in err


# -- sensor events (issue 23): ``sensor`` records are the plant's uncontrollable events ---------

def _sensor(t, band):
    return {"t": t, "kind": "sensor", "sensor": "LS-FRWD", "band": band,
            "event": f"LS-FRWD-{band}", "reading": 0.5 if band == "c" else 0.9}


HOLD_STOP_FILE = str(ROOT / "sim" / "hold_stop.py")


def test_monitor_reads_sensor_records_against_a_supervisor_made_in_a_file(tmp_path, capsys):
    """A GO-FRWD while the front reads close leaves hold-stop's language; one after the
    front cleared does not. The supervisor is found in sim/hold_stop.py by its own name."""
    creep = [_sensor(0.5, "c"), state(1.0, "IDLE", "FORWARD", "GO-FRWD"),
             broadcast(1.01, "GO-FRWD", "FORWARD")]
    code, out, _ = run(capsys, "monitor", "--spec", f"{HOLD_STOP_FILE}:hold-stop",
                       trace(tmp_path, creep))
    assert code == 1
    assert "GO-FRWD is not allowed in state" in out
    assert "t=1.0" in out
    assert "string so far (1 events): LS-FRWD-c" in out
    cleared = [_sensor(0.5, "c"), _sensor(0.8, "f"), state(1.0, "IDLE", "FORWARD", "GO-FRWD"),
               broadcast(1.01, "GO-FRWD", "FORWARD")]
    code, out, _ = run(capsys, "monitor", "--spec", f"{HOLD_STOP_FILE}:HOLD_STOP",
                       trace(tmp_path, cleared, "cleared.jsonl"))
    assert code == 0, out
    assert "3 events of 'hold-stop-spec', none leaves its language" in out


def test_a_supervised_run_stays_within_its_specification(tmp_path, capsys):
    """The run's own trace, sensor records and all, is within hold-stop: the server enforced it."""
    code = main(["run", HOLD_STOP_FILE, "--set", "at_rest=FORWARD", "--until", "60",
                 "--out", str(tmp_path / "run")])
    capsys.readouterr()
    assert code == 0
    path = tmp_path / "run" / "trace.jsonl"
    assert '"kind":"sensor"' in path.read_text().replace(" ", "")
    code, out, _ = run(capsys, "monitor", "--spec", f"{HOLD_STOP_FILE}:hold-stop", str(path))
    assert code == 0, out
    assert "none leaves its language" in out
