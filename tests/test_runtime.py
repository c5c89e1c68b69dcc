"""The runtime's parts: channels, the trace, timing, the server's selection and the controller.

Every simulation here is purpose-built: an empty room, clients that send chosen commands at
chosen times, and assertions on what the server and the controller made of them.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import shapely
import simpy
from hypothesis import given, settings
from hypothesis import strategies as st

from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.errors import SimulationError
from des_robot.geometry import Pose, World, load_world
from des_robot.runtime import (
    Broadcast,
    Channel,
    ClientDef,
    Notice,
    Position,
    Reject,
    Simulation,
    Timing,
)
from des_robot.trace import Trace, read_trace

ROOT = Path(__file__).resolve().parent.parent

ROOM = World("room", shapely.box(0.0, 0.0, 20.0, 20.0))
CENTRE = Pose(10.0, 10.0, 0.0)
T = Timing()
# a command sent at s is selected at s + c + W + L (server docstring), executed at + c
SELECT_DELAY = T.message_latency + T.server_window + T.server_latency


def client(name: str, priority: int, process) -> ClientDef:
    return ClientDef(ClientSpec(name, ClientKind.GENERAL_CONTROLLER, priority), process)


def sends(plan, log: dict | None = None):
    """A client that sends ``(time, command, arg)`` in order; notices and refusals go to ``log``."""

    def process(ctx):
        for t, cmd, arg in plan:
            yield ctx.env.timeout(t - ctx.env.now)
            ctx.send(cmd, arg)
            if log is not None:
                got = yield ctx.env.any_of([ctx.wait_for(Notice), ctx.wait_for(Reject),
                                            ctx.next_broadcast()])
                log.setdefault(ctx.name, []).extend(got.values())

    return process


def simulate(model, clients, *, until=3.0, seed=0, world=ROOM, start=CENTRE, **kw):
    sim = Simulation(model, world, start, clients, seed=seed, record_scans=False, **kw)
    sim.run(until)
    return sim


def of(sim, kind):
    return sim.trace.of(kind)


# -- Channel ------------------------------------------------------------------------------


def test_channel_delivers_after_its_latency_in_send_order():
    env = simpy.Environment()
    got = []
    ch = Channel(env, 0.25, lambda m: got.append((env.now, m)), name="a->b")

    def sender(env):
        ch.send("first")
        ch.send("second")
        yield env.timeout(1.0)
        ch.send("third")

    env.process(sender(env))
    env.run()
    assert got == [(0.25, "first"), (0.25, "second"), (1.25, "third")]
    assert ch.sent == 3


def test_zero_latency_channel_still_goes_through_the_event_queue():
    env = simpy.Environment()
    got = []
    ch = Channel(env, 0.0, got.append)
    ch.send("x")
    assert got == []  # not delivered inside the sender's step
    env.run()
    assert got == ["x"]


@pytest.mark.parametrize("latency", [-1.0, -1e-9])
def test_channel_refuses_a_negative_latency(latency):
    with pytest.raises(ValueError, match=r"channel 'c->s': latency must be >= 0"):
        Channel(simpy.Environment(), latency, print, name="c->s")


@settings(max_examples=30, deadline=None)
@given(gaps=st.lists(st.floats(0.0, 2.0), min_size=1, max_size=12),
       latency=st.floats(0.0, 1.0))
def test_channel_is_fifo_with_constant_delay(gaps, latency):
    env = simpy.Environment()
    got = []
    ch = Channel(env, latency, lambda m: got.append((env.now, m)))
    sent = []

    def sender(env):
        for i, gap in enumerate(gaps):
            yield env.timeout(gap)
            sent.append(env.now)
            ch.send(i)

    env.process(sender(env))
    env.run()
    assert [m for _, m in got] == list(range(len(gaps)))
    assert [t for t, _ in got] == pytest.approx([s + latency for s in sent])


# -- Trace ----------------------------------------------------------------------------------


def test_trace_records_start_with_t_and_kind_and_are_cleaned():
    tr = Trace()
    rec = tr.emit(0.1 + 0.2, "motion", x=-0.0, v=math.nan, w=math.inf, path=[(1.0000000001, 2)])
    assert list(rec)[:2] == ["t", "kind"]
    assert rec == {"t": 0.3, "kind": "motion", "x": 0.0, "v": None, "w": None,
                   "path": [[1.0, 2]]}
    assert tr.records == [rec]
    assert tr.of("motion") == [rec]
    assert tr.counts == {"motion": 1}


def test_trace_streams_every_record_to_its_file(tmp_path):
    path = tmp_path / "deep" / "trace.jsonl"
    tr = Trace(path, keep=False)
    emitted = [tr.emit(0.5, "command", client="a", arg=None), tr.emit(1.0, "end", state="IDLE")]
    tr.write_raw(0.75, "scan", "ranges", [1.5, 2.0])
    tr.close()
    tr.close()  # closing twice is harmless
    assert tr.records == []  # keep=False: nothing held in memory
    assert tr.counts == {"command": 1, "end": 1, "scan": 1}
    lines = path.read_text(encoding="utf-8").splitlines()
    assert [json.loads(x) for x in lines] == [emitted[0], emitted[1],
                                              {"t": 0.75, "kind": "scan", "ranges": [1.5, 2.0]}]
    assert all(" " not in x for x in lines)  # compact separators
    assert list(read_trace(path)) == [json.loads(x) for x in lines]


def test_read_trace_skips_blank_lines(tmp_path):
    path = tmp_path / "t.jsonl"
    path.write_text('{"t":0,"kind":"start"}\n\n  \n{"t":1,"kind":"end"}\n', encoding="utf-8")
    assert [r["kind"] for r in read_trace(path)] == ["start", "end"]


def test_trace_output_is_byte_identical_for_the_same_records(tmp_path):
    def write(path):
        tr = Trace(path)
        for i in range(50):
            tr.emit(i / 7, "select", client="c", priority=i % 10 + 1, arg=math.pi * i,
                    losers=[{"client": "d", "arg": 1 / (i + 1)}])
        tr.write_raw(8.0, "scan", "ranges", [0.1, 0.2])
        tr.close()
        return path.read_bytes()

    assert write(tmp_path / "a.jsonl") == write(tmp_path / "b.jsonl")


def test_a_simulation_streams_its_trace_to_the_file(tmp_path, labmate):
    tr = Trace(tmp_path / "trace.jsonl")
    sim = simulate(labmate, [client("a", 5, sends([(0.5, "GET-POSITION", None)]))], trace=tr)
    assert list(read_trace(tmp_path / "trace.jsonl")) == sim.trace.records
    assert sim.trace.records[0]["kind"] == "start"
    assert sim.trace.records[-1]["kind"] == "end"


# -- Timing -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["message_latency", "server_window", "server_latency",
                                  "decision_time", "stop_time", "start_time", "v_s", "v_r",
                                  "w_r"])
@pytest.mark.parametrize("value", [-1.0, -1e-6, math.inf, math.nan])
def test_timing_refuses_negative_or_non_finite_values_naming_the_parameter(name, value):
    with pytest.raises(ValueError, match=rf"must be finite numbers >= 0: \['{name}'\]"):
        Timing(**{name: value})
    with pytest.raises(ValueError, match=rf"\['{name}'\]"):
        Timing().with_(**{name: value})


@pytest.mark.parametrize("name", ["v_s", "v_r", "w_r", "navigator_period", "n_groups"])
def test_timing_refuses_zero_speeds_naming_the_parameter(name):
    with pytest.raises(ValueError, match=rf"must be > 0.*\['{name}'\]"):
        Timing(**{name: 0})


def test_timing_refuses_unknown_parameters():
    with pytest.raises(ValueError, match=r"unknown timing parameters \['latency'\]"):
        Timing().with_(latency=0.1)


def test_a_negative_latency_never_reaches_a_simulation(labmate):
    with pytest.raises(ValueError, match="message_latency"):
        Simulation(labmate, ROOM, CENTRE, [], timing=Timing(message_latency=-0.001))


# -- Server: the timeline and selection --------------------------------------------------


def test_one_command_follows_the_server_timeline(labmate):
    sim = simulate(labmate, [client("a", 5, sends([(1.0, "GO-FRWD", 0)]))])
    (sel,) = of(sim, "select")
    (state,) = of(sim, "state")
    bc = [b for b in of(sim, "broadcast") if b["sender"] == "a"]
    c = T.message_latency
    assert sel["t"] == pytest.approx(1.0 + SELECT_DELAY)
    assert state["t"] == pytest.approx(1.0 + SELECT_DELAY + c)
    assert (state["from"], state["to"], state["cause"]) == ("IDLE", "FORWARD", "GO-FRWD")
    assert bc[0]["t"] == pytest.approx(1.0 + SELECT_DELAY + 2 * c)
    assert bc[0]["state"] == "FORWARD"


def test_highest_priority_wins_the_window_and_every_loser_is_told(labmate):
    log: dict = {}
    sim = simulate(labmate, [
        client("low", 8, sends([(1.000, "GO-FRWD", 0)], log)),
        client("high", 2, sends([(1.010, "GET-POSITION", None)], log)),
        client("mid", 5, sends([(1.015, "TURN-LEFT", 30)], log)),
    ])
    (sel,) = of(sim, "select")
    assert (sel["client"], sel["priority"], sel["command"]) == ("high", 2, "GET-POSITION")
    assert sorted(x["client"] for x in sel["losers"]) == ["low", "mid"]
    notices = of(sim, "notice")
    assert sorted(n["client"] for n in notices) == ["low", "mid"]
    assert all(n["command"] == "GET-POSITION" and n["t"] == sel["t"] for n in notices)
    for loser, own in (("low", "GO-FRWD"), ("mid", "TURN-LEFT")):
        (msg,) = log[loser]
        assert isinstance(msg, Notice)
        assert msg.executed.sender.name == "high"
        assert msg.own.command.name == own
    (told,) = log["high"]  # the winner hears its own command broadcast
    assert isinstance(told, Broadcast)
    assert (told.sender, told.state) == ("high", "IDLE")
    assert isinstance(sim.contexts["high"].position, Position)
    # the losers were cleared: neither motion ever reached the controller
    assert of(sim, "state") == []
    assert sim.controller.state == "IDLE"
    assert sim.controller.executed == 1
    assert not sim.driver.moving


def test_a_command_arriving_after_the_window_closed_waits_for_the_next(labmate):
    late = 1.0 + T.server_window + 0.001  # arrives just after the first window closed
    sim = simulate(labmate, [
        client("first", 9, sends([(1.0, "GET-POSITION", None)])),
        client("urgent", 1, sends([(late, "GET-POSITION", None)])),
    ])
    sels = of(sim, "select")
    assert [(s["client"], s["losers"]) for s in sels] == [("first", []), ("urgent", [])]
    assert of(sim, "notice") == []
    # the second window opens when the first decision has been broadcast
    first_done = 1.0 + SELECT_DELAY + 2 * T.message_latency
    assert sels[1]["t"] == pytest.approx(first_done + T.server_window + T.server_latency)


def tie_winner(model, seed):
    sim = simulate(model, [client("a", 4, sends([(1.0, "GET-POSITION", None)])),
                           client("b", 4, sends([(1.0, "STOP", None)]))], seed=seed, until=2.0)
    (sel,) = of(sim, "select")
    assert [x["client"] for x in sel["losers"]] == ["b" if sel["client"] == "a" else "a"]
    return sel["client"]


def test_equal_priorities_are_broken_by_the_seeded_rng(labmate):
    winners = {seed: tie_winner(labmate, seed) for seed in range(16)}
    assert set(winners.values()) == {"a", "b"}  # both can win
    assert all(tie_winner(labmate, s) == w for s, w in list(winners.items())[:4])  # reproducible


def test_a_dynamic_priority_function_changes_the_winner(labmate):
    def clients():
        return [client("steady", 3, sends([(1.0, "GET-POSITION", None)])),
                client("riser", 9, sends([(1.0, "STOP", None)]))]

    assert of(simulate(labmate, clients()), "select")[0]["client"] == "steady"
    seen = []

    def urgent_when_idle(msg, state):
        seen.append((msg.sender.name, state))
        return 1 if state == "IDLE" else 10

    sim = simulate(labmate, clients(), priorities={"riser": urgent_when_idle})
    (sel,) = of(sim, "select")
    assert (sel["client"], sel["priority"]) == ("riser", 1)
    assert sel["losers"] == [{"client": "steady", "priority": 3, "command": "GET-POSITION",
                              "arg": None}]
    assert ("riser", "IDLE") in seen


def test_a_dynamic_priority_outside_1_to_10_is_refused(labmate):
    with pytest.raises(ValueError, match=r"priority of 'a'.*outside 1\.\.10"):
        simulate(labmate, [client("a", 3, sends([(0.5, "STOP", None)]))],
                 priorities={"a": lambda msg, state: 11})


# -- the controller -------------------------------------------------------------------------


def test_a_command_the_automaton_refuses_is_rejected_and_the_sender_told(labmate):
    log: dict = {}
    sim = simulate(labmate, [client("a", 5, sends([(1.0, "RESET", None)], log))])
    (rej,) = of(sim, "reject")
    assert (rej["client"], rej["command"], rej["state"]) == ("a", "RESET", "IDLE")
    assert rej["reason"] == "RESET is not accepted in state IDLE"
    (msg,) = log["a"]
    assert isinstance(msg, Reject)
    assert (msg.command.name, msg.state, msg.reason) == ("RESET", "IDLE", rej["reason"])
    assert [b for b in of(sim, "broadcast") if b["sender"] == "a"] == []  # nothing executed
    assert sim.controller.executed == 0
    assert sim.contexts["a"].rejects == 1


def test_a_change_of_direction_passes_idle_and_takes_stop_time(labmate):
    timing = Timing(stop_time=0.5)
    sim = simulate(labmate, [client("a", 5, sends([(1.0, "GO-FRWD", 0), (2.0, "GO-BKWD", 0)]))],
                   timing=timing)
    states = [(s["from"], s["to"], s["cause"]) for s in of(sim, "state")]
    assert states == [("IDLE", "FORWARD", "GO-FRWD"), ("FORWARD", "IDLE", "GO-BKWD"),
                      ("IDLE", "BACKWARD", "GO-BKWD")]
    stopped, backward = of(sim, "state")[1:]
    assert stopped["t"] == pytest.approx(2.0 + SELECT_DELAY + T.message_latency)
    assert backward["t"] - stopped["t"] == pytest.approx(timing.stop_time)
    speeds = [(m["t"], m["v"]) for m in of(sim, "motion")]
    assert (pytest.approx(stopped["t"]), 0.0) in speeds  # at rest while stopping
    assert (pytest.approx(backward["t"]), -timing.v_r) in speeds


def test_repeating_the_motion_command_keeps_the_state(labmate):
    sim = simulate(labmate, [client("a", 5, sends([(1.0, "GO-FRWD", 0), (1.5, "GO-FRWD", 0)]))])
    assert [(s["from"], s["to"]) for s in of(sim, "state")] == [("IDLE", "FORWARD")]
    assert sim.controller.executed == 2


def test_an_emergency_goes_to_fault_and_only_reset_leaves_it(labmate):
    box = World("box", shapely.box(0.0, 0.0, 4.0, 4.0))
    fates: list[tuple[str, str, str]] = []
    others = [c for c in labmate.commands if c != "RESET"]

    def crasher(ctx):
        yield ctx.env.timeout(0.5)
        ctx.send("GO-FRWD", 0)
        while ctx.state != "FAULT":
            yield ctx.next_broadcast()
        for name in [*others, "RESET"]:
            fate = yield from ctx.outcome(ctx.send(name))
            fates.append((name, fate, ctx.state))

    sim = simulate(labmate, [client("crasher", 5, crasher)], world=box, start=Pose(2, 2, 0),
                   until=15.0)
    (hit,) = of(sim, "collision")
    (em,) = of(sim, "emergency")
    assert hit["side"] == "front"
    assert hit["x"] == pytest.approx(4.0 - 0.762 / 2, abs=1e-6)  # front face on the wall
    assert (em["t"], em["source"], em["command"]) == (hit["t"], "front-bumper", "STOP")
    into_fault = [s for s in of(sim, "state") if s["to"] == "FAULT"]
    assert [(s["from"], s["cause"], s["t"]) for s in into_fault] == [("FORWARD", "BUMP",
                                                                       hit["t"])]
    fate = {name: f for name, f, _ in fates}
    assert len(fates) == len(others) + 1
    assert all(state == "FAULT" for name, _, state in fates if name != "RESET")
    assert fates[-1] == ("RESET", "executed", "IDLE")
    for name in ("GO-FRWD", "GO-BKWD", "TURN-LEFT", "TURN-RIGHT", "STOP"):
        assert fate[name] == "refused"
    assert fate["GET-POSITION"] == fate["READ-SONAR"] == "executed"  # queries are answered
    leaving = [s for s in of(sim, "state") if s["from"] == "FAULT"]
    assert [(s["to"], s["cause"]) for s in leaving] == [("IDLE", "RESET")]


def test_the_simulation_error_carries_the_failure_time(labmate):
    def boom(ctx):
        yield ctx.env.timeout(1.25)
        raise RuntimeError("boom")

    with pytest.raises(SimulationError, match=r"client 'b' raised RuntimeError: boom \(.*"
                                              r"test_runtime\.py:\d+\)"):
        simulate(labmate, [client("b", 5, boom)])


def test_the_simulation_error_t_is_the_time_of_the_failure(labmate):
    def boom(ctx):
        yield ctx.env.timeout(1.25)
        raise RuntimeError("boom")

    with pytest.raises(SimulationError) as info:
        simulate(labmate, [client("b", 5, boom)])
    assert info.value.t == pytest.approx(1.25)


# -- queries ----------------------------------------------------------------------------------


def test_get_position_through_ask_returns_the_pose(labmate):
    answers = []

    def asker(ctx):
        yield ctx.env.timeout(0.5)
        answers.append((yield from ctx.ask("GET-POSITION")))
        ctx.send("GO-FRWD", 0)
        yield ctx.env.timeout(2.0)
        answers.append((yield from ctx.ask("GET-POSITION")))

    sim = simulate(labmate, [client("asker", 5, asker)], start=Pose(10.0, 10.0, math.pi / 2))
    first, second = answers
    assert isinstance(first, Position)
    assert isinstance(second, Position)
    assert first.as_tuple() == pytest.approx((10.0, 10.0, math.pi / 2))
    # the pose is read when the controller executes the query, one latency after selection
    assert first.t == pytest.approx(0.5 + SELECT_DELAY + T.message_latency)
    assert second.x == pytest.approx(10.0, abs=1e-9)  # heading north: x stays
    moving = [m for m in of(sim, "motion") if m["v"] > 0]
    started = moving[0]["t"]
    assert second.y == pytest.approx(10.0 + T.v_r * (second.t - started), abs=1e-9)
    assert sim.contexts["asker"].position == second


def test_ask_returns_none_when_the_query_is_cleared(labmate):
    answers = []

    def asker(ctx):
        yield ctx.env.timeout(1.0)
        answers.append((yield from ctx.ask("GET-POSITION")))

    simulate(labmate, [client("asker", 9, asker),
                       client("boss", 1, sends([(1.0, "STOP", None)]))])
    assert answers == [None]


def test_a_slow_sonar_cycle_still_gets_the_poses_of_its_firings(labmate):
    timing = Timing(v_s=100.0, n_groups=12)  # 12 firings of 2 * 10.7 / 100 s: 2.568 s a scan

    def stopper(ctx):
        while True:
            yield ctx.env.timeout(0.5)
            ctx.send("STOP")  # a new (resting) segment every half second

    sim = simulate(labmate, [client("stopper", 5, stopper)], timing=timing, until=10.0)
    assert sim.bus.scans == 3


def test_sonar_noise_is_seeded_and_changes_readings(labmate):
    from des_robot.geometry import Dropout, ProportionalGaussian

    world = load_world("hallway", ROOT / "sim" / "worlds")

    def run(noise, seed):
        sim = Simulation(labmate, world, world.pose("start"), [], seed=seed, noise=noise)
        sim.run(5.0)
        return [r["ranges"] for r in sim.trace.of("scan")]

    clean = run((), 0)
    noisy = run((ProportionalGaussian(0.05), Dropout(0.2)), 0)
    assert len(clean) == len(noisy) == 20
    assert noisy != clean
    assert noisy == run((ProportionalGaussian(0.05), Dropout(0.2)), 0)
    assert noisy != run((ProportionalGaussian(0.05), Dropout(0.2)), 1)
    # dropouts read the maximum range
    assert any(10.7 in scan for scan in noisy)
    assert not any(10.7 in scan for scan in clean)
    with pytest.raises(TypeError, match="has no apply"):
        Simulation(labmate, world, world.pose("start"), [], noise=[object()])


def test_outcome_sees_its_broadcast_when_two_arrive_at_the_same_instant(labmate):
    from des_robot.core.commands import Command

    fates = []

    def waiter(ctx):
        msg = ctx.send("GET-POSITION")  # selected and broadcast at ~0.03 s
        fates.append((yield from ctx.outcome(msg, timeout=1.0)))

    def crowd(ctx):
        # at the very instant of the waiter's own broadcast, a second one lands in its inbox
        yield ctx.env.timeout(0.0)
        target = sim_box["sim"].contexts["waiter"]
        original = target.deliver

        def deliver_twice(message):
            if isinstance(message, Broadcast) and message.sender == "waiter":
                original(Broadcast(Command("DONE"), "robot", "IDLE", ctx.env.now))
            original(message)

        target.deliver = deliver_twice
        sim_box["sim"].server.inboxes["waiter"].sink = deliver_twice

    sim_box: dict = {}
    sim = Simulation(labmate, ROOM, CENTRE, [client("waiter", 5, waiter),
                                            client("crowd", 6, crowd)], record_scans=False)
    sim_box["sim"] = sim
    sim.run(2.0)
    assert fates == ["executed"]


def test_timing_refuses_booleans_for_numbers():
    with pytest.raises(ValueError, match=r"\['processors'\]"):
        Timing(processors=True)


def test_a_nondeterministic_automaton_cannot_drive_the_robot(labmate):
    from dataclasses import replace

    from des_robot import Automaton

    aut = labmate.automaton
    twice = Automaton("twice", states={n: {"initial": s.initial, "marked": s.marked,
                                           "fault": s.fault} for n, s in aut.states.items()},
                      events=list(aut.events.values()),
                      transitions=[*aut.transitions(), ("IDLE", "GO-FRWD", "LEFT")],
                      rules_off=["nondeterminism"])
    with pytest.raises(ValueError, match="cannot drive a robot: Nondeterministic"):
        Simulation(replace(labmate, automaton=twice), ROOM, CENTRE, [])


@pytest.mark.parametrize("stale", ["keep", "clear"])
def test_commands_arriving_during_a_decision_are_kept_or_cleared(labmate, stale):
    # "first" reaches the server at 0.005 s and opens a window that closes at 0.025 s; "late"
    # reaches it at 0.029 s, while that decision is under way (it is broadcast at 0.037 s)
    log: dict = {}
    sim = simulate(labmate, [client("first", 5, sends([(0.0, "GET-POSITION", None)])),
                             client("late", 5, sends([(0.024, "READ-SONAR", None)], log))],
                   until=1.0, stale=stale)
    selected = [(r["client"], r["command"]) for r in of(sim, "select")]
    if stale == "keep":
        assert selected == [("first", "GET-POSITION"), ("late", "READ-SONAR")]
        assert of(sim, "notice") == []
    else:
        assert selected == [("first", "GET-POSITION")]
        assert [(r["client"], r["command"]) for r in of(sim, "notice")] == [
            ("late", "GET-POSITION")]
        assert sim.server.cleared_stale == 1


def test_an_unknown_stale_policy_is_refused(labmate):
    with pytest.raises(ValueError, match=r"stale 'drop' must be one of \['keep', 'clear'\]"):
        simulate(labmate, [], stale="drop")
