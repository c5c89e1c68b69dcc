"""Contacts by footprint: where the body touches, which bumper that is, and what it steps.

Issue 21, finding 2: the simulator called a world contact "back" only when the robot drove
backwards, else "front", so a rear corner swinging into a wall while the robot turned in
place fired the *front* bumper; and a touch where the robot has no bumper stepped ``DONE``,
as if the motion had run out. Now the touch is found on the footprint itself (its side and
its bearing in the body frame, the rule the fleet's robot-robot contacts use too), it
presses the bumper declared there (a side or an arc) or none, and a touch on no bumper
steps the robot's own ``touch_event`` (never ``DONE``).
"""

from __future__ import annotations

import math

import pytest
import shapely

from des_robot import Automaton, Body, Bumpers, CommandSet, Drive, Event, Model, Robot, SonarRing
from des_robot.analysis.supervisory.supervisor import monitor, trace_events
from des_robot.core.commands import Arg, CommandSpec
from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.errors import DeclarationError
from des_robot.experiments.build import build_simulation
from des_robot.experiments.recipes import custom
from des_robot.experiments.resolve import resolved_run
from des_robot.geometry import Obstacle, Pose, World, footprint
from des_robot.geometry.contact import Touch, touch_at, world_touch
from des_robot.runtime import ClientDef, RunOptions, Simulation
from des_robot.runtime.fleet import Fleet
from des_robot.trace.records import RobotTrace, Trace

BODY = Body.rectangle(0.8, 0.5)
"""The AGV's outline: 0.8 m along the heading, 0.5 m across."""
REAR_LEFT = math.atan2(0.25, -0.4)
"""The bearing of its rear-left corner (about 148 degrees)."""

COMMANDS = CommandSet([
    CommandSpec("AHEAD", Arg("d", "m", minimum=0, default=0)),
    CommandSpec("SPIN-L", Arg("a", "deg", minimum=0, strict=True, default=30)),
    CommandSpec("SPIN-R", Arg("a", "deg", minimum=0, strict=True, default=30)),
    CommandSpec("HALT"), CommandSpec("ACK"),
])
MOTIONS = {"AHEAD": "MOVING", "SPIN-L": "SPINNING-L", "SPIN-R": "SPINNING-R"}


def automaton(*, controllable_touch: bool = False) -> Automaton:
    """REST, a state per motion, ESTOP (a bumper) and BLOCKED (a touch), both left by ACK."""
    tr = [("REST", "HALT", "REST"), ("ESTOP", "ACK", "REST"), ("BLOCKED", "ACK", "REST")]
    for cmd, state in MOTIONS.items():
        tr += [("REST", cmd, state), (state, cmd, state), (state, "HALT", "REST"),
               (state, "FIN", "REST"), (state, "HIT", "ESTOP"), (state, "TOUCHED", "BLOCKED")]
        tr += [(state, other, MOTIONS[other]) for other in MOTIONS if other != cmd]
    return Automaton("agv", states={"REST": {"initial": True, "marked": True},
                                    **{s: {} for s in MOTIONS.values()},
                                    "ESTOP": {"fault": True}, "BLOCKED": {}},
                     events=[*COMMANDS.events(), Event("FIN", controllable=False),
                             Event("HIT", controllable=False),
                             Event("TOUCHED", controllable=controllable_touch)],
                     transitions=tr)


def agv(bumpers: Bumpers, touch_event: str | None = "TOUCHED", **aut) -> Model:
    robot = Robot("agv", body=BODY, drive=Drive("synchro", speed=0.5, turn_rate=1.0),
                  sonar=SonarRing(n=8, mount_radius=0.2, y_min=0.1, y_max=4.0),
                  bumpers=bumpers, touch_event=touch_event, done_event="FIN",
                  bindings={"AHEAD": "forward", "SPIN-L": "turn-left", "SPIN-R": "turn-right",
                            "HALT": "stop", "ACK": "reset"})
    return Model("agv", automaton=automaton(**aut), commands=COMMANDS, robot=robot)


ROOM = World("room", shapely.box(0.0, 0.0, 4.0, 4.0))
NEAR_WEST = Pose(0.45, 2.0, 0.0)
"""The rear face 5 cm from the west wall: turning in place swings a rear corner into it."""
POST = World("room", shapely.box(0.0, 0.0, 4.0, 4.0),
             [Obstacle("post", shapely.box(1.98, 2.28, 2.02, 2.32))])
BESIDE_POST = Pose(2.0, 2.0, 0.0)
"""A post 3 cm off the left face: turning left sweeps the left face (not a corner) into it."""


def sender(*plan: tuple[float, str, float | None]):
    def process(ctx):
        for t, cmd, arg in plan:
            if t > ctx.env.now:
                yield ctx.env.timeout(t - ctx.env.now)
            ctx.send(cmd, arg)
        yield ctx.env.timeout(1e6)
    return process


def run(model: Model, world: World, start: Pose, *clients: tuple[str, int, object],
        until: float = 6.0) -> list[dict]:
    defs = [ClientDef(ClientSpec(name, ClientKind.GENERAL_CONTROLLER, prio), proc)
            for name, prio, proc in clients]
    sim = Simulation(model, world, start, defs, options=RunOptions(record_scans=False,
                                                                   stuck=None))
    sim.run(until)
    records = sim.trace.records
    events = [e for _, _, e in trace_events(records, model.automaton.events)]
    assert monitor(model.automaton, events) is None  # every trace a string of the automaton
    return records


def of(records: list[dict], kind: str) -> list[dict]:
    return [r for r in records if r["kind"] == kind]


def states(records: list[dict]) -> list[tuple[str, str, str]]:
    return [(r["from"], r["to"], r["cause"]) for r in of(records, "state")]


# -- the world ----------------------------------------------------------------------------


def test_a_rear_corner_swinging_into_a_wall_fires_the_back_bumper():
    records = run(agv(Bumpers(sides=("front", "back"), event="HIT")), ROOM, NEAR_WEST,
                  ("c", 5, sender((0.0, "SPIN-L", 90.0))))
    (hit,) = of(records, "collision")
    # turning in place: the drive's speed is 0, which the old rule called "front"
    (spin,) = [m for m in of(records, "motion") if m["w"] > 0]
    assert spin["v"] == 0.0
    assert (hit["side"], hit["bumper"]) == ("back", "back")
    assert hit["bearing"] == pytest.approx(REAR_LEFT, abs=1e-3)
    (em,) = of(records, "emergency")
    assert (em["t"], em["source"]) == (hit["t"], "back-bumper")
    assert ("SPINNING-L", "ESTOP", "HIT") in states(records)
    assert not [s for s in states(records) if s[2] in ("FIN", "TOUCHED")]


def test_a_side_touch_with_only_a_front_bumper_steps_the_touch_event_never_done():
    records = run(agv(Bumpers(sides=("front",), event="HIT")), POST, BESIDE_POST,
                  ("c", 5, sender((0.0, "SPIN-L", 90.0))))
    (hit,) = of(records, "collision")
    assert (hit["side"], hit["bumper"]) == ("left", None)
    assert 0.0 < hit["bearing"] < math.pi / 2  # the left face, ahead of the centre
    assert not of(records, "emergency")
    assert states(records) == [("REST", "SPINNING-L", "SPIN-L"),
                               ("SPINNING-L", "BLOCKED", "TOUCHED")]
    touched = [s for s in of(records, "state") if s["cause"] == "TOUCHED"]
    assert touched[0]["t"] == hit["t"]
    (told,) = [b for b in of(records, "broadcast") if b["command"] == "TOUCHED"]
    assert (told["sender"], told["state"], told["t"]) == ("robot", "BLOCKED", hit["t"])
    assert not [b for b in of(records, "broadcast") if b["command"] == "FIN"]
    last = of(records, "motion")[-1]
    assert (last["t"], last["v"], last["w"]) == (hit["t"], 0.0, 0.0)  # stopped at the touch


def test_without_a_touch_event_nothing_steps_and_the_motion_holds_nothing():
    """The automaton stays where it was; a lower-priority client's command is not held off."""
    records = run(agv(Bumpers(sides=("front",), event="HIT"), touch_event=None), POST,
                  BESIDE_POST, ("boss", 2, sender((0.0, "SPIN-L", 90.0))),
                  ("minor", 8, sender((2.5, "HALT", None))))
    (hit,) = of(records, "collision")
    assert hit["bumper"] is None
    assert hit["t"] < 2.5  # the touch came before minor's HALT
    assert not of(records, "held")
    assert states(records) == [("REST", "SPINNING-L", "SPIN-L"),
                               ("SPINNING-L", "REST", "HALT")]
    (halt,) = [s for s in of(records, "state") if s["cause"] == "HALT"]
    assert halt["t"] > 2.5


def test_the_same_minor_command_is_held_off_while_the_motion_runs():
    """The control for the test above: without the touch, the hold does clear minor's HALT."""
    records = run(agv(Bumpers(sides=("front",), event="HIT"), touch_event=None), ROOM,
                  BESIDE_POST, ("boss", 2, sender((0.0, "SPIN-L", 300.0))),
                  ("minor", 8, sender((2.5, "HALT", None))))
    assert not of(records, "collision")
    assert of(records, "held")
    assert ("SPINNING-L", "REST", "HALT") not in states(records)


def test_an_arc_bumper_names_itself_and_the_bearings_outside_it_touch():
    model = agv(Bumpers(sides=(), arcs={"rear-left": (math.pi / 2, math.pi)}, event="HIT"))
    records = run(model, ROOM, NEAR_WEST, ("c", 5, sender((0.0, "SPIN-L", 90.0))))
    (hit,) = of(records, "collision")
    assert (hit["side"], hit["bumper"]) == ("back", "rear-left")
    (em,) = of(records, "emergency")
    assert em["source"] == "rear-left-bumper"
    assert ("SPINNING-L", "ESTOP", "HIT") in states(records)
    # turning right swings the rear-right corner (bearing about -148 degrees) into the wall
    records = run(model, ROOM, NEAR_WEST, ("c", 5, sender((0.0, "SPIN-R", 90.0))))
    (hit,) = of(records, "collision")
    assert (hit["side"], hit["bumper"]) == ("back", None)
    assert hit["bearing"] == pytest.approx(-REAR_LEFT, abs=1e-3)
    assert ("SPINNING-R", "BLOCKED", "TOUCHED") in states(records)
    assert not of(records, "emergency")


# -- the rule itself ----------------------------------------------------------------------


def test_touch_at_finds_sides_corners_faces_and_bearings():
    at = Pose(1.0, 2.0, math.pi / 2)  # heading north: its left is west
    west = shapely.LineString([(0.75, 0.0), (0.75, 4.0)])  # flat against the left face
    t = touch_at(at, BODY, west)
    assert (t.side, t.bearing) == ("left", pytest.approx(math.pi / 2))
    assert (t.x, t.y) == (pytest.approx(0.75), pytest.approx(2.0))  # the face's middle
    ahead = shapely.LineString([(0.0, 2.4), (2.0, 2.4)])
    assert touch_at(at, BODY, ahead).bearing == pytest.approx(0.0, abs=1e-9)
    # a corner counts as front or back, whichever of its two sides
    for lx, ly, side in ((0.4, 0.25, "front"), (0.4, -0.25, "front"), (-0.4, 0.25, "back"),
                         (-0.4, -0.25, "back"), (0.1, 0.25, "left"), (0.1, -0.25, "right")):
        assert BODY.side_of(lx, ly) == side
        post = shapely.Point(1.0 - 1.01 * ly, 2.0 + 1.01 * lx).buffer(0.002)
        t = touch_at(at, BODY, post)
        assert t.side == side, (lx, ly)
        assert t.bearing == pytest.approx(math.atan2(ly, lx), abs=1e-2)


def test_a_body_off_its_centre_is_sided_by_its_own_extents():
    # the turning centre 0.3 m behind the middle: a point 0.05 m ahead of the centre on the
    # left face is behind the middle of the body, and it is still the left side
    body = Body(((0.7, -0.25), (0.7, 0.25), (-0.1, 0.25), (-0.1, -0.25)))
    assert body.side_of(0.05, 0.25) == "left"
    assert body.side_of(-0.1, 0.0) == "back"
    wall = World("room", shapely.box(0.0, 0.0, 4.0, 4.0))
    t = world_touch(wall, Pose(3.3 - 1e-7, 2.0, 0.0), body)
    assert (t.side, t.bearing) == ("front", pytest.approx(0.0, abs=1e-9))


def test_bumpers_hit_sides_then_arcs_and_arcs_that_pass_behind():
    b = Bumpers(sides=("left",), arcs={"tail": (3 * math.pi / 4, -3 * math.pi / 4),
                                       "nose": (-0.3, 0.3)})
    assert b.hit("back", math.pi) == "tail"
    assert b.hit("back", -math.pi) == "tail"
    assert b.hit("back", 2.0) is None
    assert b.hit("front", 0.2) == "nose"
    assert b.hit("front", 0.4) is None
    assert b.hit("left", 1.5) == "left"
    everywhere = Bumpers(sides=(), arcs={"ring": (-math.pi, math.pi)})
    assert all(everywhere.hit("front", a / 10) == "ring" for a in range(-31, 32))
    assert Bumpers().sides == ("front", "back")  # the LABMATE's, unchanged
    assert Bumpers().arcs == {}


# -- declarations -------------------------------------------------------------------------


def test_every_bad_bumper_is_named_in_one_error():
    with pytest.raises(DeclarationError) as info:
        Bumpers(sides=("top", "front", "front"),
                arcs={"front": (0.0, 1.0), "nose": (0.0,), "wide": (-30, 30),
                      "null": (1.0, 1.0), "": (0.0, 1.0)}, event="")
    text = info.value.one_line()
    for part in ("Bumpers.sides must be among ['front', 'back', 'left', 'right'], got ['top']",
                 "Bumpers.sides names ['front'] more than once",
                 "Bumpers.arcs['front']: 'front' is a side's name",
                 "Bumpers.arcs['nose'] must be a (start, end) pair of finite bearings",
                 "Bumpers.arcs['wide']: bearings must be within [-2 pi, 2 pi] radians",
                 "degrees? use math.radians",
                 "Bumpers.arcs['null']: start and end are the same bearing",
                 "an arc's name must be a non-empty string",
                 "Bumpers.event must be an event name"):
        assert part in text, part
    with pytest.raises(DeclarationError, match=r"Bumpers\.arcs must map arc names"):
        Bumpers(arcs=[(0.0, 1.0)])
    with pytest.raises(DeclarationError, match=r"Robot\.touch_event must be an event name"):
        Robot("r", body=BODY, drive=Drive("synchro", speed=0.5, turn_rate=1.0),
              touch_event=3)


def test_the_touch_event_must_be_an_uncontrollable_event_of_the_automaton():
    with pytest.raises(DeclarationError, match=r"robot.touch_event 'BANG' is not an event of "
                                               r"the automaton; events: \["):
        agv(Bumpers(event="HIT"), touch_event="BANG")
    with pytest.raises(DeclarationError,
                       match=r"robot.touch_event 'TOUCHED' must be an uncontrollable event"):
        agv(Bumpers(event="HIT"), controllable_touch=True)
    with pytest.raises(DeclarationError,
                       match=r"robot.bumpers.event 'HALT' must be an uncontrollable event"):
        agv(Bumpers(event="HALT"))
    with pytest.raises(DeclarationError, match=r"robot.bumpers.event 'BUMP' is not an event"):
        agv(Bumpers(arcs={"nose": (-0.3, 0.3)}))  # an arc alone is a bumper too
    agv(Bumpers(sides=(), event="BUMP"))  # no bumper at all: its event is never stepped


# -- the fleet ----------------------------------------------------------------------------


def test_the_fleets_robot_robot_contacts_follow_the_same_rule():
    """A's rear-left corner swings into B's right face: A's back bumper, B's touch event."""
    model = agv(Bumpers(sides=("front", "back"), event="HIT"))
    world = World("hall", shapely.box(-5.0, -5.0, 5.0, 5.0))
    shared = Trace()
    fleet = Fleet(world, trace=shared)
    poses = {"a": Pose(0.0, 0.0, 0.0), "b": Pose(-0.7, -0.1, math.pi / 2)}
    clients = {"a": [custom("turner", sender((0.0, "SPIN-L", 90.0)), priority=5)], "b": []}
    for k, name in enumerate(poses):
        r = resolved_run(model, world, poses[name], clients[name], seed=k,
                         options=RunOptions(record_scans=False, stuck=None))
        fleet.add(name, build_simulation(r, trace=RobotTrace(name, shared), env=fleet.env))
    fleet.run(4.0)
    a, b = fleet.sims
    (hit_a,) = of(a.trace.records, "collision")
    (hit_b,) = of(b.trace.records, "collision")
    assert hit_a["t"] == hit_b["t"]
    assert (hit_a["side"], hit_a["bumper"], hit_a["other"]) == ("back", "back", "b")
    assert hit_a["bearing"] == pytest.approx(REAR_LEFT, abs=1e-3)
    assert (hit_b["side"], hit_b["bumper"], hit_b["other"]) == ("right", None, "a")
    assert ("SPINNING-L", "ESTOP", "HIT") in states(a.trace.records)
    assert of(b.trace.records, "state") == []  # B stood at rest: TOUCHED not enabled there
    # the records are touch_at's, from each pose against the other's footprint
    pa, pb = a.driver.get_position(), b.driver.get_position()
    ta = touch_at(pa, BODY, footprint(pb, BODY))
    tb = touch_at(pb, BODY, footprint(pa, BODY))
    assert isinstance(ta, Touch)
    assert (ta.side, tb.side) == (hit_a["side"], hit_b["side"])
    assert (ta.bearing, tb.bearing) == (pytest.approx(hit_a["bearing"], abs=1e-6),
                                        pytest.approx(hit_b["bearing"], abs=1e-6))
