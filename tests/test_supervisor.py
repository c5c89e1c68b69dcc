"""Supervisors on the LABMATE: declared in the model, checked, enforced by the server, and
monitored on ten seeds' traces (des_robot.analysis.supervisory.supervisor)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from des_robot.analysis.supervisory.supervisor import monitor, trace_events
from des_robot.core.loader import load_model
from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


def _run(seed: int, supervised: bool, until: float = 200.0) -> tuple[list, object]:
    """A run of sim/restless.py (random motions, RESET after a bump), supervised or not."""
    p = prepare(load_scenario(ROOT / "sim" / "restless.py"), seed=seed)
    if supervised:
        for sup in p.model.supervisors.values():
            p.sim.server.supervise(sup)
    p.sim.run(until)
    return p.sim.trace.records, p.model


def test_labmate_supervisors_are_synthesised_and_pass_their_checks() -> None:
    model = load_model(ROOT / "models" / "labmate.py")
    assert set(model.supervisors) == {"no-back-after-bump", "at-most-two-turns"}
    for sup in model.supervisors.values():
        assert not sup.empty
        assert all(r.passed for r in (c.run() for c in sup.checks()))
    spin = model.supervisors["at-most-two-turns"]
    # after TURN-RIGHT twice (one command into RIGHT, one repeat), a third turn is disabled
    state = spin.automaton.initial
    for e in ("TURN-RIGHT", "TURN-RIGHT"):
        state = spin.automaton.step(state, e)
    assert "TURN-RIGHT" in spin.disabled(state)
    assert "BUMP" not in spin.disabled(state)  # uncontrollable: never disabled


def test_no_supervised_trace_leaves_the_specifications_on_ten_seeds() -> None:
    disabled: Counter = Counter()
    for seed in range(10):
        records, model = _run(seed, supervised=True)
        events = [e for _, _, e in trace_events(records, model.automaton.events)]
        assert len(events) > 50
        for sup in model.supervisors.values():
            assert monitor(sup.spec, events) is None, (seed, sup.name)
        disabled.update(r["supervisor"] for r in records if r["kind"] == "disabled")
        assert not any(r["kind"] == "unsupervised" for r in records)
    # both supervisors did refuse commands
    assert disabled["no-back-after-bump"] > 0
    assert disabled["at-most-two-turns"] > 0


def test_an_unsupervised_run_leaves_both_specifications() -> None:
    records, model = _run(0, supervised=False)
    events = [e for _, _, e in trace_events(records, model.automaton.events)]
    spin = monitor(model.supervisors["at-most-two-turns"].spec, events)
    assert spin is not None
    assert spin.event in ("TURN-LEFT", "TURN-RIGHT")
    back = monitor(model.supervisors["no-back-after-bump"].spec, events)
    assert back is not None
    assert back.event == "GO-BKWD"
    assert "BUMP" in back.prefix


@pytest.mark.parametrize("seed", [0])
def test_disabled_commands_are_recorded(seed: int) -> None:
    records, _ = _run(seed, supervised=True, until=60.0)
    d = [r for r in records if r["kind"] == "disabled"]
    assert d
    assert {"client", "command", "supervisor", "state"} <= set(d[0])


def test_the_run_command_enforces_the_supervisors_it_is_told_to(tmp_path, capsys) -> None:
    from des_robot.cli.main import main

    specs = ("no-back-after-bump", "at-most-two-turns")
    free, held = tmp_path / "free", tmp_path / "held"
    args = ["run", str(ROOT / "sim" / "restless.py"), "--seed", "0", "--until", "200"]
    assert main([*args, "--out", str(free)]) == 0
    assert main([*args, "--out", str(held), *(w for s in specs for w in ("--supervise", s))]) == 0
    capsys.readouterr()
    spec = [f"{ROOT / 'models' / 'labmate.py'}:{s}" for s in specs]
    unsupervised = [main(["monitor", str(free / "trace.jsonl"), "--spec", s]) for s in spec]
    supervised = [main(["monitor", str(held / "trace.jsonl"), "--spec", s]) for s in spec]
    assert unsupervised == [1, 1]  # seed 0 leaves both specifications unsupervised
    assert supervised == [0, 0]
    held_records = (held / "trace.jsonl").read_text(encoding="utf-8")
    assert '"kind":"disabled"' in held_records.replace(" ", "")


def test_a_scenario_naming_an_undeclared_supervisor_is_refused(tmp_path, capsys) -> None:
    from des_robot.cli.main import main

    code = main(["run", str(ROOT / "sim" / "restless.py"), "--supervise", "nope",
                 "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert "supervisor 'nope'" in err
    assert "restless.py" in err
