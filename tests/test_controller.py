"""The controller: the automaton's enforcement, changes of direction, emergencies and FAULT."""

from __future__ import annotations

import pytest
import shapely
from helpers import CENTRE, ROOM, SELECT_DELAY, T, client, of, sends, simulate

from des_robot.geometry import Pose, World
from des_robot.runtime import Reject, Simulation, Timing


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
