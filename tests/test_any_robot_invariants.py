"""Safety invariants on any robot: every trace is a string of the model's own automaton.

Random robots (shape, drive, start and stop delays, speed levels, whether the drive must
stop before a change of motion, bumpers on any side or arc, a touch event or none, whether
the automaton routes a change of motion through rest) run random command streams among
random obstacles; ``monitor`` then reads each trace against the robot's automaton, and an
uncontrollable event is never delayed or lost: every contact on a bumper steps the bumper
event at its instant, every other one the touch event (if declared), and none ends the
motion as if it had run out.

Before the controller re-checked the state after its delays, a command selected just before a
bump ran after the drive's start delay into the target computed before the bump, leaving the
e-stop without its acknowledge command (issue 21, finding 1); robots with no start delay, as
the LABMATE, never showed it.
"""

from __future__ import annotations

import math

import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import event as note_event
from hypothesis import strategies as st

from des_robot import (
    Automaton,
    Body,
    Bumpers,
    CommandSet,
    Drive,
    Event,
    Model,
    Robot,
    SonarRing,
)
from des_robot.analysis.supervisory.supervisor import monitor, trace_events
from des_robot.core.commands import Arg, CommandSpec
from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.geometry import Obstacle, Pose, World
from des_robot.runtime import ClientDef, RunOptions, Simulation

MOTIONS = {"AHEAD": ("MOVING-F", "forward"), "BACK": ("MOVING-B", "backward"),
           "SPIN-L": ("SPINNING-L", "turn-left"), "SPIN-R": ("SPINNING-R", "turn-right")}
"""Motion commands, the state each leads to and its drive action (no LABMATE name)."""

COMMANDS = CommandSet([
    CommandSpec("AHEAD", Arg("d", "m", minimum=0, default=0)),
    CommandSpec("BACK", Arg("d", "m", minimum=0, default=0)),
    CommandSpec("SPIN-L", Arg("a", "deg", minimum=0, strict=True, default=30)),
    CommandSpec("SPIN-R", Arg("a", "deg", minimum=0, strict=True, default=30)),
    CommandSpec("HALT"), CommandSpec("ACK"), CommandSpec("WHERE"),
])


def automaton(through_rest: bool) -> Automaton:
    """REST, a state per motion, ESTOP (left only by ACK); changes of motion through REST or not."""
    tr = [("REST", "HALT", "REST"), ("ESTOP", "ACK", "REST"), ("BLOCKED", "HALT", "REST")]
    states = ["REST", *(s for s, _ in MOTIONS.values()), "ESTOP", "BLOCKED"]
    tr += [(s, "WHERE", s) for s in states]
    for cmd, (state, _) in MOTIONS.items():
        tr += [("REST", cmd, state), (state, cmd, state), (state, "HALT", "REST"),
               (state, "FIN", "REST"), (state, "HIT", "ESTOP"), (state, "TOUCHED", "BLOCKED")]
        for other, (other_state, _) in MOTIONS.items():
            if other != cmd:
                tr.append((state, other, "REST" if through_rest else other_state))
    return Automaton("agv", states={"REST": {"initial": True, "marked": True},
                                    **{s: {} for s, _ in MOTIONS.values()},
                                    "ESTOP": {"fault": True}, "BLOCKED": {"fault": True}},
                     events=[*COMMANDS.events(), Event("FIN", controllable=False),
                             Event("HIT", controllable=False),
                             Event("TOUCHED", controllable=False)],
                     transitions=tr)


@st.composite
def robots(draw: st.DrawFn) -> Model:
    length = draw(st.floats(0.3, 1.0))
    width = draw(st.floats(0.25, 0.8))
    kind = draw(st.sampled_from(["synchro", "differential"]))
    speed = draw(st.floats(0.2, 0.8))
    track = width * 0.9
    turn = draw(st.floats(0.3, 1.5))
    if kind == "differential":
        turn = min(turn, 2 * speed / track)
    slow = draw(st.booleans())
    drive = Drive(kind, speed=speed, turn_rate=turn, stop_time=draw(st.floats(0.0, 0.5)),
                  start_time=draw(st.floats(0.0, 0.4)),
                  track=track if kind == "differential" else None,
                  speeds={"slow": speed / 3} if slow else {},
                  turn_rates={"slow": turn / 3} if slow else {},
                  stop_before_change=draw(st.booleans()))
    sides = tuple(draw(st.lists(st.sampled_from(["front", "back", "left", "right"]),
                                unique=True, max_size=3)))
    arcs = {} if not draw(st.booleans()) else {
        "arc": (draw(st.floats(-math.pi, math.pi)), draw(st.floats(-math.pi, math.pi)))}
    if "arc" in arcs and abs(arcs["arc"][0] - arcs["arc"][1]) < 1e-3:
        arcs = {}
    ring = SonarRing(n=draw(st.integers(4, 12)), mount_radius=min(length, width) / 2,
                     y_min=0.1, y_max=4.0)
    bindings = {c: action for c, (_, action) in MOTIONS.items()}
    if slow:  # some motions at the drive's slow level
        bindings.update({c: f"{a}@slow" for c, (_, a) in MOTIONS.items() if draw(st.booleans())})
    bindings.update({"HALT": "stop", "ACK": "reset", "WHERE": "get-position"})
    robot = Robot("agv", body=Body.rectangle(length, width), drive=drive, sonar=ring,
                  bumpers=Bumpers(sides=sides, arcs=arcs, event="HIT"), bindings=bindings,
                  done_event="FIN", touch_event=draw(st.sampled_from([None, "TOUCHED"])))
    return Model("agv", automaton=automaton(draw(st.booleans())), commands=COMMANDS,
                 robot=robot)


commands = st.lists(st.tuples(st.floats(0.0, 6.0), st.sampled_from(
    ["AHEAD", "AHEAD", "BACK", "SPIN-L", "SPIN-R", "HALT", "ACK", "WHERE"]),
    st.floats(0.3, 3.0)), min_size=5, max_size=40)
"""(time, command, amount) streams: distances in metres, angles scaled to degrees."""


def sender(plan: list[tuple[float, str, float]]):
    def process(ctx):
        for t, cmd, amount in sorted(plan):
            if t > ctx.env.now:
                yield ctx.env.timeout(t - ctx.env.now)
            arg = None
            if cmd in ("AHEAD", "BACK"):
                arg = amount
            elif cmd in ("SPIN-L", "SPIN-R"):
                arg = amount * 60.0
            ctx.send(cmd, arg)
        yield ctx.env.timeout(1e6)
    return process


def world(obstacles: list[tuple[float, float, float]]) -> World:
    """A 3.6 m x 3.6 m room, its centre free, with square obstacles around it: the robot
    meets a wall or an obstacle within a second or two of driving."""
    obs = []
    for k, (angle, dist, size) in enumerate(obstacles):
        x, y = 1.8 + dist * math.cos(angle), 1.8 + dist * math.sin(angle)
        obs.append(Obstacle(f"o{k}", shapely.box(x - size, y - size, x + size, y + size)))
    return World("room", shapely.box(0.0, 0.0, 3.6, 3.6), obs)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(model=robots(), plans=st.lists(commands, min_size=1, max_size=3),
       obstacles=st.lists(st.tuples(st.floats(0, 2 * math.pi), st.floats(1.0, 1.4),
                                    st.floats(0.05, 0.2)), max_size=4),
       heading=st.floats(-math.pi, math.pi), seed=st.integers(0, 1000))
def test_every_trace_of_any_robot_is_a_string_of_its_automaton(model, plans, obstacles,
                                                               heading, seed):
    clients = [ClientDef(ClientSpec(f"c{i}", ClientKind.GENERAL_CONTROLLER, 1 + i % 10),
                         sender(plan)) for i, plan in enumerate(plans)]
    sim = Simulation(model, world(obstacles), Pose(1.8, 1.8, heading), clients, seed=seed,
                     options=RunOptions(record_scans=False, stuck=None))
    sim.run(10.0)
    records = sim.trace.records
    aut = model.automaton
    events = [e for _, _, e in trace_events(records, aut.events)]
    assert monitor(aut, events) is None
    # every state record is a step of the automaton, chained from the initial state
    state = aut.initial
    for r in records:
        if r["kind"] == "state":
            assert r["from"] == state
            assert aut.next_state(state, r["cause"]) == r["to"]
            state = r["to"]
    # an uncontrollable event is never delayed or lost: a bumper contact steps HIT at its
    # instant, a touch where no bumper is steps the touch event (if declared), never FIN
    robot = model.robot
    touches = [r for r in records if r["kind"] == "collision"]
    # what the examples exercised (pytest --hypothesis-show-statistics): about 30 % touch,
    # 5 % refuse a command whose source state a touch took away
    note_event("touches: " + ("none" if not touches else "on a bumper" if any(
        r["bumper"] for r in touches) else "none on a bumper"))
    note_event(f"refused: {any(r['kind'] == 'refused' for r in records)}")
    for i, r in enumerate(records):
        if r["kind"] != "collision":
            continue
        assert r["bumper"] == robot.bumpers.hit(r["side"], r["bearing"])
        event = "HIT" if r["bumper"] is not None else robot.touch_event
        same = [x for x in records[i:] if x["t"] == r["t"] and x["kind"] == "state"]
        assert not [x for x in same if x["cause"] == "FIN"], f"a touch at t={r['t']} ended " \
            "the motion as if it had run out"
        before_state = _state_at(records[:i], aut.initial)
        if event is not None and aut.next_state(before_state, event) is not None:
            assert [x for x in same if x["cause"] == event], \
                f"the touch at t={r['t']} stepped no {event}"


def _state_at(records: list[dict], initial: str) -> str:
    state = initial
    for r in records:
        if r["kind"] == "state":
            state = r["to"]
    return state


def test_a_command_selected_just_before_a_bump_does_not_leave_the_estop():
    """The finding itself: a turn selected while the robot drives into an obstacle."""
    robot = Robot("agv", body=Body.rectangle(0.6, 0.4),
                  drive=Drive("synchro", speed=0.5, turn_rate=1.0, start_time=0.3),
                  sonar=SonarRing(n=8, mount_radius=0.2, y_min=0.1, y_max=4.0),
                  bumpers=Bumpers(sides=("front",), event="HIT"),
                  bindings={**{c: a for c, (_, a) in MOTIONS.items()}, "HALT": "stop",
                            "ACK": "reset", "WHERE": "get-position"}, done_event="FIN")
    model = Model("agv", automaton=automaton(through_rest=False), commands=COMMANDS,
                  robot=robot)
    wall = World("room", shapely.box(0.0, 0.0, 6.0, 6.0),
                 [Obstacle("rack", shapely.box(3.8, 2.0, 4.2, 4.0))])
    plan = [(0.0, "AHEAD", 2.0), (1.2, "SPIN-R", 1.5)]
    sim = Simulation(model, wall, Pose(3.0, 3.0, 0.0),
                     [ClientDef(ClientSpec("c", ClientKind.GENERAL_CONTROLLER, 5),
                                sender(plan))], options=RunOptions(record_scans=False))
    sim.run(4.0)
    records = sim.trace.records
    states = [(r["from"], r["to"], r["cause"]) for r in records if r["kind"] == "state"]
    assert ("MOVING-F", "ESTOP", "HIT") in states
    assert not [s for s in states if s[0] == "ESTOP" and s[2] != "ACK"], states
    (refused,) = [r for r in records if r["kind"] == "refused"]
    assert refused["command"] == "SPIN-R"
    assert refused["accepted_in"] == "MOVING-F"
    assert refused["state"] == "ESTOP"
    events = [e for _, _, e in trace_events(records, model.automaton.events)]
    assert monitor(model.automaton, events) is None


def test_a_command_that_keeps_the_state_counts_before_a_bump_during_its_broadcasts_latency():
    """Found by the property test: a second AHEAD (a self-loop: no ``state`` record) executed
    after the start delay, then the front bumper 1.5 ms later, before the broadcast of the
    AHEAD came back from the server: read at its broadcast, the AHEAD seemed to leave ESTOP.
    The broadcast now says ``late`` (the steps between the command and it) and the monitor
    puts the command before them."""
    robot = Robot("agv", body=Body.rectangle(0.3984375, 0.5),
                  drive=Drive("synchro", speed=0.671875, turn_rate=1.0, start_time=0.1875),
                  sonar=SonarRing(n=4, mount_radius=0.19921875, y_min=0.1, y_max=4.0),
                  bumpers=Bumpers(sides=("front",), event="HIT"),
                  bindings={**{c: a for c, (_, a) in MOTIONS.items()}, "HALT": "stop",
                            "ACK": "reset", "WHERE": "get-position"}, done_event="FIN")
    model = Model("agv", automaton=automaton(through_rest=False), commands=COMMANDS,
                  robot=robot)
    plan = [(0.0, "AHEAD", 0.30078125), (0.0, "AHEAD", 0.30078125), (1.0, "AHEAD", 0.30078125),
            (2.375, "AHEAD", 1.0), (2.5, "AHEAD", 1.0)]
    sim = Simulation(model, world([(0.0, 1.0, 0.05078125)]), Pose(1.8, 1.8, 0.0),
                     [ClientDef(ClientSpec("c0", ClientKind.GENERAL_CONTROLLER, 1),
                                sender(plan))], seed=0,
                     options=RunOptions(record_scans=False, stuck=None))
    sim.run(10.0)
    records = sim.trace.records
    (late,) = [r for r in records if r["kind"] == "broadcast" and "late" in r]
    (hit,) = [r for r in records if r["kind"] == "state" and r["cause"] == "HIT"]
    assert (late["command"], late["late"], late["state"]) == ("AHEAD", 1, "ESTOP")
    assert late["t"] > hit["t"]  # the broadcast came after the bump ...
    events = [e for _, _, e in trace_events(records, model.automaton.events)]
    assert events[-2:] == ["AHEAD", "HIT"]  # ... but the command was before it
    assert monitor(model.automaton, events) is None


def test_a_touch_a_hair_outside_an_arc_is_recorded_as_the_bumper_its_record_reads():
    """Found by the property test: a head-on touch at bearing -1e-17 (an arc starting at 0)
    pressed no bumper, but its record, rounded to 9 decimals, says bearing 0.0, which the arc
    holds; the bumper is now found from the bearing as recorded."""
    from des_robot.geometry.contact import Touch

    robot = Robot("agv", body=Body.rectangle(1.0, 0.5),
                  drive=Drive("synchro", speed=0.5, turn_rate=1.0),
                  sonar=SonarRing(n=4, mount_radius=0.25, y_min=0.1, y_max=4.0),
                  bumpers=Bumpers(sides=(), arcs={"arc": (0.0, 1.0)}, event="HIT"),
                  bindings={**{c: a for c, (_, a) in MOTIONS.items()}, "HALT": "stop",
                            "ACK": "reset", "WHERE": "get-position"}, done_event="FIN")
    model = Model("agv", automaton=automaton(through_rest=False), commands=COMMANDS,
                  robot=robot)
    sim = Simulation(model, world([]), Pose(1.8, 1.8, 0.0), [],
                     options=RunOptions(record_scans=False))
    for bearing, pressed in ((-1e-17, "arc"), (-4e-10, "arc"), (-1e-6, None), (0.5, "arc")):
        sim.arbiter.contact(Touch("front", bearing), Pose(1.8, 1.8, 0.0))
        (record,) = [r for r in sim.trace.records if r["kind"] == "collision"][-1:]
        assert record["bumper"] == pressed
        assert robot.bumpers.hit(record["side"], record["bearing"]) == record["bumper"]
