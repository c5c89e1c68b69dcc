"""The client's context: asking for the pose, and the outcome of a command sent."""

from __future__ import annotations

import math

import pytest
from helpers import CENTRE, ROOM, SELECT_DELAY, T, client, of, sends, simulate

from des_robot.geometry import Pose
from des_robot.runtime import Broadcast, Position, Simulation
from des_robot.runtime.options import RunOptions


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
                                            client("crowd", 6, crowd)],
                     options=RunOptions(record_scans=False))
    sim_box["sim"] = sim
    sim.run(2.0)
    assert fates == ["executed"]


def test_a_client_of_your_own_reports_the_goal_and_the_run_ends(labmate):
    def arrives(ctx):
        yield ctx.env.timeout(2.0)
        ctx.report_goal()
        ctx.report_goal()  # a second report changes nothing
        yield ctx.env.timeout(100.0)

    sim = simulate(labmate, [client("arriver", 5, arrives)], until=60.0)
    (goal,) = sim.trace.of("goal")
    assert goal["t"] == pytest.approx(2.0)
    assert sim.goal_time == pytest.approx(2.0)
    assert sim.trace.records[-1]["kind"] == "end"
    assert sim.env.now < 60.0
