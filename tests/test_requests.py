"""Logical-sensor requests in simulation: plans, commands, fusion, and promises against truth.

The statistical tests place targets at random (seeded) and count how often the request's
answer keeps its promise. Claims with probability 1 must hold every time; claims with a
probability p must hold at least as often as p allows, with a margin of three binomial
standard deviations (a fair process falls below it about once in 700 runs).
"""

from __future__ import annotations

import functools
import math
import re
from pathlib import Path

import numpy as np
import pytest
import shapely

from des_robot.analysis.tolerance import STRATEGIES, InfeasibleRequest, SonarParams, plan
from des_robot.cli import main
from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.experiments.recipes import Frame as RunFrame
from des_robot.geometry import Obstacle, Pose, World
from des_robot.runtime import ClientDef, Simulation, Timing
from des_robot.runtime.options import RunOptions
from des_robot.studies.requests import (
    Action,
    Frame,
    Reading,
    Request,
    Rig,
    binomial_floor,
    check_request,
    classify,
    command_for,
    compile_plan,
    fuse,
    plan_request,
    promise_rows,
    promise_summary,
    request_client,
    sonar_params,
)
from des_robot.studies.requests.trial import run_request

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "models" / "labmate.py"
THETA = math.radians(11.0)
OFFSET0 = math.radians(7.5)  # transducer 0 looks 7.5 degrees left of the heading
PARAMS = SonarParams(r=0.38, w_r=math.radians(45.0), v_s=343.0)


def facing_north(x: float, y: float) -> Pose:
    """The robot pose whose transducer 0 has its apex at (x, y) and looks along +y."""
    return Pose(x, y - 0.38, math.pi / 2 - OFFSET0)


def tip_world(x: float, y: float, size: float = 0.03) -> World:
    """A room with a small diamond whose tip at (x, y) points at the robot (south).

    For every apex within 45 degrees of south the tip is the diamond's nearest point, so a
    point target: two readings that see the diamond see the same point.
    """
    diamond = shapely.Polygon([(x, y), (x + size, y + size), (x, y + 2 * size),
                               (x - size, y + size)])
    return World("tip", shapely.box(0.0, 0.0, 6.0, 12.0), [Obstacle("tip", diamond)])


# -- the request and its eager checks -----------------------------------------------------

def test_request_fields_are_checked():
    with pytest.raises(ValueError, match="give exactly one of tolerance= or deadline="):
        Request(0, tolerance=0.3, deadline=1.0)
    with pytest.raises(ValueError, match=r"request for transducer 0: tolerance must be a number "
                                         r"> 0, got -0.1"):
        Request(0, tolerance=-0.1)
    with pytest.raises(ValueError, match=r"strategies \['teleport'\] must be one of "
                                         r"\['repeat'"):
        Request(0, tolerance=0.3, strategies=("teleport",))
    with pytest.raises(ValueError, match=r"request for LS-FRWD: min_probability must be in "
                                         r"\(0, 1\], got 0"):
        Request("LS-FRWD", tolerance=0.3, min_probability=0)
    with pytest.raises(ValueError, match="sensor must be a transducer index >= 0"):
        Request(-1, tolerance=0.3)
    with pytest.raises(ValueError, match="standoff must be a distance >= 0 m"):
        Request(0, tolerance=0.3, standoff=-1.0)
    assert Request(0, tolerance=0.3, strategies="rotate").strategies == ("rotate",)


def test_tolerance_below_the_physical_limit_is_refused_naming_it():
    with pytest.raises(InfeasibleRequest, match=r"below the physical limit 2\*x_min = "
                                                r"2\*y_min\*tan\(theta\) = 0.05831 m"):
        check_request(SonarParams(), Request(0, tolerance=0.05))


def test_deadline_shorter_than_one_measurement_is_refused_naming_t_m():
    with pytest.raises(InfeasibleRequest, match=r"deadline 0.01 s is shorter than one "
                                                r"measurement t_m = 2\*y_max/v_s = 0.06235 s"):
        check_request(SonarParams(), Request("LS-FRWD", deadline=0.01))


def test_standoff_limit_is_named():
    req = Request(0, tolerance=0.2, strategies=("approach",), standoff=0.7)
    with pytest.raises(InfeasibleRequest, match=r"below the standoff limit "
                                                r"2\*standoff\*tan\(theta\) = 0.2721 m") as err:
        check_request(PARAMS, req)
    assert err.value.best is not None
    assert err.value.best.strategy == "approach"
    # the same tolerance is fine without the standoff, and the plan stays out of it
    assert plan_request(PARAMS, Request(0, tolerance=0.3, standoff=0.7), 2.5).tolerance <= 0.3
    near = plan_request(PARAMS, Request(0, tolerance=0.3, standoff=0.7), 2.5)
    assert 2.5 - sum(s.amount for s in near.steps if hasattr(s, "amount")) >= 0.7 - 1e-9


def test_feasible_requests_pass_the_eager_check():
    check_request(PARAMS, Request(0, tolerance=0.3))
    check_request(PARAMS, Request(0, deadline=0.1))
    check_request(PARAMS, Request(0, tolerance=0.5, strategies=("rotate",), min_probability=0.1))


def test_plan_request_without_overheads_is_the_planner():
    req = Request(0, tolerance=0.3)
    assert plan_request(PARAMS, req, 2.0) == plan(PARAMS, 2.0, tolerance=0.3)


def test_deadline_plans_leave_room_for_the_overheads():
    req = Request(0, deadline=2.0)
    bare = plan_request(PARAMS, req, 2.0)
    assert bare.strategy == "approach"
    def overhead(p):
        return 0.5 if p.strategy != "repeat" else 0.0
    tight = plan_request(PARAMS, req, 2.0, spent=0.2, overhead=overhead)
    assert tight.time + overhead(tight) <= 2.0 - 0.2 + 1e-12
    assert tight.tolerance > bare.tolerance  # less time left, a wider region
    none_left = Request(0, deadline=0.3, strategies=("approach",))
    with pytest.raises(InfeasibleRequest, match=r"deadline 0\.3 s cannot be kept: 0\.25 s went"):
        plan_request(PARAMS, none_left, 2.0, spent=0.25, overhead=lambda p: 1.0)


# -- compiling a plan ---------------------------------------------------------------------

def test_moves_along_the_axis_turn_to_it_and_back():
    p = plan(PARAMS, 2.0, tolerance=0.3)
    acts = compile_plan(p, OFFSET0)
    assert [a.kind for a in acts] == ["turn", "go", "turn", "read"]
    assert acts[0].amount == pytest.approx(OFFSET0)
    assert acts[2].amount == pytest.approx(-OFFSET0)
    assert acts[1].amount == pytest.approx(p.steps[1].amount)


def test_sideways_turns_are_merged_with_the_alignment():
    p = plan(PARAMS, 2.0, tolerance=0.6, strategies=("sideways",), min_probability=0.1)
    acts = compile_plan(p, OFFSET0)
    assert [a.kind for a in acts] == ["turn", "go", "turn", "read"]
    assert math.degrees(acts[0].amount) == pytest.approx(-90 + 7.5)
    assert math.degrees(acts[2].amount) == pytest.approx(90 - 7.5)
    assert acts[0].steps == (1, 2)  # the plan's quarter turn and the move's alignment


def test_a_vanishing_approach_is_dropped_with_its_turns():
    p = plan(PARAMS, 2.5, tolerance=0.6, strategies=("approach+rotate",), min_probability=0.1)
    assert p.steps[1].amount < 1e-3
    acts = compile_plan(p, OFFSET0)
    assert [a.kind for a in acts] == ["read", "turn", "read"]
    assert acts[0].steps == (1, 2)


def test_commands_use_the_models_units(labmate):
    bound = labmate.robot.bindings
    go = command_for(Action("go", 1.0, (1,)), labmate.commands, bound)
    assert go.name == "GO-FRWD"
    assert go.arg == pytest.approx(1.0 / 0.0254)
    assert go.si == \
        pytest.approx(1.0)
    right = command_for(Action("turn", -math.radians(30), (1,)), labmate.commands, bound)
    assert (right.name, right.arg) == ("TURN-RIGHT", pytest.approx(30.0))
    assert command_for(Action("go", 1e-4, (1,)), labmate.commands, bound) is None
    with pytest.raises(ValueError, match="read sensor \\+0 is not a motion"):
        command_for(Action("read", 0.0, (1,)), labmate.commands, bound)
    # the commands are the ones the robot binds: no binding, no command
    with pytest.raises(ValueError, match="the robot binds no command to 'backward'"):
        command_for(Action("go", -1.0, (1,)), labmate.commands,
                    {c: a for c, a in bound.items() if a != "backward"})


# -- readings and their fusion ------------------------------------------------------------

def test_classify_same_farther_nearer():
    a = Frame(0.0, 0.0, math.pi / 2)
    beside = Frame(0.3, 0.0, math.pi / 2)  # moved 0.3 m to the right
    assert classify(a, 2.0, beside, 2.0, THETA) == "same"
    assert classify(a, 2.0, beside, 2.5, THETA) == "farther"
    assert classify(a, 2.0, beside, 1.5, THETA) == "nearer"
    closer = Frame(0.0, 1.0, math.pi / 2)
    assert classify(a, 3.0, closer, 2.0, THETA) == "same"
    assert classify(a, 3.0, closer, 1.9, THETA) == "nearer"


def test_fusion_of_a_sideways_pair_is_the_overlap_on_the_arc():
    p = SonarParams()
    a = Reading(Frame(0.0, 0.0, math.pi / 2), 2.0, 0, 0.0)
    b = Reading(Frame(0.2, 0.0, math.pi / 2), 2.0, 0, 1.0)
    claim = fuse("sideways", [a, b], p)
    assert claim.outcome == "same"
    assert claim.source == 0
    z = 2.0 * math.tan(p.theta)
    (lo, hi), = claim.intervals
    assert hi == pytest.approx(z, abs=1e-3)
    assert lo == pytest.approx(0.2 - z, abs=0.01)  # the flat overlap, to within 0.5 % of y
    assert claim.probability == pytest.approx((2 * z - 0.2) / (2 * z + 0.2))
    far = fuse("sideways", [a, Reading(b.frame, 3.0, 0, 1.0)], p)
    assert far.outcome == "farther"
    assert far.probability == 1.0
    assert far.span == pytest.approx(0.2, abs=0.01)  # the strip the second cone left


def test_a_single_reading_claims_its_whole_footprint():
    claim = fuse("repeat", [Reading(Frame(1.0, 1.0, 0.0), 2.0, 3, 0.0)], SonarParams())
    assert claim.outcome == "single"
    assert claim.width == pytest.approx(2 * 2.0 * math.tan(THETA))
    assert claim.estimate() == pytest.approx((3.0, 1.0))
    assert claim.contains((1.0 + 2.0 * math.cos(0.1), 1.0 + 2.0 * math.sin(0.1)))
    assert not claim.contains((1.0 + 2.0 * math.cos(0.3), 1.0 + 2.0 * math.sin(0.3)))


# -- requests in simulation ---------------------------------------------------------------

def simulate(labmate, world, start, reqs, *, clients=(), until=60.0, seed=0):
    sim = Simulation(labmate, world, start, list(clients), seed=seed,
                     options=RunOptions(record_scans=False))
    rig = Rig.of(RunFrame(labmate, world, None, sim.timing, sim.ring, sim.schedule, seed,
                          sim.goal_reached, sim.driver.pose_at_time))
    sim.add_client(ClientDef(ClientSpec("ls-request", ClientKind.GENERAL_CONTROLLER, 3),
                             functools.partial(request_client, requests=reqs, rig=rig,
                                               on_done=sim.goal_reached)))
    sim.run(until)
    return sim.trace.records


def test_trace_records_plan_steps_and_measure(labmate):
    world = tip_world(3.1, 3.5)
    records = simulate(labmate, world, facing_north(3.0, 1.5), [Request(0, tolerance=0.5)])
    kinds = [r["kind"] for r in records if r["kind"] in
             ("request", "plan", "plan_step", "measure")]
    assert kinds == ["request", "plan", "plan_step", "plan_step", "plan_step", "plan_step",
                     "measure"]
    plan_rec = next(r for r in records if r["kind"] == "plan")
    assert plan_rec["strategy"] == "approach"
    assert plan_rec["transducer"] == 0
    assert plan_rec["steps"][1]["step"] == "move"
    steps = [r for r in records if r["kind"] == "plan_step"]
    assert [s["action"] for s in steps] == ["turn", "go", "turn", "read"]
    assert steps[0]["commands"] == ["TURN-LEFT 7.5"]
    assert steps[1]["commands"][0].startswith("GO-FRWD ")
    m = next(r for r in records if r["kind"] == "measure")
    assert m["truth"] == pytest.approx([3.1, 3.5])
    assert m["within"]
    assert m["met"]
    assert m["error"] <= 0.25
    assert m["predicted_time"] < m["time"] <= m["expected_time"]
    # every command of the request went through the server with its priority
    sel = [r for r in records if r["kind"] == "select" and r["client"] == "ls-request"]
    assert {r["priority"] for r in sel} == {3}
    assert {r["command"] for r in sel} == {"GET-POSITION", "TURN-LEFT", "TURN-RIGHT", "GO-FRWD"}


def test_same_seed_same_records(labmate):
    world = tip_world(2.8, 4.0)
    reqs = [Request(0, tolerance=0.4, min_probability=0.2)]
    one = simulate(labmate, world, facing_north(3.0, 1.5), reqs, seed=3)
    two = simulate(labmate, world, facing_north(3.0, 1.5), reqs, seed=3)
    assert one == two


def test_logical_sensor_requests_use_the_nearest_transducer(labmate):
    world = tip_world(3.15, 3.0)
    records = simulate(labmate, world, facing_north(3.0, 1.5),
                       [Request("LS-FRWD", tolerance=0.8)])
    plan_rec = next(r for r in records if r["kind"] == "plan")
    assert plan_rec["transducer"] == 0
    assert plan_rec["strategy"] == "repeat"


def test_deadline_requests_answer_within_their_deadline(labmate):
    rng = np.random.default_rng(5)
    for _ in range(6):
        d = rng.uniform(1.5, 3.0)
        e = rng.uniform(-0.8, 0.8) * d * math.tan(THETA)
        t = run_request(labmate, tip_world(3.0 + e, 1.5 + d), facing_north(3.0, 1.5),
                        Request(0, deadline=float(rng.uniform(0.5, 3.0))))
        r = t.record
        assert r is not None, t.failure
        assert r["time"] <= r["deadline"]
        assert r["expected_time"] <= r["deadline"] + 1e-9


def test_collision_avoidance_wins_and_the_request_retries_then_fails(labmate):
    # a 0.15 m tolerance needs the sensor 0.39 m from the wall: inside the "close" band
    wall = World("wall", shapely.box(0.0, 0.0, 6.0, 4.0))
    t = run_request(labmate, wall, facing_north(3.0, 1.38), Request(0, tolerance=0.15),
                    avoidance=True)
    retries = [r for r in t.records if r["kind"] == "request_retry"]
    assert len(retries) == 2
    assert t.record is None
    assert t.cause == "lost"
    assert re.search(r"interrupted: TURN-LEFT \d+ from collision-avoidance", retries[0]["reason"])
    assert "interrupted" in t.failure
    assert "collision-avoidance" in t.failure
    # with a standoff the same request is refused up front, naming the limit
    t2 = run_request(labmate, wall, facing_north(3.0, 1.38),
                     Request(0, tolerance=0.15, standoff=0.7))
    assert t2.cause == "infeasible"
    assert "standoff limit" in t2.failure


def test_a_query_that_wins_the_window_only_delays_the_step(labmate):
    def pinger(ctx):  # asks for the position every 0.1 s at a higher priority
        while True:
            ctx.send("GET-POSITION")
            yield ctx.env.timeout(0.1)

    spec = ClientSpec("pinger", ClientKind.GENERAL_CONTROLLER, 2)
    records = simulate(labmate, tip_world(3.1, 3.5), facing_north(3.0, 1.5),
                       [Request(0, tolerance=0.5)], clients=[ClientDef(spec, pinger)])
    m = next(r for r in records if r["kind"] == "measure")
    assert m["met"]
    resent = [s for s in records if s["kind"] == "plan_step" and len(s["commands"]) > 1]
    assert resent, "some step should have been sent again after a query won its window"


def test_a_navigator_that_restarts_the_robot_is_detected(labmate):
    """The simple navigator sends GO-FRWD every 0.1 s: the server holds it off while the
    request's own motions run (priority 3 against 9), but while the request waits for a
    reading the robot is at rest, so it drives off; the request notices and starts again."""
    from des_robot.runtime import clients as builtin

    nav = ClientDef(labmate.clients["navigator"],
                    functools.partial(builtin.navigator, period=0.1))
    records = simulate(labmate, tip_world(3.1, 4.5), facing_north(3.0, 1.5),
                       [Request(0, tolerance=0.5, standoff=0.7)], clients=[nav], until=30)
    held = [r for r in records if r["kind"] == "held"]
    assert held
    assert all(r["client"] == "ls-request" for r in held)
    retries = [r for r in records if r["kind"] == "request_retry"]
    assert retries
    assert "the robot moved while transducer 0 within 0.5 m was reading" in retries[0]["reason"]
    assert not [r for r in records if r["kind"] == "measure" and not r["within"]]


def test_no_echo_fails_without_retry(labmate):
    room = World("hall", shapely.box(0.0, 0.0, 6.0, 14.0))
    t = run_request(labmate, room, facing_north(3.0, 1.5), Request(0, tolerance=0.5),
                    avoidance=False)
    assert t.cause == "no echo"
    assert "no echo within y_max = 10.7 m" in t.failure


def test_deterministic_promises_hold_on_walls_every_time(labmate):
    """Approach and single readings (probability 1) over 30 random walls, never wrong."""
    rng = np.random.default_rng(11)
    rows = []
    for i in range(30):
        d = rng.uniform(1.2, 3.5)
        tilt = rng.uniform(-8.0, 8.0)
        wall = shapely.affinity.rotate(shapely.box(0.0, 1.5 + d, 6.0, 1.8 + d), tilt,
                                       origin=(3.0, 1.5 + d))
        world = World("w", shapely.box(-1.0, 0.0, 7.0, 9.0), [Obstacle("wall", wall)])
        tol = float(rng.uniform(0.3, 0.9))
        t = run_request(labmate, world, facing_north(3.0, 1.5), Request(0, tolerance=tol),
                        seed=i)
        assert t.record is not None, t.failure
        rows.append(t.record)
    assert {r["strategy"] for r in rows} <= {"approach", "repeat"}
    assert all(r["within"] and r["met"] for r in rows)
    assert all(r["error"] <= r["promised_tolerance"] / 2 for r in rows)
    summary = promise_summary(promise_rows(rows))
    assert summary["met"] == summary["requests"] == 30


def tip_trials(labmate, strategy, tol, p_min, n, seed):
    """Requests for a tip placed uniformly across transducer 0's first footprint."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        d = rng.uniform(1.5, 3.0)
        e = rng.uniform(-1.0, 1.0) * d * math.tan(THETA)
        req = Request(0, tolerance=tol, strategies=(strategy,), min_probability=p_min)
        t = run_request(labmate, tip_world(3.0 + e, 1.5 + d), facing_north(3.0, 1.5), req,
                        seed=i, avoidance=False)
        if t.record is not None:
            out.append(t.record)
        else:
            assert t.cause == "infeasible", t.failure
    return out


PROBABILISTIC = [("rotate", 0.5, 0.3), ("sideways", 0.5, 0.3), ("neighbour", 0.5, 0.1),
                 ("approach+rotate", 0.3, 0.2)]


def check_promises(rows):
    """Claims of probability 1 always hold, the request is met at least as often as its
    promised probabilities allow, and the "same reading" case occurs as often as the
    geometry says (the tip lies in the second cone)."""
    sure = [r for r in rows if r["region"]["probability"] == 1.0]
    assert all(r["within"] for r in sure), [r["outcome"] for r in sure if not r["within"]]
    assert all(r["first_truth"] is not None for r in rows)
    met = sum(bool(r["met"]) for r in rows)
    p = np.array([r["promised_probability"] for r in rows])
    floor = p.sum() - 3 * math.sqrt(float((p * (1 - p)).sum()))
    assert met >= floor, (met, p.sum())
    # the tip is uniform over the first footprint: it lies in the region the plan narrows
    # to with probability (promised width) / (first footprint), up to the 0.3 % flat/arc gap
    q = np.array([r["promised_tolerance"] / (2 * r["readings"][0][1] * math.tan(THETA))
                  for r in rows])
    same = sum(r["outcome"] == "same" for r in rows)
    spread = 3 * math.sqrt(float((q * (1 - q)).sum())) + 1
    assert abs(same - q.sum()) <= spread, (same, q.sum())


@pytest.mark.parametrize(("strategy", "tol", "p_min"), PROBABILISTIC)
def test_probabilistic_promises_hold_statistically(labmate, strategy, tol, p_min):
    """40 tips uniformly across the first cone (some are refused: the plan's probability
    would fall below p_min at short range)."""
    rows = tip_trials(labmate, strategy, tol, p_min, 40, seed=7)
    assert len(rows) >= 30
    check_promises(rows)


@pytest.mark.slow
@pytest.mark.parametrize(("strategy", "tol", "p_min"), PROBABILISTIC)
def test_probabilistic_promises_hold_over_many_placements(labmate, strategy, tol, p_min):
    """The same checks over 300 placements of another seed (about 10 s in all)."""
    rows = tip_trials(labmate, strategy, tol, p_min, 300, seed=2024)
    assert len(rows) >= 200
    check_promises(rows)


def test_approach_promises_only_what_the_agreeing_reading_shows(labmate):
    """On a point target the approach's probability 1 holds whenever the new reading
    agrees (the tip is still in the narrower cone); when the tip falls out the reading is
    farther, and the side test (a small turn either way) tells which of the edge's two
    side strips holds it: one strip, never wider than the strip ``dx`` the plan record
    promises as ``edge_tolerance``, and within the tolerance whenever that promise is."""
    rows = tip_trials(labmate, "approach", 0.3, 1.0, 40, seed=7)
    assert len(rows) == 40
    assert all(r["within"] for r in rows)
    same = [r for r in rows if r["outcome"] == "same"]
    farther = [r for r in rows if r["outcome"] == "farther"]
    assert len(same) + len(farther) == 40
    assert all(r["met"] and r["error"] <= 0.15 for r in same)
    assert farther
    for r in farther:
        assert r["label"] in ("edge in the left strip", "edge in the right strip")
        assert len(r["region"]["intervals"]) == 1
        assert r["region"]["span"] <= 1.02 * r["edge_tolerance"]
        assert r["met"] or r["edge_tolerance"] > 0.3
    q = np.array([0.3 / (2 * r["readings"][0][1] * math.tan(THETA)) for r in rows])
    assert abs(len(same) - q.sum()) <= 3 * math.sqrt(float((q * (1 - q)).sum())) + 1


def test_binomial_floor_is_the_three_sigma_bound():
    assert binomial_floor(0.5, 100) == pytest.approx(50 - 3 * 5)
    assert binomial_floor(0.0, 10) == 0.0


# -- the scenario recipe and the CLI ------------------------------------------------------

def write_scenario(tmp_path: Path, request: str) -> Path:
    text = ("from des_robot.studies.requests import Request\n"
            "from des_robot.studies.requests.recipes import request_report, requests\n"
            "from des_robot import Scenario, collision_avoidance\n"
            f"scenario = Scenario(name='req', model={str(MODEL)!r}, world='doorway',\n"
            "    clients=[collision_avoidance(), requests([" + request + "], end_run=True)],\n"
            "    until=30.0, reports=[request_report])\n")
    path = tmp_path / "req.py"
    path.write_text(text, encoding="utf-8")
    return path


def test_bad_requests_are_refused_by_the_cli_in_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    path = write_scenario(tmp_path, "Request(0, tolerance=0.02)")
    code = main(["run", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    # the scenario file is named first, then the reason
    assert err.startswith(f"error: {path}: tolerance 0.02 m is below the physical limit 2*x_min")
    assert err.count("\n") == 1
    path = write_scenario(tmp_path, "Request('LS-NOWHERE', tolerance=0.3)")
    assert main(["run", str(path), "--out", str(tmp_path / "out2")]) == 2
    assert "logical sensor 'LS-NOWHERE' must be one of" in capsys.readouterr().err


def test_scenario_report_compares_errors_with_promises(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    path = write_scenario(tmp_path, "Request(0, tolerance=0.5, standoff=0.7), "
                                    "Request(0, deadline=0.5, standoff=0.7)")
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "requests.json" in out
    assert "requests.md" in out
    import json

    data = json.loads((tmp_path / "out" / "requests.json").read_text(encoding="utf-8"))
    assert data["summary"]["measured"] == 2
    assert data["summary"]["met"] == 2
    md = (tmp_path / "out" / "requests.md").read_text(encoding="utf-8")
    assert "| transducer 0 within 0.5 m | approach |" in md


def test_sonar_params_follow_the_simulation(labmate):
    sim = Simulation(labmate, tip_world(3.0, 3.0), facing_north(3.0, 1.5), [])
    p = sonar_params(sim.ring, Timing(), 0.05)
    assert (p.theta, p.r, p.v_r, p.w_r) == (sim.ring.theta, 0.38, 0.3, math.radians(45.0))
    assert STRATEGIES[0] == "repeat"
