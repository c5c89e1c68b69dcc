"""What a real robot's declaration needs (issue 21, finding 7 in part).

Per-transducer poses (a fan on a rectangle's front face reads from its own mount point along
its own heading), speed levels a command can name (``"forward@slow"``), and the drive's own
``stop_before_change`` (the stop time taken on a direct motion-to-motion edge of the
automaton); the LABMATE's runs unchanged by either.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import shapely
from helpers import assert_one_line_error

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
from des_robot.cli import main
from des_robot.core.commands import Arg, CommandSpec
from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.errors import DeclarationError
from des_robot.geometry import Obstacle, Pose, World
from des_robot.geometry.robot import ring_for
from des_robot.geometry.sonar import cone_jit
from des_robot.runtime import ClientDef, RunOptions, Simulation

ROOT = Path(__file__).resolve().parent.parent

COMMANDS = CommandSet([
    CommandSpec("AHEAD", Arg("d", "m", minimum=0, default=0)),
    CommandSpec("CREEP", Arg("d", "m", minimum=0, default=0)),
    CommandSpec("SPIN-L", Arg("a", "deg", minimum=0, strict=True, default=30)),
    CommandSpec("EASE-L", Arg("a", "deg", minimum=0, strict=True, default=30)),
    CommandSpec("HALT"), CommandSpec("WHERE"),
])
MOTIONS = {"AHEAD": "AHEAD", "CREEP": "AHEAD", "SPIN-L": "SPINNING", "EASE-L": "SPINNING"}
"""Each motion command and the state it leads to; the automaton's motion edges are direct
(AHEAD --SPIN-L--> SPINNING), never through REST."""


def automaton() -> Automaton:
    tr = [("REST", "HALT", "REST")] + [(s, "WHERE", s) for s in ("REST", "AHEAD", "SPINNING")]
    for state in ("AHEAD", "SPINNING"):
        tr += [(state, "HALT", "REST"), (state, "FIN", "REST"), (state, "BUMP", "REST")]
        tr += [(state, cmd, target) for cmd, target in MOTIONS.items()]
    tr += [("REST", cmd, target) for cmd, target in MOTIONS.items()]
    return Automaton("agv", states={"REST": {"initial": True, "marked": True}, "AHEAD": {},
                                    "SPINNING": {}},
                     events=[*COMMANDS.events(), Event("FIN", controllable=False),
                             Event("BUMP", controllable=False)],
                     transitions=tr)


FAN = ((0.4, 0.25, 1.0), (0.4, 0.0, 0.0), (0.4, -0.25, -1.0))
"""Three transducers on the front face of a 0.8 m x 0.5 m rectangle, fanned out (the outer two
on its corners, looking 57 degrees aside)."""


def agv(*, stop_before_change: bool = False, stop_time: float = 0.5,
        sonar: SonarRing | None = None) -> Model:
    drive = Drive("differential", speed=0.5, turn_rate=1.0, track=0.45, stop_time=stop_time,
                  speeds={"slow": 0.15}, turn_rates={"slow": 0.4},
                  stop_before_change=stop_before_change)
    robot = Robot("agv", body=Body.rectangle(0.8, 0.5), drive=drive,
                  sonar=sonar or SonarRing(poses=FAN, y_min=0.1, y_max=5.0),
                  bindings={"AHEAD": "forward", "CREEP": "forward@slow",
                            "SPIN-L": "turn-left", "EASE-L": "turn-left@slow",
                            "HALT": "stop", "WHERE": "get-position"},
                  done_event="FIN")
    return Model("agv", automaton=automaton(), commands=COMMANDS, robot=robot)


ROOM = World("room", shapely.box(0.0, 0.0, 20.0, 20.0))


def sender(plan):
    def process(ctx):
        for t, cmd, arg in plan:
            yield ctx.env.timeout(t - ctx.env.now)
            ctx.send(cmd, arg)
        yield ctx.env.timeout(1e6)
    return process


START = Pose(10.0, 10.0, 0.0)


def simulate(model, plan, until, *, start=START, world=ROOM):
    client = ClientDef(ClientSpec("c", ClientKind.GENERAL_CONTROLLER, 5), sender(plan))
    sim = Simulation(model, world, start, [client],
                     options=RunOptions(record_scans=False, stuck=None))
    sim.run(until)
    return sim


def motions(sim):
    return [(r["t"], r["v"], r["w"]) for r in sim.trace.of("motion")]


# -- per-transducer poses -------------------------------------------------------------------
def test_poses_are_the_mounts_and_the_headings_the_axes():
    ring = SonarRing(poses=FAN)
    assert ring.n == 3
    assert not ring.even
    assert not ring.radial
    assert ring.mounts == FAN
    assert ring.axes == (1.0, 0.0, -1.0)
    assert ring.reach == pytest.approx(math.hypot(0.4, 0.25))
    radial = SonarRing(n=4, mount_radius=0.2)
    assert radial.radial
    assert radial.reach == 0.2


@pytest.mark.parametrize(("kwargs", "problems"), [
    ({"poses": FAN, "mount_radius": 0.3, "angles": (0.0, 1.0, 2.0)},
     ["either poses or angles", "either poses or mount_radius"]),
    ({"poses": FAN, "first_angle": 0.1, "spacing": 0.2},
     ["either poses or first_angle", "either poses or spacing"]),
    ({"poses": [(0.4, 0.0), (0.4, "a", 0.0), (0.1, 0.0, math.inf)]},
     ["poses[0] must be an (x, y, heading) triple", "poses[1] must be",
      "poses[2] must be"]),
    ({"poses": FAN, "n": 4}, ["SonarRing.poses has 3 poses for n=4"]),
    ({"poses": []}, ["SonarRing.poses must be a non-empty sequence",
                     "SonarRing.n (the number of transducers) is required"]),
    ({}, ["SonarRing.n (the number of transducers) is required unless poses are given"]),
])
def test_poses_validation_names_every_problem(kwargs, problems):
    with pytest.raises(DeclarationError) as err:
        SonarRing(**kwargs)
    text = str(err.value)
    for p in problems:
        assert p in text, (p, text)
    assert len(err.value.problems) == len(problems), text


def test_a_pose_off_the_body_is_refused_by_the_robot():
    with pytest.raises(DeclarationError, match=re.escape(
            "Robot.sonar.poses[1] (0.5, 0) is 0.1 m outside the body")):
        Robot("agv", body=Body.rectangle(0.8, 0.5),
              drive=Drive("synchro", speed=0.5, turn_rate=1.0),
              sonar=SonarRing(poses=[(0.4, 0.25, 0.5), (0.5, 0.0, 0.0)]))


def wall_facing(pose: Pose, mount, distance: float) -> World:
    """A long thin wall square to the mount's heading, ``distance`` from its mount point."""
    x, y, h = mount
    c, s = math.cos(pose.heading), math.sin(pose.heading)
    mx, my = pose.x + c * x - s * y, pose.y + s * x + c * y
    a = pose.heading + h
    ux, uy, nx, ny = math.cos(a), math.sin(a), -math.sin(a), math.cos(a)
    near = (mx + distance * ux, my + distance * uy)
    far = (near[0] + 0.05 * ux, near[1] + 0.05 * uy)
    wall = shapely.Polygon([(near[0] + 3 * nx, near[1] + 3 * ny),
                            (near[0] - 3 * nx, near[1] - 3 * ny),
                            (far[0] - 3 * nx, far[1] - 3 * ny),
                            (far[0] + 3 * nx, far[1] + 3 * ny)]).convex_hull
    return World("wall", shapely.box(-20.0, -20.0, 40.0, 40.0), [Obstacle("wall", wall)])


@pytest.mark.parametrize("backend", ["default", "numpy"])
def test_a_front_face_transducer_reads_from_its_mount_along_its_heading(backend, monkeypatch):
    if backend == "numpy":
        monkeypatch.setitem(cone_jit._STATE, "kernels", None)
    model = agv()
    pose = Pose(10.0, 10.0, 0.7)
    world = wall_facing(pose, FAN[0], 1.3)
    ring = ring_for(model)
    got = float(ring.ranges(world, pose)[0])
    assert got == pytest.approx(1.3, abs=1e-9)
    assert float(ring.scan(world, pose).ranges[0]) == pytest.approx(1.3, abs=1e-9)
    assert float(ring.ranges_reference(world, pose)[0]) == pytest.approx(1.3, abs=1e-6)
    # the same transducer read as a radial one (apex on its axis, as far out) would not
    radial = ring_for(agv(sonar=SonarRing(n=1, mount_radius=math.hypot(0.4, 0.25),
                                          angles=(1.0,), y_min=0.1, y_max=5.0)))
    assert abs(float(radial.ranges(world, pose)[0]) - 1.3) > 0.01


def test_the_simulated_robot_reads_its_fan_through_the_driver():
    pose = Pose(10.0, 10.0, -0.4)
    world = wall_facing(pose, FAN[2], 0.9)
    sim = Simulation(agv(), world, pose, options=RunOptions(record_scans=False, stuck=None))
    assert float(sim.driver.read_sonars()[2]) == pytest.approx(0.9, abs=1e-9)


def test_a_radial_ring_declared_by_poses_reads_as_its_shorthand():
    """The shorthand is a shorthand: its mounts declared as poses give the same readings."""
    even = SonarRing(n=8, mount_radius=0.2, y_min=0.1, y_max=5.0)
    posed = SonarRing(poses=even.mounts, y_min=0.1, y_max=5.0)
    a = ring_for(agv(sonar=even))
    b = ring_for(agv(sonar=posed))
    world = World("room", shapely.box(8.0, 7.0, 13.0, 11.5),
                  [Obstacle("box", shapely.box(10.5, 9.0, 11.0, 9.6))])
    for heading in np.linspace(-3.0, 3.0, 7):
        pose = Pose(9.6, 9.4, float(heading))
        assert np.allclose(a.ranges(world, pose), b.ranges(world, pose), atol=1e-12)


# -- speed levels ---------------------------------------------------------------------------
def test_a_command_bound_at_a_level_moves_at_the_level_speed():
    sim = simulate(agv(), [(0.1, "CREEP", None)], 4.0)
    ((t0, v, w),) = [m for m in motions(sim) if m[1] != 0.0]
    assert (v, w) == (0.15, 0.0)
    end = sim.driver.get_position()
    assert end.x == pytest.approx(10.0 + 0.15 * (4.0 - t0), abs=1e-9)
    assert end.y == pytest.approx(10.0, abs=1e-12)


def test_a_bounded_motion_at_a_level_ends_when_the_level_speed_covers_it():
    sim = simulate(agv(), [(0.1, "EASE-L", 36.0)], 4.0)
    ((t0, v, w),) = [m for m in motions(sim) if m[2] != 0.0]
    assert (v, w) == (0.0, 0.4)
    (fin,) = [r for r in sim.trace.of("state") if r["cause"] == "FIN"]
    assert fin["t"] == pytest.approx(t0 + math.radians(36.0) / 0.4, abs=1e-9)
    assert sim.driver.get_position().heading == pytest.approx(math.radians(36.0), abs=1e-9)


def test_full_speed_commands_keep_the_drive_speed():
    sim = simulate(agv(), [(0.1, "AHEAD", None), (1.0, "SPIN-L", 20.0)], 3.0)
    assert [(v, w) for _, v, w in motions(sim) if v or w] == [(0.5, 0.0), (0.0, 1.0)]


@pytest.mark.parametrize(("binding", "pattern"), [
    ("forward@slw", r"Robot\.bindings\['CREEP'\]: speed level \(Drive\.speeds\) 'slw' must "
                    r"be one of \['slow'\]"),
    ("turn-left@fast", r"speed level \(Drive\.turn_rates\) 'fast' must be one of \['slow'\]"),
    ("stop@slow", r"'stop@slow': only a motion .* takes a speed level"),
    ("flying@slow", r"action 'flying' must be one of"),
])
def test_an_unknown_level_is_named_with_the_allowed_ones(binding, pattern):
    with pytest.raises(DeclarationError, match=pattern):
        Robot("agv", body=Body.rectangle(0.8, 0.5),
              drive=Drive("synchro", speed=0.5, turn_rate=1.0, speeds={"slow": 0.15},
                          turn_rates={"slow": 0.4}),
              bindings={"CREEP": binding})


@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"speeds": {"slow": 0.0}}, r"Drive\.speeds\['slow'\] must be > 0 m/s, got 0"),
    ({"turn_rates": {"": 0.4}}, r"Drive\.turn_rates: a level name must be a non-empty"),
    ({"speeds": [0.1]}, r"Drive\.speeds must map level names to m/s"),
    ({"stop_before_change": "yes"}, r"Drive\.stop_before_change must be True or False"),
    ({"kind": "differential", "track": 0.5, "turn_rates": {"slow": 3.0}},
     r"Drive\.turn_rates\['slow'\] 3\.0 rad/s exceeds what the wheels allow"),
])
def test_drive_levels_are_validated(kwargs, pattern):
    args = {"kind": "synchro", "speed": 0.5, "turn_rate": 1.0, **kwargs}
    with pytest.raises(DeclarationError, match=pattern):
        Drive(**args)


def test_stock_clients_find_the_full_speed_command_first():
    robot = agv().robot
    assert robot.command_for("forward") == "AHEAD"
    assert robot.binding("CREEP") == "forward@slow"
    assert robot.bindings["CREEP"] == "forward"  # every reader of bindings sees the action


# -- stop before change ---------------------------------------------------------------------
def test_stop_before_change_takes_the_stop_time_on_a_direct_edge():
    plan = [(0.1, "AHEAD", None), (1.0, "SPIN-L", 30.0)]
    sim = simulate(agv(stop_before_change=True, stop_time=0.5), plan, 3.0)
    moves = motions(sim)
    (t_go,) = [t for t, v, _ in moves if v > 0]
    (t_stop,) = [t for t, v, w in moves if t > t_go and v == 0.0 and w == 0.0][:1]
    (t_turn,) = [t for t, _, w in moves if w > 0]
    assert t_turn == pytest.approx(t_stop + 0.5, abs=1e-12)
    states = [(r["t"], r["from"], r["to"]) for r in sim.trace.of("state")]
    # the automaton's own edge AHEAD -> SPINNING, taken once the robot is at rest
    assert (t_turn, "AHEAD", "SPINNING") in states
    assert not [s for s in states if s[2] == "REST" and s[0] < t_turn]


def test_without_it_a_direct_edge_changes_motion_at_once():
    plan = [(0.1, "AHEAD", None), (1.0, "SPIN-L", 30.0)]
    sim = simulate(agv(stop_before_change=False, stop_time=0.5), plan, 3.0)
    moves = [(v, w) for _, v, w in motions(sim)]
    assert moves[:3] == [(0.0, 0.0), (0.5, 0.0), (0.0, 1.0)]


def test_a_new_speed_level_of_the_same_motion_is_no_change():
    plan = [(0.1, "AHEAD", None), (1.0, "CREEP", None)]
    sim = simulate(agv(stop_before_change=True, stop_time=0.5), plan, 3.0)
    moving = [(t, v) for t, v, _ in motions(sim)][1:]
    assert [v for _, v in moving] == [0.5, 0.15]
    assert moving[1][0] - moving[0][0] < 1.0  # no stop_time inserted before the slow-down


# -- the LABMATE ----------------------------------------------------------------------------
def labmate_run(tmp_path: Path, name: str, edit=None) -> bytes:
    (tmp_path / name / "models").mkdir(parents=True)
    (tmp_path / name / "sim").mkdir()
    text = (ROOT / "models" / "labmate.py").read_text(encoding="utf-8")
    if edit is not None:
        text = edit(text)
    (tmp_path / name / "models" / "labmate.py").write_text(text, encoding="utf-8")
    for part in ("experiment2.py", "experiment1.py", "tuned.py"):  # 2 reads 1's figures
        (tmp_path / name / "sim" / part).write_text(
            (ROOT / "sim" / part).read_text(encoding="utf-8"), encoding="utf-8")
    scenario = tmp_path / name / "sim" / "experiment2.py"
    out = tmp_path / name / "out"
    assert main(["run", str(scenario), "--seed", "1", "--out", str(out)]) == 0
    return (out / "trace.jsonl").read_bytes()


def test_the_labmate_declaring_its_stop_runs_byte_for_byte_as_before(tmp_path, capsys):
    """Its automaton routes every change of motion through IDLE (the paper's "has to stop
    first before changing direction"), so the drive's declaration adds no stop."""
    declared = labmate_run(tmp_path, "as-declared")
    assert "stop_before_change=True)" in (ROOT / "models" / "labmate.py").read_text("utf-8")
    without = labmate_run(tmp_path, "undeclared", lambda text: text.replace(
        "stop_before_change=True)", "stop_before_change=False)"))
    assert b'"kind":"motion"' in declared or b'"kind": "motion"' in declared
    assert declared == without


# -- des-robot check --------------------------------------------------------------------------
def test_check_shows_poses_levels_and_the_stop(tmp_path, capsys):
    text = (ROOT / "models" / "labmate.py").read_text(encoding="utf-8")
    text = text.replace("stop_before_change=True)", "speeds={'slow': 0.1}, "
                                                    "stop_before_change=True)")
    text = text.replace('"GO-FRWD": "forward"', '"GO-FRWD": "forward@slow"')
    path = tmp_path / "labmate.py"
    path.write_text(text, encoding="utf-8")
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "robot labmate (model labmate):" in out
    assert "stop 0.3 s before any change of motion (the drive's declaration)" in out
    assert "levels   speeds slow 0.1 m/s" in out
    assert "GO-FRWD forward@slow" in out
    assert "24 transducers radial on a circle of 0.38 m" in out


def test_check_names_a_bad_pose_in_one_line(tmp_path, capsys):
    text = (ROOT / "models" / "labmate.py").read_text(encoding="utf-8")
    text = re.sub(r"sonar=SonarRing\(n=N_SONARS.*?mount_radius=0\.38,",
                  "sonar=SonarRing(poses=[(0.38, 0.0, 0.0), (0.3, 0.1)],", text, flags=re.S)
    path = tmp_path / "labmate.py"
    path.write_text(text, encoding="utf-8")
    assert main(["check", str(path)]) == 2
    assert_one_line_error(capsys.readouterr().err,
                          r"labmate\.py:\d+: .*SonarRing\.poses\[1\] must be an \(x, y, "
                          r"heading\) triple")


def test_the_docs_front_fan_runs():
    docs = (ROOT / "docs" / "robots.md").read_text(encoding="utf-8")
    (fan,) = re.findall(r"```py\n(.*?)```", docs, re.S)
    space: dict = {}
    exec(compile(fan, "robots.md", "exec"), space)
    ring = space["agv"].sonar
    assert ring.n == 5
    assert ring.mounts[0] == (0.4, 0.25, math.radians(60))


# -- the studies read a transducer where it is declared ------------------------------------
def test_the_request_studys_sensor_frame_is_the_declared_pose():
    """The requests study puts a transducer's frame at its mount point along its heading
    (a radial ring's formula would put a face-mounted fan's corner 5 cm off)."""
    from des_robot.studies.requests.frames import Frame

    robot = Robot("fan", body=Body.rectangle(0.8, 0.5),
                  drive=Drive("synchro", speed=0.5, turn_rate=1.0),
                  sonar=SonarRing(poses=[(0.4, 0.2, math.radians(40)), (0.4, -0.2, 0.0)]),
                  bumpers=Bumpers(sides=()), done_event=None)
    model = Model("fan", automaton=Automaton("a", states={"S": {"initial": True}},
                                             events=[Event("E")], transitions=[]),
                  commands=CommandSet([CommandSpec("E")]), robot=robot)
    ring = ring_for(model)
    pose = Pose(1.0, 2.0, math.pi / 2)
    f = Frame.of(ring, pose, 0)
    # (0.4, 0.2) in the robot's frame, turned by 90 degrees: (-0.2, 0.4) from the centre
    assert (f.x, f.y) == pytest.approx((1.0 - 0.2, 2.0 + 0.4))
    assert f.axis == pytest.approx(math.pi / 2 + math.radians(40))
