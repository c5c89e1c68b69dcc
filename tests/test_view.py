"""The replay page's data (des_robot.trace.view) against the trace it was made from."""

import re
from pathlib import Path

import pytest
from helpers import replay_data

from des_robot.cli.main import main
from des_robot.experiments.run import run_scenario
from des_robot.trace.records import initial_state, read_trace

ROOT = Path(__file__).resolve().parent.parent
EXPERIMENT1 = ROOT / "sim" / "experiment1.py"


@pytest.fixture(scope="module")
def hall(tmp_path_factory):
    out = tmp_path_factory.mktemp("view") / "e1"
    run_scenario(EXPERIMENT1, out, world="hallway", seed=3, until=30.0, plots=False, view=True)
    return out


page_data = replay_data


def test_the_page_holds_the_trace_motion_states_and_windows(hall):
    records = list(read_trace(hall / "trace.jsonl"))
    _, d = page_data(hall / "view.html")
    (rob,) = d["robots"]
    motion = [r for r in records if r["kind"] in ("motion", "end")]
    seg = rob["seg"]
    assert seg["t"] == [round(r["t"], 6) for r in motion]
    assert seg["x"] == pytest.approx([r["x"] for r in motion], abs=1e-5)
    assert seg["h"] == pytest.approx([r["heading"] for r in motion], abs=1e-5)
    assert [d["clients"][c] if c >= 0 else None for c in seg["c"]] == [
        r.get("client") for r in motion]
    states = [r for r in records if r["kind"] == "state"]
    assert [d["states"][s] for s in rob["ss"]] == [initial_state(records),
                                                   *(r["to"] for r in states)]
    selects = [r for r in records if r["kind"] in ("select", "held")]
    assert len(rob["win"]) == len(selects) > 0
    for w, r in zip(rob["win"], selects, strict=True):
        assert w[0] == round(r["t"], 6)
        assert w[2][0] == r["client"]
        assert [c[0] for c in w[3]] == [c["client"] for c in r["losers"]]
    scans = [r for r in records if r["kind"] == "scan"]
    assert rob["scans"] == [r["ranges"] for r in scans]
    assert d["world"]["name"] == "hallway"
    assert set(d["states"]) >= {"IDLE", "FORWARD"}


def test_the_page_is_self_contained(hall):
    text, d = page_data(hall / "view.html")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text)
    assert "<script src" not in text
    assert d["diagram"] is None or d["diagram"].startswith("<svg")


def test_view_command_rebuilds_the_run_page(hall, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "again.html"
    assert main(["view", str(hall / "trace.jsonl"), "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    assert page_data(out)[1]["robots"] == page_data(hall / "view.html")[1]["robots"]


@pytest.mark.parametrize(("content", "message"), [
    (None, "no such trace file"),
    ("not json\n", "not a trace"),
    ('{"a": 1}\n', "every line must be a record with t and kind"),
])
def test_view_bad_input_is_one_line(tmp_path, capsys, content, message):
    path = tmp_path / "trace.jsonl"
    if content is not None:
        path.write_text(content, encoding="utf-8")
    assert main(["view", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert message in err


def test_view_unknown_world_is_named(hall, capsys):
    assert main(["view", str(hall / "trace.jsonl"), "--world", "no-such-world"]) == 2
    assert "no-such-world" in capsys.readouterr().err


def test_run_no_view_writes_none(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", str(EXPERIMENT1), "--world", "hallway", "--until", "2", "--out",
                 str(out), "--no-view"]) == 0
    assert not (out / "view.html").exists()
    assert "view.html" not in capsys.readouterr().out


def test_the_page_holds_each_logical_sensors_band_by_the_models_own_T(hall):
    from des_robot.core.loader import load_model

    model = load_model(ROOT / "models" / "labmate.py")
    scans = [r["ranges"] for r in read_trace(hall / "trace.jsonl") if r["kind"] == "scan"]
    _, d = page_data(hall / "view.html")
    (rob,) = d["robots"]
    names = [s["name"] for s in rob["ls"]]
    assert names == list(model.sensors)
    assert len(rob["band"]) == len(scans) > 10
    # the model's own fusion and interpretation, walked scan by scan with its hysteresis
    for j, name in enumerate(names):
        logical, bands = model.sensors[name], model.bands_for(name)
        assert rob["ls"][j]["labels"] == list(bands.labels)
        assert rob["ls"][j]["sensors"] == list(logical.sensors)
        tracker = bands.tracker()
        expected = [tracker.update(logical.read(s)) for s in scans]
        got = [rob["ls"][j]["labels"][row[j]] for row in rob["band"]]
        assert got == expected, name
    # the bands change over the run: some sensor reads close at one scan and far at another
    assert any(len({row[j] for row in rob["band"]}) >= 2 for j in range(len(names)))
    front = names.index("LS-FRWD")
    # the sector spans the group's cones: LS-FRWD's is centred ahead
    s = rob["ls"][front]
    assert (s["a0"] + s["a1"]) / 2 == pytest.approx(0.0, abs=0.2)
    assert s["r"] > model.bands_for("LS-FRWD").bands[0].high


def test_the_firing_schedule_is_the_runs_own(tmp_path):
    """The schedule the page derives from the scans is the one the run's plant fired on,
    also when the run's timing changes the number of groups."""
    import shapely

    from des_robot.core.loader import load_model
    from des_robot.geometry import Pose, World
    from des_robot.runtime import Simulation, Timing
    from des_robot.trace.view import firing_schedule

    model = load_model(ROOT / "models" / "labmate.py")
    room = World("room", shapely.box(0.0, 0.0, 10.0, 10.0))
    for timing in (None, Timing.for_robot(model.robot, n_groups=2)):
        sim = Simulation(model, room, Pose(5.0, 5.0, 0.0), timing=timing)
        sim.run(3.0)
        times = [r["t"] for r in sim.trace.of("scan")]
        assert len(times) > 5
        assert firing_schedule(model, times) == sim.plant.schedule
    # scans that keep no schedule's time: none (the page then draws whole scans)
    assert firing_schedule(model, [0.3, 0.61, 0.9]) is None


def test_the_page_holds_each_emergency_with_its_contact_and_transition(tmp_path):
    out = tmp_path / "restless"
    run_scenario(ROOT / "sim" / "restless.py", out, until=64.0, plots=False, view=True)
    records = list(read_trace(out / "trace.jsonl"))
    _, d = page_data(out / "view.html")
    (rob,) = d["robots"]
    ems = [r for r in records if r["kind"] == "emergency"]
    assert len(rob["em"]) == len(ems) >= 1
    for entry, em in zip(rob["em"], ems, strict=True):
        assert entry["t"] == round(em["t"], 6)
        assert (entry["source"], entry["command"]) == (em["source"], em["command"])
        (contact,) = [r for r in records if r["kind"] == "collision" and r["t"] == em["t"]]
        assert entry["side"] == contact["side"]
        assert (entry["x"], entry["y"]) == pytest.approx((contact["x"], contact["y"]), abs=1e-5)
        (step,) = [r for r in records if r["kind"] == "state" and r["t"] == em["t"]]
        assert (entry["from"], entry["to"], entry["cause"]) == (
            step["from"], step["to"], step["cause"])
    assert rob["fire"]["groups"][1] == [1, 5, 9, 13, 17, 21]


def test_a_fleets_emergencies_go_to_the_robot_that_bumped():
    """Two robots touch: each one's page entry names its own bumper and the other robot."""
    from des_robot.trace.view import view_data

    def rec(t, kind, robot, **f):
        return {"t": t, "kind": kind, "robot": robot, **f}

    recs = []
    for name in ("r0", "r1"):
        recs += [rec(0.0, "start", name, seed=0, world="w", x=0.0, y=0.0, heading=0.0,
                     model="m"),
                 rec(0.0, "motion", name, x=0.0, y=0.0, heading=0.0, v=0.3, w=0.0,
                     client="nav")]
    recs += [rec(2.0, "collision", "r0", x=0.6, y=0.0, side="front", bumper="front",
                 bearing=0.0, other="r1"),
             rec(2.0, "collision", "r1", x=1.6, y=0.0, side="back", bumper="back",
                 bearing=3.14, other="r0"),
             rec(2.0, "emergency", "r0", source="front-bumper", command="STOP"),
             rec(2.0, "state", "r0", **{"from": "FORWARD", "to": "FAULT", "cause": "BUMP"}),
             rec(2.0, "emergency", "r1", source="back-bumper", command="STOP"),
             rec(2.0, "state", "r1", **{"from": "FORWARD", "to": "FAULT", "cause": "BUMP"}),
             rec(3.0, "state", "r0", **{"from": "FAULT", "to": "IDLE", "cause": "RESET"})]
    d = view_data(recs)
    (e0,), (e1,) = (r["em"] for r in d["robots"])
    assert (e0["source"], e0["side"], e0["other"], e0["to"]) == ("front-bumper", "front",
                                                                 "r1", "FAULT")
    assert (e1["source"], e1["side"], e1["other"], e1["x"]) == ("back-bumper", "back",
                                                                "r0", 1.6)
    assert "fire" not in d["robots"][0]  # no scans in a fleet's trace
