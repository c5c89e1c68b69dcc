"""The third robot, models/agv.py, through every command: check, render, run, monitor,
--supervise and live; its scenario sim/agv.py free of collisions over ten seeds in the
warehouse (issue 21, item 7)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from helpers import SilentTransport

from des_robot.cli import main
from des_robot.core.loader import load_model
from des_robot.core.table import NO_COMMAND
from des_robot.experiments.run import run_scenario
from des_robot.geometry.robot import body_for, ring_for

ROOT = Path(__file__).resolve().parent.parent
AGV = ROOT / "models" / "agv.py"
SCENARIO = ROOT / "sim" / "agv.py"
WAREHOUSE = ROOT / "sim" / "worlds" / "warehouse.json"
LABMATE = ROOT / "models" / "labmate.py"


def _records(folder: Path) -> list[dict]:
    lines = (folder / "trace.jsonl").read_text(encoding="utf-8").splitlines()
    return [json.loads(line) for line in lines]


def _client_scenario(tmp_path: Path, name: str, body: str, start: tuple[float, ...],
                     until: float) -> Path:
    """A scenario file of the AGV driven by one custom client ``body`` (its process ``run``)."""
    path = tmp_path / f"{name}.py"
    path.write_text(
        "from des_robot import Scenario, custom\n\n" + body + "\n\n"
        f"scenario = Scenario(name={name!r}, model={str(AGV)!r}, world={str(WAREHOUSE)!r},\n"
        f"                    start={start!r}, clients=[custom({name!r}, run, priority=3)],\n"
        f"                    until={until!r}, seed=0)\n", encoding="utf-8")
    return path


# -- the declaration ------------------------------------------------------------------------
def test_agv_checks_and_renders(tmp_path, capsys):
    assert main(["check", str(AGV)]) == 0
    out = capsys.readouterr().out
    assert "ESTOP is left only by ACK" in out
    assert "12 of 12 checks passed" in out
    assert main(["render", str(AGV), "--out", str(tmp_path), "--format", "dot,md,svg"]) == 0
    dot = (tmp_path / "agv.dot").read_text(encoding="utf-8")
    assert "ESTOP" in dot
    assert "ACK" in dot
    assert "REVERSE 0.4" in (tmp_path / "react.md").read_text(encoding="utf-8")
    assert (tmp_path / "back-off-after-estop.dot").is_file()
    # the robot itself: its eight cones, and the architecture from its own parts
    svg = (tmp_path / "robot.svg").read_text(encoding="utf-8")
    assert svg.count("cone") >= 8
    arch = (tmp_path / "architecture.dot").read_text(encoding="utf-8")
    assert all(name in arch for name in ("LS-FAN", "LS-PORT", "LS-STBD", "LS-TAIL"))


def test_agv_is_its_own_robot():
    m = load_model(AGV)
    lab = load_model(LABMATE)
    robot = m.robot
    xs = [x for x, _ in robot.body.polygon]
    ys = [y for _, y in robot.body.polygon]
    assert (max(xs) - min(xs), max(ys) - min(ys)) == pytest.approx((0.8, 0.5))
    assert robot.drive.kind == "differential"
    assert robot.drive.start_time == pytest.approx(0.1)
    assert robot.drive.turn_rate <= 2 * robot.drive.speed / robot.drive.track
    assert robot.bumpers.sides == ("front",)
    ring = ring_for(m)
    assert ring.n == 8
    gaps = sorted({round(math.degrees(b - a)) % 360
                   for a, b in zip(ring.angles, ring.angles[1:], strict=False)})
    assert len(gaps) > 1  # an uneven ring: 20 degrees across the fan, wider elsewhere
    assert body_for(m).radius == pytest.approx(math.hypot(0.4, 0.25))
    # not radial: the fan sits on the front face, each transducer on its own axis
    mounts = robot.sonar.mounts
    assert [x for x, _, _ in mounts[:5]] == pytest.approx([0.4] * 5)
    assert any(abs(math.atan2(y, x) - a) > 0.1 for x, y, a in mounts if (x, y) != (0, 0))
    # none of the LABMATE's names
    assert not set(m.commands) & set(lab.commands)
    assert not set(m.automaton.states) & set(lab.automaton.states)
    assert not set(m.sensors) & set(lab.sensors)
    assert len(m.sensors) == 4
    assert sorted(len(s.sensors) for s in m.sensors.values()) \
        == [1, 2, 2, 3]


@pytest.mark.parametrize(
    ("ahead", "port", "stbd", "tail", "answer"),
    [("stop", "tight", "near", "free", "PIVOT-R 90"),   # away from the close port flank
     ("stop", "near", "tight", "free", "PIVOT-L 90"),   # away from the close starboard flank
     ("stop", "free", "near", "free", "PIVOT-L 90"),    # towards the free flank
     ("stop", "tight", "tight", "free", "REVERSE 0.4"),
     ("go", "tight", "near", "near", "PIVOT-R 15"),
     ("go", "near", "near", "near", NO_COMMAND)],
)
def test_the_table_turns_away_from_the_close_side_as_written(ahead, port, stbd, tail, answer):
    table = load_model(AGV).tables["react"]
    got = table.lookup({"state": "DRIVING", "ahead": ahead, "port": port, "stbd": stbd,
                        "tail": tail})
    assert got == answer if answer is NO_COMMAND else str(got) == answer


# -- the simulator --------------------------------------------------------------------------
def test_a_short_run_avoids_the_racks_and_stays_in_the_automaton(tmp_path, capsys):
    result = run_scenario(SCENARIO, tmp_path, seed=0, until=90.0, plots=False)
    s = result.summary
    assert s["collisions"] == 0
    assert s["distance"] > 20.0  # it drives, at 0.5 m/s, not spins in place
    records = _records(tmp_path)
    assert any(r["kind"] == "motion" and r.get("client") == "collision-avoidance"
               for r in records)
    spec = f"{AGV}:fsm"
    assert main(["monitor", str(tmp_path / "trace.jsonl"), "--spec", spec]) == 0
    assert "none leaves its language" in capsys.readouterr().out


@pytest.mark.slow  # ten 300 s runs, 2-6 s each
def test_agv_wanders_the_warehouse_without_collisions_over_ten_seeds(tmp_path):
    for seed in range(10):
        s = run_scenario(SCENARIO, tmp_path / str(seed), seed=seed, plots=False).summary
        assert s["collisions"] == 0, seed
        assert s["distance"] > 80.0, seed      # measured 114-133 m
        assert s["cells_visited"] > 100, seed  # measured 150-196 cells of 0.5 m
        assert s["stuck"] == 0, seed


BLIND = '''
MOVES = ("AHEAD", "AHEAD", "PIVOT-L", "PIVOT-R", "REVERSE", "HALT")


def run(ctx):
    """Random motions without a look at the sonar; ACK an e-stop after a second."""
    while True:
        if ctx.state == "ESTOP":
            yield ctx.env.timeout(1.0)
            cmd, arg = "ACK", None
        else:
            cmd = ctx.rng.choice(MOVES)
            arg = 45 if cmd.startswith("PIVOT") else (None if cmd == "HALT" else 1.0)
        ctx.send(cmd, arg)
        yield ctx.env.timeout(ctx.rng.uniform(0.05, 1.5))
'''


def test_a_blind_driver_bumps_and_only_ack_leaves_the_estop(tmp_path, capsys):
    """Commands selected just before a bump, executed after the 0.1 s start delay, must not
    leave ESTOP (issue 21, finding 1): the model's check holds in the simulated trace."""
    path = _client_scenario(tmp_path, "blind", BLIND, (6.0, 4.1, 90.0), 120.0)
    run_scenario(path, tmp_path / "plain", seed=0, plots=False)
    records = _records(tmp_path / "plain")
    leaving = [r["cause"] for r in records if r["kind"] == "state" and r["from"] == "ESTOP"]
    assert len(leaving) >= 5  # it did bump, and was acknowledged
    assert set(leaving) == {"ACK"}
    assert main(["monitor", str(tmp_path / "plain" / "trace.jsonl"), "--spec",
                 f"{AGV}:fsm"]) == 0
    # unsupervised, it drives ahead again right after the ACK: the specification sees it
    assert main(["monitor", str(tmp_path / "plain" / "trace.jsonl"), "--spec",
                 f"{AGV}:back-off-after-estop"]) == 1


# with a start delay, a motion that touches at once used to step E-STOP before the server's
# supervisor saw the motion command (it observed commands when their execution ended): the
# supervisor left its language ('unsupervised') and stopped restricting; it now follows each
# step as the controller takes it
def test_a_supervised_blind_driver_backs_off_after_every_estop(tmp_path, capsys):
    path = _client_scenario(tmp_path, "blind", BLIND, (6.0, 4.1, 90.0), 120.0)
    assert main(["run", str(path), "--out", str(tmp_path / "sup"), "--supervise",
                 "back-off-after-estop"]) == 0
    capsys.readouterr()
    assert not [r for r in _records(tmp_path / "sup") if r["kind"] == "unsupervised"]
    assert main(["monitor", str(tmp_path / "sup" / "trace.jsonl"), "--spec",
                 f"{AGV}:back-off-after-estop"]) == 0


SWING = '''
def run(ctx):
    """Pivot left once, a rack close on the right: the rear corner swings into it."""
    ctx.send("PIVOT-L", 90)
    yield ctx.env.timeout(5.0)
'''


def test_a_rear_corner_touch_does_not_fire_the_front_bumper(tmp_path):
    path = _client_scenario(tmp_path, "swing", SWING, (6.0, 3.3, 0.0), 5.0)
    run_scenario(path, tmp_path / "out", seed=0, plots=False)
    records = _records(tmp_path / "out")
    (touch,) = [r for r in records if r["kind"] == "collision"]  # the corner touches the rack
    assert (touch["side"], touch["bumper"]) == ("back", None)  # where it has no bumper
    assert not [r for r in records if r["kind"] == "state" and r["to"] == "ESTOP"]
    # and the pivot is not over as if it had run out (issue 21, finding 2)
    assert not [r for r in records if r["kind"] == "state" and r["t"] == touch["t"]]


# -- the studies ------------------------------------------------------------------------------
def test_the_timing_study_compares_both_schemes_on_the_agv(tmp_path, capsys):
    out = tmp_path / "timing"
    assert main(["timing", str(ROOT / "sim" / "agv_timing.py"), "--vary",
                 "scheme=centralized,distributed", "--replications", "2", "--until", "60",
                 "--out", str(out)]) == 0
    rows = [json.loads(line) for line in
            (out / "results.jsonl").read_text(encoding="utf-8").splitlines()]
    assert sorted({r["params"]["scheme"] for r in rows}) == ["centralized", "distributed"]
    assert len(rows) == 4
    assert all(r["collisions"] == 0 for r in rows)
    for scheme in ("centralized", "distributed"):  # each reacted to the racks it met
        assert sum(r["reaction_latency"]["n"] for r in rows
                   if r["params"]["scheme"] == scheme) > 0
    summary = (out / "summary.md").read_text(encoding="utf-8")
    assert "LS-FAN (3), LS-PORT (2), LS-STBD (2), LS-TAIL (1)" in summary
    assert main(["timing", str(ROOT / "sim" / "agv_timing.py"), "--vary", "sensors=8,16",
                 "--out", str(tmp_path / "refused")]) == 2  # an uneven ring is not re-spaced
    assert "agv_timing.py" in capsys.readouterr().err


def test_the_tolerance_analysis_reads_the_agvs_own_ring(capsys):
    assert main(["tolerance", "ring", "2.0", "--model", str(AGV), "--json"]) == 0
    ring = json.loads(capsys.readouterr().out)
    assert ring["robot"] == "agv"
    phis = sorted(round(math.degrees(p["phi_rad"])) for p in ring["pairs"])
    assert phis == [20, 20, 20, 20, 50, 50, 90, 90]  # the fan's pairs and the wide ones
    for sub in (["region", "2.0"], ["plan", "2.0", "--tolerance", "0.2"]):
        assert main(["tolerance", *sub, "--model", str(AGV), "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["robot"] == "agv"


# -- live -------------------------------------------------------------------------------------
def test_every_agv_client_builds_and_starts_in_a_live_client_process(tmp_path):
    from des_robot.live.roles import ClientProcess, LiveOptions, Node, Setup
    from des_robot.runtime.guard import guard

    opts = LiveOptions(str(SCENARIO), str(tmp_path / "out"), transport="local")
    setup = Setup.load(opts)
    assert len(setup.names) == 4  # server, robot, collision avoidance, navigator
    for rank in range(2, len(setup.names)):
        client = ClientProcess(Node(SilentTransport(rank, len(setup.names)), setup, opts))
        failures: list[str] = []
        env = client.node.env
        env.process(guard(env, client.spec.name, client.process(client.ctx),
                          lambda _error, message, out=failures: out.append(message)))
        env.run(until=1.0)
        assert failures == []


@pytest.mark.slow  # four processes in wall-clock time: about 15 s
def test_agv_runs_live_over_the_local_transport(tmp_path, capsys):
    out = tmp_path / "live"
    assert main(["live", str(SCENARIO), "--transport", "local", "--until", "10",
                 "--speed", "5", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert s["collisions"] == 0
    assert s["distance"] > 2.0
    assert main(["monitor", str(out / "trace.jsonl"), "--spec", f"{AGV}:fsm"]) == 0


# -- the paper report -------------------------------------------------------------------------
@pytest.mark.slow  # the scout's two 600 s runs and the AGV's 300 s one
def test_the_paper_shows_the_agv_beside_the_scout(tmp_path):
    from des_robot.paper.another_robot import another_robot_entries

    entries = another_robot_entries(tmp_path, 0)
    titles = [e.title for e in entries]
    assert titles.index("The same tool, another robot: the AGV") > titles.index(
        "The same tool, another robot: the scout")
    agv = [e for e in entries if "AGV" in e.title]
    assert [e.title for e in agv] == ["The same tool, another robot: the AGV",
                                      "The AGV's reaction table (react)",
                                      "The AGV in the warehouse"]
    assert all(not e.missing for e in agv)
    assert "rectangular body 0.80 m x 0.50 m" in agv[0].text
    assert "a bumper on its front only" in agv[0].text
    assert "12 of 12 checks pass" in agv[0].text
    assert " 0 collisions" in agv[2].text
    for e in agv:
        for image in e.images:
            assert (tmp_path / image).is_file()
