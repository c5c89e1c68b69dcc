"""The server: its timeline, the selection in a window, the notices to the losers, ties,
dynamic priorities and the commands arriving during a decision."""

from __future__ import annotations

import pytest
from helpers import SELECT_DELAY, T, client, of, sends, simulate

from des_robot.runtime import Broadcast, Notice, Position
from des_robot.trace.summary import server_log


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


# -- a running motion's priority is held (hold="motion") ---------------------------------------
#
# "avoid" (priority 1) starts a 90-degree turn at 0.1 s: it runs for 2 s (45 deg/s). "nav"
# (priority 9) sends GO-FRWD 0 at 1.0 s, while the turn runs.

def _turn_then_go(labmate, hold, *, nav_priority=9, nav_command=("GO-FRWD", 0)):
    log: dict = {}
    sim = simulate(labmate, [client("avoid", 1, sends([(0.1, "TURN-LEFT", 90)])),
                             client("nav", nav_priority,
                                    sends([(1.0, *nav_command)], log))],
                   until=4.0, hold=hold)
    return sim, log


def test_a_lower_priority_command_is_held_off_while_a_higher_one_runs(labmate):
    sim, log = _turn_then_go(labmate, "motion")
    (held,) = of(sim, "held")
    assert (held["client"], held["priority"], held["command"]) == ("avoid", 1, "TURN-LEFT")
    assert held["losers"] == [{"client": "nav", "priority": 9, "command": "GO-FRWD",
                               "arg": 0.0}]
    (notice,) = of(sim, "notice")
    assert (notice["client"], notice["command"]) == ("nav", "TURN-LEFT")
    (msg,) = log["nav"]
    assert isinstance(msg, Notice)
    assert msg.executed.sender.name == "avoid"
    # the turn ran to its end: DONE after 90 degrees, and the GO-FRWD never reached the robot
    causes = [(r["to"], r["cause"]) for r in of(sim, "state")]
    assert causes == [("LEFT", "TURN-LEFT"), ("IDLE", "DONE")]
    assert sim.driver.get_position().heading == pytest.approx(1.5707963, abs=1e-6)
    assert sim.server.held_off == 1
    assert "(running) TURN-LEFT 90" in server_log(sim.trace.records)


def test_without_the_hold_a_later_lower_priority_command_cuts_the_turn_short(labmate):
    sim, _ = _turn_then_go(labmate, "none")
    assert of(sim, "held") == []
    causes = [(r["to"], r["cause"]) for r in of(sim, "state")]
    assert causes == [("LEFT", "TURN-LEFT"), ("IDLE", "GO-FRWD"), ("FORWARD", "GO-FRWD")]
    assert sim.driver.get_position().heading < 1.0  # stopped about half way


def test_equal_priorities_and_queries_pass_the_hold(labmate):
    sim, _ = _turn_then_go(labmate, "motion", nav_priority=1)  # same priority: it replaces
    assert of(sim, "held") == []
    assert ("FORWARD", "GO-FRWD") in [(r["to"], r["cause"]) for r in of(sim, "state")]
    sim, _log = _turn_then_go(labmate, "motion", nav_command=("GET-POSITION", None))
    assert of(sim, "held") == []
    assert isinstance(sim.contexts["nav"].position, Position)  # answered during the turn
    assert [r["cause"] for r in of(sim, "state")] == ["TURN-LEFT", "DONE"]


def test_the_hold_ends_with_the_motion(labmate):
    # the turn ends at about 2.1 s; a GO-FRWD at 2.5 s is executed
    sim = simulate(labmate, [client("avoid", 1, sends([(0.1, "TURN-LEFT", 90)])),
                             client("nav", 9, sends([(2.5, "GO-FRWD", 0)]))], until=3.0)
    assert of(sim, "held") == []
    assert sim.controller.state == "FORWARD"
    assert sim.server.held() is not None
    assert sim.server.held()[1] == 9


def test_an_unknown_hold_policy_is_refused(labmate):
    with pytest.raises(ValueError,
                       match=r"hold 'lock' must be one of \['motion', 'reaction', 'none'\]"):
        simulate(labmate, [], hold="lock")


def test_the_reaction_hold_protects_only_a_commanding_sensors_motion(labmate):
    from des_robot.core.sensors import ClientKind, ClientSpec
    from des_robot.runtime import ClientDef

    sim, _ = _turn_then_go(labmate, "reaction")  # "avoid" is a general controller here
    assert of(sim, "held") == []
    sensor = ClientDef(ClientSpec("avoid", ClientKind.COMMANDING_SENSOR, 1),
                       sends([(0.1, "TURN-LEFT", 90)]))
    sim = simulate(labmate, [sensor, client("nav", 9, sends([(1.0, "GO-FRWD", 0)]))],
                   until=4.0, hold="reaction")
    assert [r["client"] for r in of(sim, "held")] == ["avoid"]
    assert [r["cause"] for r in of(sim, "state")] == ["TURN-LEFT", "DONE"]
